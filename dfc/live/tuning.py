"""The parameters the live view offers as sliders, and how a new value reaches the running step.

A compiled step holds its parameters as data (the native kernels read them from a literal table, so the
C source, and the library built from it, is the same for every value), but a parameter is not one slot
of that data: ``tau`` becomes ``dt / tau``, a kernel's ``sigma`` becomes its weights. So a new value goes
the way a ``-p`` override goes: the architecture is loaded again with every override given so far, its
step is compiled again (the cached kernel library is reused; only the NumPy plan is rebuilt, ≈ 0.6 s for
the curiosity architecture), and the state of the running step (every field, trace, weight and the noise
generator's position) is carried over with ``state_dict``/``load_state_dict``. The run goes on from the
same state with the new value; a change made at step 0 gives the run that ``dfc run -p key=value`` gives.

Offered: every numeric parameter a module declares (``habituation.tau_build``), and per element the
attributes a user of Cedar or COSIVINA tunes first: a field's ``resting_level``, ``tau`` and
``global_inhibition``, a memory trace's ``tau_build`` and ``tau_decay``.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace
from typing import Any

from dfc.lang.diagnostics import DiagnosticError, Diagnostics

_VALUE = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(\S.*)?$")
ATTRIBUTES = {
    "field": (("resting_level", ""), ("tau", "ms"), ("global_inhibition", "")),
    "memory_trace": (("tau_build", "ms"), ("tau_decay", "ms")),
}
"""Element attributes offered, with the unit their (normalised) value is written in."""
POSITIVE_UNITS = ("ms", "s", "min", "/s", "/ms", "/min")
POSITIVE_NAMES = ("tau", "noise", "sigma", "limit", "rate")


@dataclass(frozen=True)
class Parameter:
    """One slider: ``key`` as ``-p`` writes it, its value in ``unit``, and the slider's range."""

    key: str
    module: str
    value: float
    unit: str = ""
    minimum: float = 0.0
    maximum: float = 1.0
    step: float = 0.01

    def override(self, value: float) -> str:
        """The ``-p`` text of ``value``: ``habituation.tau_build=2.0 s``."""
        return f"{self.key}={float(value)!r}{' ' + self.unit if self.unit else ''}"

    def as_dict(self) -> dict[str, Any]:
        return {"key": self.key, "module": self.module, "value": self.value, "unit": self.unit, "min": self.minimum, "max": self.maximum, "step": self.step}


def slider(key: str, module: str, value: float, unit: str = "") -> Parameter:
    """A parameter whose slider spans [v - 2|v|, v + 2|v|] (at least ±1), or [0, 3v] for a positive
    duration, rate, noise strength, width or limit."""
    name = key.rpartition(".")[2]
    positive = unit in POSITIVE_UNITS or any(word in name for word in POSITIVE_NAMES)
    span = max(2.0 * abs(value), 1.0)
    low, high = (0.0, 3.0 * value) if positive and value > 0 else (value - span, value + span)
    step = 10.0 ** math.floor(math.log10((high - low) / 200.0))
    return Parameter(key, module, float(value), unit, round(low / step) * step, round(high / step) * step, step)


def parameters(architecture: Any) -> list[Parameter]:
    """The sliders of an architecture, module by module: declared parameters first, then elements."""
    out: list[Parameter] = []
    for key, value in architecture.parameters.items():
        module = key.rpartition(".")[0]
        if isinstance(value, bool):
            continue
        if isinstance(value, (int, float)):
            out.append(slider(key, module, float(value)))
            continue
        match = _VALUE.match(value) if isinstance(value, str) else None
        if match:
            out.append(slider(key, module, float(match.group(1)), (match.group(2) or "").strip()))
    for path, element in architecture.elements.items():
        for attribute, unit in ATTRIBUTES.get(element.kind, ()):
            value = getattr(element.spec, attribute, None)
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                out.append(slider(f"{path}.{attribute}", element.module, float(value), unit))
    return out


@dataclass
class Tuning:
    """The overrides given in the live view so far (key -> value), on top of the run's own ``-p``."""

    table: dict[str, Parameter]
    changed: dict[str, float] = field(default_factory=dict)

    @classmethod
    def of(cls, architecture: Any) -> "Tuning":
        return cls({p.key: p for p in parameters(architecture)})

    def set(self, key: str, value: float) -> None:
        if key not in self.table:
            raise KeyError(f"`{key}` is not a parameter of this architecture")
        if not math.isfinite(value):
            raise ValueError(f"`{key}`: {value} is not a number")
        if value == self.table[key].value:
            self.changed.pop(key, None)
        else:
            self.changed[key] = value

    def overrides(self) -> list[str]:
        return [self.table[key].override(value) for key, value in self.changed.items()]

    def values(self) -> dict[str, float]:
        return {key: self.changed.get(key, p.value) for key, p in self.table.items()}


def retuned(job: Any, tuning: Tuning) -> Any:
    """The run's ``Prepared`` again (``dfc.app.job.prepare``) with the live overrides after its own.

    Raises ``ValueError`` with the loader's message when a value is refused (e.g. a negative ``tau``)."""
    from dfc.app.job import prepare

    diag = Diagnostics()
    try:
        return prepare(replace(job, overrides=[*job.overrides, *tuning.overrides()]), diag)
    except DiagnosticError as exc:
        raise ValueError("; ".join(d.message for d in exc.diagnostics.sorted() if d.severity == "error")) from None


def carry_state(old: Any, new: Any) -> None:
    """Give the new step the old one's state (buffers, noise position, step index)."""
    state = old.state_dict()
    try:
        new.load_state_dict(state)
    except (KeyError, ValueError) as exc:
        raise ValueError(f"this value changes the architecture's layout, so the running state cannot be carried over ({exc}); it is not applied: give it with -p") from None


__all__ = ["Parameter", "Tuning", "carry_state", "parameters", "retuned"]

