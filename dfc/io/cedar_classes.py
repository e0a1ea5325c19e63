"""What one Cedar class becomes in dfc: the record the class tables (``cedar_steps``, ``cedar_library``) fill in.

``Class`` says which dfc kind a Cedar class becomes, its slots, its shape rules and the builder of its dfc
element spec; ``Built`` is a builder's result, ``Context`` what a builder needs beyond the step's parameters.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Optional

from dfc.io.cedar_params import Params

Shape = tuple[int, ...]


@dataclass
class Built:
    """A dfc element spec (``kind`` included) and a note for the mapping table."""

    spec: dict[str, Any]
    note: str = ""
    outputs: dict[str, dict[str, Any]] = field(default_factory=dict)  # Cedar output slot -> its own element, reading this one


@dataclass
class Context:
    """What builders need beyond the step's own parameters."""

    in_shape: Shape = ()  # the shape of the (main) input, for processing steps
    tick_ms: float = 20.0  # the period of the trigger that steps the element
    slots: dict[str, list[Shape]] = field(default_factory=dict)  # Cedar input slot -> the shapes connected to it


@dataclass(frozen=True)
class Class:
    """What one Cedar class becomes."""

    kind: str  # the dfc kind ("" for plugins, which become ports)
    inputs: dict[str, Optional[str]]  # Cedar input slot -> dfc slot; None: accepted but ignored
    outputs: tuple[str, ...]  # Cedar output slots (all are the kind's default output)
    build: Optional[Callable[[Params, Context], Built]] = None
    shape: Optional[Callable[[Params], Shape]] = None  # own shape (sources, dynamics); None: from the input
    multi: tuple[str, ...] = ()  # input slots that sum several connections (all others take one)
    looped: bool = False  # stepped by a trigger (Cedar's looped steps)
    ignored: dict[str, str] = field(default_factory=dict)  # ignored input slot -> why
    out_shape: Optional[Callable[[Params, Shape], Shape]] = None  # output shape from the input's (projection, resize)
    per_output: bool = False  # each connected output slot is an element of its own (Built.outputs), fed by the step's
    input_shape: Optional[Callable[[Params], Shape]] = None  # the shape its input must have (for an input nothing else sizes)
    shape_slot: Optional[str] = None  # the input slot whose shape is the step's (Convolution: `matrix`, not its `kernel`); None: all
