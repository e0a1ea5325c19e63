"""Physical units in architecture files.

Durations are written with a unit (``20 ms``, ``0.02 s``, ``4s``, ``1.5 min``) and normalised to
milliseconds. Rates (``0.35 /s``, ``0.00035 /ms``) are normalised to "per millisecond". A bare number is
not accepted where a duration is expected: ``dt: 0.02`` is ambiguous, and the error says how to fix it.
"""

from __future__ import annotations

import math
import re

_DURATION_UNITS_MS = {
    "us": 1e-3,
    "µs": 1e-3,
    "ms": 1.0,
    "s": 1000.0,
    "sec": 1000.0,
    "min": 60_000.0,
    "h": 3_600_000.0,
}
_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_DURATION_RE = re.compile(rf"^\s*({_NUMBER})\s*([a-zµ]+)\s*$")
_RATE_RE = re.compile(rf"^\s*({_NUMBER})\s*/\s*([a-zµ]+)\s*$")


class UnitError(ValueError):
    """A value with a missing or unknown unit."""


def parse_duration_ms(value: object) -> float:
    """``"20 ms"`` -> 20.0, ``"0.02 s"`` -> 20.0. Raises UnitError naming the accepted forms."""
    if isinstance(value, bool) or not isinstance(value, (str, int, float)):
        raise UnitError(f"expected a duration such as `20 ms` or `0.02 s`, got {value!r}")
    if isinstance(value, (int, float)):
        raise UnitError(
            f"the duration {value!r} has no unit; write it with one, e.g. `{value} ms` or `{value} s`"
        )
    match = _DURATION_RE.match(value)
    if not match:
        raise UnitError(f"cannot read {value!r} as a duration; write e.g. `20 ms`, `0.02 s` or `4 s`")
    number, unit = match.groups()
    if unit not in _DURATION_UNITS_MS:
        raise UnitError(
            f"unknown time unit {unit!r} in {value!r}; use one of {', '.join(sorted(_DURATION_UNITS_MS))}"
        )
    result = float(number) * _DURATION_UNITS_MS[unit]
    if not math.isfinite(result):
        raise UnitError(f"the duration {value!r} is not finite")
    return result


def parse_rate_per_ms(value: object) -> float:
    """``"0.35 /s"`` -> 0.00035 (per ms). Raises UnitError naming the accepted forms."""
    if isinstance(value, bool) or not isinstance(value, str):
        raise UnitError(f"expected a rate such as `0.35 /s` or `0.5 /ms`, got {value!r}")
    match = _RATE_RE.match(value)
    if not match:
        raise UnitError(f"cannot read {value!r} as a rate; write e.g. `0.35 /s` or `0.5 /ms`")
    number, unit = match.groups()
    if unit not in _DURATION_UNITS_MS:
        raise UnitError(
            f"unknown time unit {unit!r} in {value!r}; use one of {', '.join(sorted(_DURATION_UNITS_MS))}"
        )
    return float(number) / _DURATION_UNITS_MS[unit]


def format_duration(ms: float) -> str:
    """The exact inverse of ``parse_duration_ms``: 20.0 -> ``"20 ms"``, 4000.0 -> ``"4 s"``."""
    if ms != 0 and float(ms).is_integer() and ms % 1000 == 0:
        return f"{ms / 1000:.17g} s"
    return f"{ms:.17g} ms"


def format_rate(per_ms: float) -> str:
    """The exact inverse of ``parse_rate_per_ms``."""
    return f"{per_ms:.17g} /ms"
