"""The dfc architecture file format, as pydantic models.

One ``ArchitectureFile`` per YAML file. Element kinds form a discriminated union on ``kind``; every field
has a description, which ``dfc schema`` turns into editor hover text. Durations are normalised to
milliseconds on validation (``tau: 100 ms`` -> 100.0), rates to "per millisecond".

Each element's docstring states the equation it implements; ``docs/language.md`` is the reference. The value
types (durations, shapes, names) are in ``dfc.lang.values``, the transfer functions, kernels and noise in
``dfc.lang.functions``, each kind's slots and outputs in ``dfc.lang.kinds``; all are importable from here.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal, Optional, Union

from pydantic import (
    BeforeValidator,
    Field,
    ValidationInfo,
    field_validator,
    model_validator,
)

from dfc.lang.functions import (
    AbsSigmoid,
    ArrayKernel,
    BoxKernel,
    DogKernel,
    ExpSigmoid,
    GaussKernel,
    GaussPart,
    HeavisideSigmoid,
    KernelList,
    KernelSpec,
    KernelUse,
    LinearSigmoid,
    NoiseSpec,
    ReluSigmoid,
    Sigmoid,
    _noise_shorthand,
    default_field_sigmoid,
    default_trace_sigmoid,
)
from dfc.lang.kinds import KINDS, kinds_with
from dfc.lang.values import (
    Border,
    Duration,
    MAX_CELLS,
    MAX_DIMENSIONS,
    MAX_KERNEL_CELLS,
    MAX_SIGMA,
    NAME_PATTERN,
    Name,
    NonNegativeFloat,
    PATH_PATTERN,
    PerDimBool,
    PerDimCount,
    PerDimFloat,
    PerDimPositive,
    PositiveDuration,
    PositiveFloat,
    Probability,
    Rate,
    Reference,
    Shape,
    Strict,
    _Shorthand,
    _as_list,
    _per_dim_schema,
)


# ----------------------------------------------------------------------------------------------
# Elements


class ElementBase(Strict):
    description: str = Field("", description="what this element stands for")


class _InitialState(Strict):
    initial: Optional[float] = Field(None, description="initial value of every cell (default given per kind)")
    initial_file: Optional[Annotated[str, Field(min_length=1)]] = Field(None, description="a .npy file (relative to this YAML file) with the initial state")

    @model_validator(mode="after")
    def _one_initial(self) -> "_InitialState":
        if self.initial is not None and self.initial_file is not None:
            raise ValueError("give `initial` or `initial_file`, not both")
        return self


class FieldElement(ElementBase, _InitialState):
    """An Amari neural field (a 0-D field is a node).

    tau du/dt = -u + h + sum_k (w_k * f(u)) + g * sum_cells f(u) + s + noise, integrated with explicit Euler
    from the state before the step. Starts at u = h unless ``initial`` says otherwise.
    """

    kind: Literal["field"] = Field(description="a dynamic neural field (0-D: a node)")
    shape: Shape = Field(default_factory=list)
    tau: PositiveDuration = Field(description="time constant, e.g. `100 ms`")
    resting_level: float = Field(description="h, the activation without input (negative)")
    sigmoid: Sigmoid = Field(default_factory=default_field_sigmoid)
    lateral: KernelList = Field(default_factory=list, description="lateral interaction kernel(s), summed; a 0-D node keeps the kernel's centre value")
    border: Border = Field("zero", description="how the lateral convolution treats the field's borders")
    global_inhibition: float = Field(0.0, description="g: added to every cell times the sum of the output over all cells (negative inhibits)")
    noise: Annotated[NoiseSpec, BeforeValidator(_noise_shorthand), _Shorthand({"type": "number", "minimum": 0})] = Field(
        default_factory=NoiseSpec, description="noise strength q (a number) or {strength, kernel}"
    )


class MemoryTraceElement(ElementBase, _InitialState):
    """A memory trace (Cedar Preshape; the paper's eq. with a(t)).

    dv/dt = a * [ (s - v) f(s) / tau_build - v (1 - f(s)) / tau_decay ], s = input, a = gate (1 if unconnected).
    With ``gate_threshold`` the trace is frozen while a <= gate_threshold (the paper's custom Preshape).
    ``build_target: sigmoid`` builds towards f(s) instead of s (the paper's written form).
    """

    kind: Literal["memory_trace"] = Field(description="a memory trace (Cedar Preshape)")
    shape: Shape = Field(default_factory=list)
    tau_build: PositiveDuration = Field(description="tau+: build-up time constant")
    tau_decay: PositiveDuration = Field(description="tau-: decay time constant")
    sigmoid: Sigmoid = Field(default_factory=default_trace_sigmoid, description="f, applied to the input; default abs, beta 1000, threshold 0.5 (Cedar Preshape)")
    gate_threshold: Optional[float] = Field(None, description="freeze the trace while the gate input is at or below this value")
    build_target: Literal["input", "sigmoid"] = Field("input", description="build towards the raw input s (Cedar) or f(s) (paper)")


class SlowBoostElement(ElementBase, _InitialState):
    """The paper's slow boost, a two-input memory trace (eq. slowboost).

    dv/dt = a [ (a - v) a / tau_build ] + t [ -v (1 - a) / tau_decay ], a = input at slot `active`,
    t = input at slot `threshold` (both already sigmoided node outputs). Builds while `active` is on,
    holds while both are off, decays while only `threshold` is on.
    """

    kind: Literal["slow_boost"] = Field(description="the paper's slow boost: a two-input memory trace")
    shape: Shape = Field(default_factory=list)
    tau_build: PositiveDuration = Field(description="tau+: build-up time constant")
    tau_decay: PositiveDuration = Field(description="tau-: decay time constant")


class IterativeBoostElement(ElementBase, _InitialState):
    """A boost ramp (the paper's Cedar plugin IterativeBoost), per step of dt:

    b = 0 if ready <= ready_threshold; else b = min(b + rate * dt, limit) unless stop > stop_threshold (hold).
    """

    kind: Literal["iterative_boost"] = Field(description="a boost ramp that grows while `ready` is on")
    shape: Shape = Field(default_factory=list)
    rate: Rate = Field(description="ramp speed, e.g. `0.35 /s` (Cedar's Boost Step per 20 ms tick / 20 ms)")
    limit: float = Field(description="the largest value the ramp reaches")
    ready_threshold: float = Field(0.8, description="the ramp runs only while input `ready` is above this")
    stop_threshold: float = Field(0.8, description="the ramp holds while input `stop` is above this")


class BoostElement(ElementBase):
    """A constant source: out = amplitude while active. With a `switch` input: out = amplitude * [switch > switch_threshold]."""

    kind: Literal["boost"] = Field(description="a constant source, optionally switched")
    shape: Shape = Field(default_factory=list)
    amplitude: float = Field(description="value of every cell while on")
    active: bool = Field(True, description="whether the boost is on (ignored when the `switch` slot is connected)")
    switch_threshold: float = Field(0.5, description="the `switch` input turns the boost on above this value")


def _one_value_or_one_per_dimension(values: list, info: ValidationInfo) -> list:
    shape = info.data.get("shape")  # absent when the shape itself is invalid
    if shape is not None and len(values) not in (1, len(shape)):
        raise ValueError(f"has {len(values)} values for the {len(shape)} dimension(s) of `shape`; give one value, or one per dimension")
    return values


class GaussInputElement(ElementBase):
    """A static Gaussian stimulus: out(x) = A prod_d exp(-(x_d - c_d)^2 / (2 sigma_d^2)), not normalised (Cedar GaussInput)."""

    kind: Literal["gauss_input"] = Field(description="a static Gaussian stimulus")
    shape: Annotated[Shape, Field(min_length=1)]
    center: PerDimFloat = Field(description="centre in cell indices (0-based), one per dimension")
    sigma: PerDimPositive = Field(description="width in cells, one value or one per dimension")
    amplitude: float = Field(1.0, description="peak value")
    cyclic: PerDimBool = Field(default_factory=lambda: [False], description="wrap distances around the field (per dimension)")
    normalize: bool = Field(False, description="scale to unit sum before multiplying by the amplitude")

    @field_validator("center", "sigma", "cyclic")
    @classmethod
    def _one_per_dimension(cls, values: list, info: ValidationInfo) -> list:
        return _one_value_or_one_per_dimension(values, info)


CellIndices = Annotated[
    list[Annotated[int, Field(ge=0)]], BeforeValidator(_as_list), Field(min_length=1, max_length=MAX_DIMENSIONS), _per_dim_schema({"type": "integer", "minimum": 0})
]


class BoxInputElement(ElementBase):
    """A static box stimulus (Cedar BoxInput): out = amplitude on the cells left_d <= i_d < left_d + width_d of
    every dimension d (clipped to the shape; a left bound at or beyond the size leaves no box), reference elsewhere."""

    kind: Literal["box_input"] = Field(description="a static box stimulus")
    shape: Annotated[Shape, Field(min_length=1)]
    widths: CellIndices = Field(description="width of the box in cells, one value or one per dimension")
    left_bounds: CellIndices = Field(default_factory=lambda: [0], description="first cell of the box (0-based), one value or one per dimension")
    amplitude: float = Field(1.0, description="value inside the box")
    reference: float = Field(0.0, description="value outside the box (Cedar's reference level)")

    @field_validator("widths", "left_bounds")
    @classmethod
    def _one_per_dimension(cls, values: list, info: ValidationInfo) -> list:
        return _one_value_or_one_per_dimension(values, info)

    def box(self) -> dict:
        """The per-dimension widths and left bounds, one of each per dimension (for dfc.semantics.cedar.sources.box_input)."""
        n = len(self.shape)
        return {"widths": self.widths * (n if len(self.widths) == 1 else 1), "lefts": self.left_bounds * (n if len(self.left_bounds) == 1 else 1)}


class HebbianElement(ElementBase):
    """Reward-gated Hebbian weights (the paper's eq., after Tekuelve & Schoener 2020):

    dW[i, x]/dt = -eta * r * pre[i] * (W[i, x] - post[x]), r = input at `gate` (1 if unconnected).
    Outputs: ``to_pre`` (default) = sum_x W[i, x] post[x]; ``to_post`` = sum_i pre[i] W[i, x]. W starts at 0.
    """

    kind: Literal["hebbian"] = Field(description="reward-gated Hebbian weights between two populations")
    pre_shape: Shape = Field(description="shape of the presynaptic population (e.g. [20] DMP neurons)")
    post_shape: Shape = Field(description="shape of the postsynaptic field (e.g. [100, 100] goal focus)")
    learning_rate: Rate = Field(description="eta, e.g. `2 /s`")


class InputPortElement(ElementBase):
    """A value set from outside: by a world adapter, an input schedule or (in a module) the including file."""

    kind: Literal["input_port"] = Field(description="a value set from outside the architecture or module")
    shape: Shape = Field(default_factory=list)
    default: float = Field(0.0, description="value while nothing sets the port")


class OutputPortElement(ElementBase):
    """A value read from outside (by a world adapter, a probe, or the including file): the sum of its inputs."""

    kind: Literal["output_port"] = Field(description="a value read from outside the architecture or module")
    shape: Shape = Field(default_factory=list)


class _Processing(ElementBase):
    shape: Optional[Shape] = Field(None, description="expected output shape (checked); inferred when omitted")
    starts_silent: bool = Field(
        False,
        description="output 0 on the first step (COSIVINA's connective elements start with empty buffers)",
    )


class GainElement(_Processing):
    """out = factor * in (Cedar StaticGain)."""

    kind: Literal["gain"] = Field(description="multiply the input by a factor")
    factor: float = Field(description="multiplier; negative values inhibit")


Mapping = Annotated[
    list[Union[Annotated[int, Field(ge=0)], Literal["drop"]]],
    Field(description="for each input dimension, the output dimension it becomes, or `drop` to compress it"),
]


class ProjectionElement(_Processing):
    """Change dimensionality: compress dropped input dimensions (sum|mean|max|min), then place the kept ones
    at their output dimensions, copying along new output dimensions (Cedar Projection)."""

    kind: Literal["projection"] = Field(description="change the input's dimensionality")
    mapping: Mapping
    compression: Literal["sum", "mean", "max", "min"] = Field("sum", description="how dropped dimensions are reduced")


class ConvolutionElement(_Processing):
    """out = sum_k (w_k * in), a true (flipped) convolution with 'same' output size (Cedar Convolution)."""

    kind: Literal["convolution"] = Field(description="convolve the input with kernel(s)")
    kernel: KernelList = Field(description="kernel(s), summed")
    border: Border = Field("zero", description="border treatment")


class SumElement(_Processing):
    """out = sum of all inputs (0-D inputs broadcast)."""

    kind: Literal["sum"] = Field(description="the sum of all inputs")


class ProductElement(_Processing):
    """out = pointwise product of all inputs (0-D inputs broadcast): gating."""

    kind: Literal["product"] = Field(description="the pointwise product of all inputs")


class ResizeElement(_Processing):
    """Resample the input to ``shape`` (linear or nearest interpolation, cell centres aligned)."""

    kind: Literal["resize"] = Field(description="resample the input to another number of cells")
    shape: Shape  # type: ignore[assignment]
    method: Literal["linear", "nearest"] = Field("linear", description="interpolation")

    @field_validator("shape")
    @classmethod
    def _one_or_two_dimensions(cls, shape: list[int]) -> list[int]:
        if not 1 <= len(shape) <= 2:
            raise ValueError(f"a resize resamples 1 or 2 dimensions, not {len(shape)}; give 1 or 2 sizes")
        return shape


class TransferFunctionElement(_Processing):
    """out = f(in), f any of dfc's sigmoids, cell by cell (Cedar TransferFunction, formerly Sigmoid).

    Default f: abs, beta 100, threshold 0 (Cedar's default AbsSigmoid). Unlike the other processing steps its
    output is not 0 for a zero input (f(0) = 0.5 for abs); with no input coupling the output is 0.
    """

    kind: Literal["transfer_function"] = Field(description="apply a sigmoid (transfer function) to the input, cell by cell")
    sigmoid: Sigmoid = Field(default_factory=default_field_sigmoid, description="f; default abs, beta 100, threshold 0 (Cedar's TransferFunction)")


class FlipElement(_Processing):
    """out[..., i, ...] = in[..., n - 1 - i, ...] along every flipped dimension (Cedar Flip, cv::flip)."""

    kind: Literal["flip"] = Field(description="reverse the input along some of its dimensions")
    flipped: PerDimBool = Field(description="for each input dimension, whether it is reversed (one value: every dimension)")


ElementSpec = Annotated[
    Union[
        FieldElement,
        MemoryTraceElement,
        SlowBoostElement,
        IterativeBoostElement,
        BoostElement,
        GaussInputElement,
        BoxInputElement,
        HebbianElement,
        InputPortElement,
        OutputPortElement,
        GainElement,
        ProjectionElement,
        ConvolutionElement,
        SumElement,
        ProductElement,
        ResizeElement,
        TransferFunctionElement,
        FlipElement,
    ],
    Field(discriminator="kind"),
]

DYNAMIC_KINDS = kinds_with("dynamic")
SOURCE_KINDS = kinds_with("source")
PROCESSING_KINDS = kinds_with("processing")


# ----------------------------------------------------------------------------------------------
# Couplings


class ProjectionOp(Strict):
    """A projection written on a coupling (see the `projection` element)."""

    mapping: Mapping
    compression: Literal["sum", "mean", "max", "min"] = Field("sum", description="how dropped dimensions are reduced")
    shape: Optional[Shape] = Field(None, description="output shape; needed only when new dimensions are created and the target does not tell")


class PipelineStep(Strict):
    """One step of an explicit coupling pipeline: exactly one of `gain`, `kernel`, `projection`."""

    gain: Optional[float] = Field(None, description="multiply by this; negative values inhibit")
    kernel: Optional[KernelList] = Field(None, description="convolve with these kernel(s)")
    border: Optional[Border] = Field(None, description="border treatment of `kernel` (default zero)")
    projection: Optional[ProjectionOp] = Field(None, description="change the dimensionality (see the `projection` element)")

    @model_validator(mode="after")
    def _exactly_one(self) -> "PipelineStep":
        given = [name for name in ("gain", "kernel", "projection") if getattr(self, name) is not None]
        if len(given) != 1:
            raise ValueError("a pipeline step has exactly one of `gain`, `kernel`, `projection`")
        if self.border is not None and self.kernel is None:
            raise ValueError("`border` belongs to a `kernel` step")
        return self


class Coupling(Strict):
    """A connection from an element's output to an element's input slot.

    Written shorthands apply in a fixed order: kernel (in the source's space), then projection, then gain,
    as the common Cedar chain field -> Convolution -> Projection -> StaticGain. ``pipeline`` gives any order.
    """

    source: Reference = Field(alias="from", description="the source element (or `module.output_port`)")
    target: Reference = Field(alias="to", description="the target element (or `module.input_port`)")
    slot: Optional[Name] = Field(None, description="the target's input slot, e.g. `gate` of a memory trace (default: its main input)")
    output: Optional[Name] = Field(None, description="which output of the source: a field's `sigmoid` (default) or `activation`")
    kernel: Optional[KernelList] = Field(None, description="convolve with these kernel(s), in the source's space")
    border: Optional[Border] = Field(None, description="border treatment of `kernel` (default zero)")
    projection: Optional[ProjectionOp] = Field(None, description="change the dimensionality, after `kernel` (see the `projection` element)")
    gain: Optional[float] = Field(None, description="multiply by this; negative values inhibit")
    pipeline: Optional[list[PipelineStep]] = Field(None, description="explicit ordered steps instead of the shorthands")
    starts_silent: bool = Field(False, description="deliver 0 on the first step (COSIVINA import)")
    description: str = Field("", description="what this coupling stands for")

    @model_validator(mode="after")
    def _pipeline_or_shorthands(self) -> "Coupling":
        if self.pipeline is not None and any(v is not None for v in (self.kernel, self.projection, self.gain, self.border)):
            raise ValueError("use either `pipeline` or the shorthands `kernel`/`projection`/`gain`, not both")
        if self.border is not None and self.kernel is None:
            raise ValueError("`border` belongs to `kernel`")
        return self


# ----------------------------------------------------------------------------------------------
# Files and modules

ParameterValue = Union[bool, int, float, str, list[Any]]


class ModuleBody(Strict):
    description: str = Field("", description="what this architecture or module does")
    parameters: dict[Name, ParameterValue] = Field(default_factory=dict, description="named values, used anywhere in this file as ${name}")
    kernels: dict[Name, KernelSpec] = Field(default_factory=dict, description="named kernels, referenced by name")
    elements: dict[Name, ElementSpec] = Field(default_factory=dict, description="the elements, by name")
    couplings: list[Coupling] = Field(default_factory=list, description="connections between elements")
    modules: dict[Name, "ModuleInstance"] = Field(default_factory=dict, description="sub-architectures, addressed as `module.port`")
    templates: dict[Name, dict[str, Any]] = Field(default_factory=dict, description="module bodies instantiated by `template:` (not validated until used)")


class ModuleInstance(ModuleBody):
    """A module: a file (``file:``), a template of this file (``template:``) or an inline body."""

    file: Optional[str] = Field(None, description="a module file, relative to this file")
    template: Optional[Name] = Field(None, description="a template defined under `templates:`")

    @model_validator(mode="after")
    def _one_source(self) -> "ModuleInstance":
        inline = bool(self.elements or self.couplings or self.modules or self.kernels)
        chosen = [n for n, given in (("file", self.file is not None), ("template", self.template is not None), ("an inline body", inline)) if given]
        if len(chosen) > 1:
            raise ValueError(f"a module is either a `file`, a `template` or an inline body; this one has {' and '.join(chosen)}")
        if not chosen:
            raise ValueError("a module needs `file:`, `template:` or inline `elements:`")
        return self


class ArchitectureFile(ModuleBody):
    """An architecture (or module) file."""

    name: Optional[str] = Field(None, description="the architecture's name")
    dt: Optional[PositiveDuration] = Field(None, description="the Euler step, e.g. `20 ms` (required in the top-level file)")
    seed: Optional[int] = Field(None, ge=0, description="seed of the run (noise); `dfc run --seed` overrides it")
    dtype: Literal["float64", "float32"] = Field("float64", description="floating-point type of the state")


ModuleBody.model_rebuild()
ModuleInstance.model_rebuild()
ArchitectureFile.model_rebuild()


SLOTS: dict[str, tuple[str, ...]] = {name: kind.slots for name, kind in KINDS.items()}
"""Input slots per kind (from ``dfc.lang.kinds``); the first is the default slot of a coupling."""

OUTPUTS: dict[str, tuple[str, ...]] = {name: kind.outputs for name, kind in KINDS.items()}
"""Outputs per kind (from ``dfc.lang.kinds``); the first is the default output. ``weights`` is readable by probes only."""


# ----------------------------------------------------------------------------------------------
# JSON Schema

REFERENCE_SCHEMA: dict[str, Any] = {
    "type": "string",
    "pattern": r"\$\{[^}]*\}",
    "description": "a text with a ${...} parameter reference; the loader substitutes it before validation",
}
_REFERENCE = {"$ref": "#/$defs/Reference"}
_SCHEMA_MAPS = ("properties", "patternProperties", "$defs")
_SCHEMA_LISTS = ("anyOf", "oneOf", "allOf", "prefixItems")
_SCHEMA_ITEMS = ("items", "additionalProperties")
_HOVER_KEYS = ("title", "description", "default", "examples")


def _takes_reference(schema: dict[str, Any]) -> bool:
    """A ${...} text can stand for a number, boolean or list, and for a constrained text (a duration,
    a name, one of a set of words). Free texts accept it anyway; mappings and `kind` cannot be one."""
    return schema.get("type") in ("number", "integer", "boolean", "array") or "enum" in schema or "const" in schema or "pattern" in schema


def _with_references(schema: dict[str, Any], name: str = "") -> dict[str, Any]:
    """``schema`` with every value that a parameter reference can give also accepting a ${...} text."""
    out = dict(schema)
    for key in _SCHEMA_MAPS:
        if key in out:
            out[key] = {n: _with_references(sub, n) for n, sub in out[key].items()}
    for key in _SCHEMA_LISTS:
        if key in out:
            out[key] = [_with_references(sub) for sub in out[key]]
    if "anyOf" in out:  # one reference alternative for the whole union
        members = [m for sub in out["anyOf"] for m in (sub["anyOf"] if set(sub) == {"anyOf"} and _REFERENCE in sub["anyOf"] else [sub])]
        out["anyOf"] = [m for m in members if m != _REFERENCE] + ([_REFERENCE] if _REFERENCE in members else [])
    for key in _SCHEMA_ITEMS:
        if isinstance(out.get(key), dict):
            out[key] = _with_references(out[key])
    if name == "kind" or not _takes_reference(out):
        return out
    hover = {k: out.pop(k) for k in _HOVER_KEYS if k in out}
    return {**hover, "anyOf": [out, _REFERENCE]}


def json_schema() -> dict[str, Any]:
    """The JSON Schema of an architecture file (for YAML language servers), shorthands and ${...} included."""
    schema = _with_references(ArchitectureFile.model_json_schema())
    schema["$defs"]["Reference"] = REFERENCE_SCHEMA
    return schema


__all__ = [  # the format, with the value types and functions it is built from (dfc.lang.values, dfc.lang.functions)
    "AbsSigmoid", "ArchitectureFile", "ArrayKernel", "BoostElement", "Border", "BoxInputElement", "BoxKernel", "ConvolutionElement",
    "Coupling", "DYNAMIC_KINDS", "DogKernel", "Duration", "ElementBase", "ElementSpec", "ExpSigmoid",
    "FieldElement", "FlipElement", "GainElement", "GaussInputElement", "GaussKernel", "GaussPart", "HeavisideSigmoid",
    "HebbianElement", "InputPortElement", "IterativeBoostElement", "KernelList", "KernelSpec", "KernelUse",
    "LinearSigmoid", "MAX_CELLS", "MAX_DIMENSIONS", "MAX_KERNEL_CELLS", "MAX_SIGMA", "Mapping",
    "MemoryTraceElement", "ModuleBody", "ModuleInstance", "NAME_PATTERN", "Name", "NoiseSpec", "NonNegativeFloat",
    "OUTPUTS", "OutputPortElement", "PATH_PATTERN", "PROCESSING_KINDS", "ParameterValue", "PerDimBool",
    "PerDimCount", "PerDimFloat", "PerDimPositive", "PipelineStep", "PositiveDuration", "PositiveFloat",
    "Probability", "ProductElement", "ProjectionElement", "ProjectionOp", "REFERENCE_SCHEMA", "Rate", "Reference",
    "ReluSigmoid", "ResizeElement", "SLOTS", "SOURCE_KINDS", "Shape", "Sigmoid", "SlowBoostElement", "Strict",
    "SumElement", "TransferFunctionElement", "default_field_sigmoid", "default_trace_sigmoid", "json_schema",
]
