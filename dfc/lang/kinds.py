"""One place per element kind: its input slots, outputs, state, role and initial value.

The pydantic element classes of ``dfc.lang.schema`` define a kind's parameters (what a file may write);
this table defines what the rest of dfc needs to know about the kind without reading its parameters:

- ``slots``: the input slots; the first is the slot a coupling without ``slot:`` goes to;
- ``outputs``: what others can read; the first is the default output, of a coupling without ``output:``
  and of ``read(element)`` without an output;
- ``state``: the outputs that are state, persisting from one step to the next (what a checkpoint holds);
- ``role``: ``dynamic`` (its state is updated once per step by the Euler rule in its schema docstring,
  e.g. tau du/dt = -u + h + ... for a field), ``source`` (computed from its parameters and the ports
  alone) or ``processing`` (a function of its inputs within the step);
- ``in_flow``: its outputs are computed in the step's flow phase from the current inputs (every source and
  processing step, and the Hebbian element, whose outputs W.post and pre.W read its inputs); the other
  dynamic kinds' outputs come from the state before the update;
- the shape each slot expects and each output has (``slot_shape``, ``output_shape``);
- the initial value of its state (``initial_value``): a field starts at its resting level h, a memory
  trace, slow boost or boost ramp at 0, Hebbian weights at 0 — unless ``initial`` says otherwise.

``tests/lang/test_kinds.py`` holds this table and the schema's element union to the same kinds.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Literal, Optional

Shape = tuple[int, ...]
Role = Literal["dynamic", "source", "processing"]
SlotRule = Literal["own", "scalar", "gate", "pre", "post", "cells", "bins", "kernel", "free"]
"""The shape a slot expects: ``own`` the element's shape, ``scalar`` 0-D, ``gate`` 0-D or the element's shape,
``pre``/``post`` the Hebbian population shapes, ``cells`` 1-D of the element's ``size`` (a space-to-rate code's
input), ``bins`` the element's shape less its last dimension (a rate-to-space code's inputs), ``free`` whatever
comes (a processing step infers its shape)."""


def _initial_or(default: Callable[[Any], float]) -> Callable[[Any], float]:
    def rule(spec: Any) -> float:
        given = getattr(spec, "initial", None)
        return default(spec) if given is None else float(given)

    return rule


def _zero(spec: Any) -> float:
    return 0.0


@dataclass(frozen=True)
class Kind:
    """What dfc knows about one element kind (see the module docstring)."""

    name: str
    title: str  # how texts and legends name it: "memory trace", "boost ramp"
    role: Role
    slots: tuple[str, ...]
    outputs: tuple[str, ...]
    state: tuple[str, ...] = ()
    probe_only: tuple[str, ...] = ()  # outputs a probe may read but a coupling may not
    in_flow: bool = True
    slot_rules: tuple[SlotRule, ...] = ()  # one per slot; empty: every slot is `free`
    initial: Callable[[Any], float] = _zero

    @property
    def dynamic(self) -> bool:
        """Its state is integrated in time (updated once per step)."""
        return self.role == "dynamic"

    @property
    def default_output(self) -> str:
        return self.outputs[0]

    @property
    def default_slot(self) -> Optional[str]:
        return self.slots[0] if self.slots else None

    @property
    def coupling_outputs(self) -> tuple[str, ...]:
        return tuple(o for o in self.outputs if o not in self.probe_only)

    def slot_rule(self, slot: str) -> SlotRule:
        return self.slot_rules[self.slots.index(slot)] if self.slot_rules else "free"


SCALAR_SLOTS = tuple(f"scalar_{i}" for i in range(255))
"""The slots of a scalars_to_vector: entry i of the vector (Cedar's ScalarsToVector: at most 255)."""

_PROCESSING = ("gain", "projection", "convolution", "sum", "product", "resize", "flip")

KINDS: dict[str, Kind] = {
    k.name: k
    for k in (
        Kind("field", "field", "dynamic", ("input",), ("sigmoid", "activation"), state=("activation",), in_flow=False,
             slot_rules=("own",), initial=_initial_or(lambda spec: float(spec.resting_level))),
        Kind("memory_trace", "memory trace", "dynamic", ("input", "gate"), ("activation",), state=("activation",), in_flow=False,
             slot_rules=("own", "gate"), initial=_initial_or(_zero)),
        Kind("slow_boost", "slow boost", "dynamic", ("active", "threshold"), ("activation",), state=("activation",), in_flow=False,
             slot_rules=("own", "own"), initial=_initial_or(_zero)),
        Kind("iterative_boost", "boost ramp", "dynamic", ("ready", "stop"), ("activation",), state=("activation",), in_flow=False,
             slot_rules=("own", "own"), initial=_initial_or(_zero)),
        Kind("space_to_rate_code", "space to rate code", "dynamic", ("input",), ("activation",), state=("activation",), in_flow=False,
             slot_rules=("cells",), initial=_initial_or(_zero)),
        Kind("hebbian", "hebbian weights", "dynamic", ("pre", "post", "gate"), ("to_pre", "to_post", "weights"), state=("weights",),
             probe_only=("weights",), slot_rules=("pre", "post", "scalar")),
        Kind("boost", "boost", "source", ("switch",), ("output",), slot_rules=("scalar",)),
        Kind("gauss_input", "gauss input", "source", (), ("output",)),
        Kind("box_input", "box input", "source", (), ("output",)),
        Kind("const_vector", "const vector", "source", (), ("output",)),
        Kind("spatial_template", "spatial template", "source", (), ("output",)),
        Kind("input_port", "input port", "source", ("input",), ("output",), slot_rules=("own",)),
        Kind("output_port", "output port", "processing", ("input",), ("output",), slot_rules=("own",)),
        *(Kind(name, name, "processing", ("input",), ("output",)) for name in _PROCESSING),
        Kind("transfer_function", "transfer function", "processing", ("input",), ("output",)),
        *(Kind(name, name.replace("_", " "), "processing", ("input",), ("output",)) for name in ("matrix_slice", "threshold", "normalization", "remove_mean")),
        Kind("rate_to_space_code", "rate to space code", "processing", ("input", "values"), ("output",), slot_rules=("bins", "bins")),
        Kind("scalar_division", "scalar division", "processing", ("input", "divisor"), ("output",), slot_rules=("own", "scalar")),
        Kind("kernel_convolution", "convolution by an input kernel", "processing", ("input", "kernel"), ("output",), slot_rules=("own", "kernel")),
        Kind("norm", "norm", "processing", ("input",), ("output",)),
        Kind("sine", "sine", "processing", ("input",), ("output",)),
        Kind("switch", "switch", "processing", ("input", "other", "factor"), ("output",), slot_rules=("own", "own", "scalar")),
        Kind("scalars_to_vector", "scalars to vector", "processing", SCALAR_SLOTS, ("output",), slot_rules=("scalar",) * len(SCALAR_SLOTS)),
    )
}
"""Every element kind of the language, by name."""


def default_output(kind: str) -> str:
    """The output a coupling or ``read(element)`` without an output reads: a field's ``sigmoid``, a Hebbian
    element's ``to_pre``, a trace's or boost's ``activation``, every other kind's ``output`` (also a coupling's
    steps, ``gain``, ``kernel`` and ``projection`` nodes of the graph)."""
    return KINDS[kind].outputs[0] if kind in KINDS else "output"


def kinds_with(role: Role) -> tuple[str, ...]:
    return tuple(name for name, k in KINDS.items() if k.role == role)


def slot_shape(kind: str, spec: Any, shape: Shape, slot: str) -> Optional[Shape]:
    """The shape slot ``slot`` of an element of ``kind`` expects; None when it is not fixed (a processing
    step's input, or a gate, which is 0-D or the element's shape)."""
    rule = KINDS[kind].slot_rule(slot) if kind in KINDS else "free"
    if rule == "own":
        return tuple(shape)
    if rule == "scalar":
        return ()
    if rule in ("pre", "post"):
        return tuple(getattr(spec, f"{rule}_shape"))
    if rule == "cells":
        return (int(spec.size),)
    if rule == "bins":
        return tuple(shape[:-1])
    if rule == "kernel":
        return tuple(spec.kernel_shape)
    return None


def output_shape(kind: str, spec: Any, shape: Shape, output: str) -> Shape:
    """The shape of an output: the element's own shape, except a Hebbian element's (pre, post, pre + post)."""
    if kind == "hebbian":
        pre, post = tuple(spec.pre_shape), tuple(spec.post_shape)
        return {"to_pre": pre, "to_post": post, "weights": pre + post}[output]
    return tuple(shape)


def initial_value(kind: str, spec: Any) -> float:
    """The value every cell of a dynamic element's state starts from (before a file's ``initial_file``)."""
    return KINDS[kind].initial(spec)
