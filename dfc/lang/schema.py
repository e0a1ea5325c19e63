"""The dfc architecture file format, as pydantic models.

One ``ArchitectureFile`` per YAML file. Element kinds form a discriminated union on ``kind``; every field
has a description, which ``dfc schema`` turns into editor hover text. Durations are normalised to
milliseconds on validation (``tau: 100 ms`` -> 100.0), rates to "per millisecond".

Each element's docstring states the equation it implements; ``docs/language.md`` is the reference.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated, Any, Literal, Optional, Union

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Discriminator,
    Field,
    GetJsonSchemaHandler,
    PlainSerializer,
    Tag,
    ValidationInfo,
    WithJsonSchema,
    field_validator,
    model_validator,
)
from pydantic_core import CoreSchema

from dfc.lang.kinds import KINDS, kinds_with
from dfc.units import format_duration, format_rate, parse_duration_ms, parse_rate_per_ms

NAME_PATTERN = r"^[A-Za-z_][A-Za-z0-9_]*$"
PATH_PATTERN = r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$"
MAX_DIMENSIONS = 3
MAX_CELLS = 2**24  # cells of one element (a 4096 x 4096 field); more is a typo, not a model
MAX_KERNEL_CELLS = 10_000  # cells of a kernel window along one dimension
MAX_SIGMA = 1e6  # cells; sigma**2 must stay far from float overflow


class Strict(BaseModel):
    """Base of every model: unknown keys are errors (with a suggestion, see ``dfc.lang.errors``)."""

    model_config = ConfigDict(extra="forbid", populate_by_name=True, validate_default=True, allow_inf_nan=False)


# ----------------------------------------------------------------------------------------------
# Value types


def _positive(value: float) -> float:
    if not value > 0:
        raise ValueError("must be greater than 0")
    return value


def _non_negative(value: float) -> float:
    if not value >= 0:
        raise ValueError("must be 0 or greater")
    return value


_DURATION_SCHEMA = WithJsonSchema(
    {
        "type": "string",
        "pattern": r"^\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*(us|µs|ms|s|sec|min|h)\s*$",
        "examples": ["20 ms", "0.02 s", "4 s"],
        "description": "a duration with its unit: us, ms, s, min or h",
    }
)
_RATE_SCHEMA = WithJsonSchema(
    {
        "type": "string",
        "pattern": r"^\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*/\s*(us|µs|ms|s|sec|min|h)\s*$",
        "examples": ["0.35 /s", "0.5 /ms"],
        "description": "a rate: an amount per unit of time",
    }
)

_AS_DURATION = PlainSerializer(format_duration, return_type=str)
_AS_RATE = PlainSerializer(format_rate, return_type=str)
Duration = Annotated[float, BeforeValidator(parse_duration_ms), _DURATION_SCHEMA, _AS_DURATION]
PositiveDuration = Annotated[float, BeforeValidator(parse_duration_ms), AfterValidator(_positive), _DURATION_SCHEMA, _AS_DURATION]
Rate = Annotated[float, BeforeValidator(parse_rate_per_ms), AfterValidator(_non_negative), _RATE_SCHEMA, _AS_RATE]
PositiveFloat = Annotated[float, AfterValidator(_positive)]
NonNegativeFloat = Annotated[float, AfterValidator(_non_negative)]
Probability = Annotated[float, Field(ge=0.0, le=1.0)]


def _as_list(value: Any) -> Any:
    return value if isinstance(value, (list, tuple)) else [value]


@dataclass(frozen=True)
class _Shorthand:
    """Adds a shorthand that a BeforeValidator expands to a type's JSON Schema: ``schema``, or (when not
    given) one item of a list written alone, as ``_as_list`` accepts it."""

    schema: Optional[dict[str, Any]] = None

    def __get_pydantic_json_schema__(self, core_schema: CoreSchema, handler: GetJsonSchemaHandler) -> dict[str, Any]:
        full = handler(core_schema)
        return {"anyOf": [self.schema if self.schema is not None else full["items"], full]}


def _per_dim_schema(item: dict[str, Any]) -> WithJsonSchema:
    return WithJsonSchema({"anyOf": [item, {"type": "array", "items": item, "minItems": 1, "maxItems": MAX_DIMENSIONS}]})


PerDimFloat = Annotated[
    list[float], BeforeValidator(_as_list), Field(min_length=1, max_length=MAX_DIMENSIONS), _per_dim_schema({"type": "number"})
]
PerDimPositive = Annotated[  # sigmas: positive, at most MAX_SIGMA cells
    list[Annotated[float, AfterValidator(_positive), Field(le=MAX_SIGMA)]],
    BeforeValidator(_as_list),
    Field(min_length=1, max_length=MAX_DIMENSIONS),
    _per_dim_schema({"type": "number", "exclusiveMinimum": 0}),
]
PerDimCount = Annotated[
    list[Annotated[int, Field(ge=1, le=MAX_KERNEL_CELLS)]],
    BeforeValidator(_as_list),
    Field(min_length=1, max_length=MAX_DIMENSIONS),
    _per_dim_schema({"type": "integer", "minimum": 1}),
]
PerDimBool = Annotated[
    list[bool], BeforeValidator(_as_list), Field(min_length=1, max_length=MAX_DIMENSIONS), _per_dim_schema({"type": "boolean"})
]

def _bounded_cells(shape: list[int]) -> list[int]:
    if math.prod(shape) > MAX_CELLS:
        raise ValueError(f"{' x '.join(map(str, shape))} cells exceed dfc's limit of {MAX_CELLS:,} cells per element")
    return shape


Shape = Annotated[
    list[Annotated[int, Field(ge=1, description="number of cells along this dimension")]],
    Field(max_length=MAX_DIMENSIONS, description="cells per dimension; [] is a 0-D node"),
    AfterValidator(_bounded_cells),
]
Border = Literal["zero", "cyclic", "reflect", "replicate"]
Name = Annotated[str, Field(pattern=NAME_PATTERN)]
Reference = Annotated[str, Field(pattern=PATH_PATTERN, description="an element, or `module.element` for a port of a module")]


# ----------------------------------------------------------------------------------------------
# Transfer functions ("sigmoids")


class ExpSigmoid(Strict):
    """Logistic sigmoid f(u) = 1 / (1 + exp(-beta (u - threshold))) (Cedar ExpSigmoid, COSIVINA sigmoid)."""

    kind: Literal["exp"] = Field(description="logistic sigmoid 1 / (1 + exp(-beta (u - threshold)))")
    beta: float = Field(100.0, description="steepness")
    threshold: float = Field(0.0, description="the activation at which f = 0.5")


class AbsSigmoid(Strict):
    """f(u) = (1 + beta (u - threshold) / (1 + beta |u - threshold|)) / 2 (Cedar AbsSigmoid, its default)."""

    kind: Literal["abs"] = Field(description="Cedar's AbsSigmoid (1 + beta (u - threshold) / (1 + beta |u - threshold|)) / 2")
    beta: float = Field(100.0, description="steepness")
    threshold: float = Field(0.0, description="the activation at which f = 0.5")


class HeavisideSigmoid(Strict):
    """f(u) = 1 if u > threshold else 0. Strict: f(threshold) = 0, as Cedar's HeavisideSigmoid."""

    kind: Literal["heaviside"] = Field(description="step: 1 above the threshold, else 0")
    threshold: float = Field(0.0, description="f is 1 above this activation, 0 at or below it")


class ReluSigmoid(Strict):
    """Semi-linear (ReLU) f(u) = beta * max(0, u - threshold); not bounded by 1 (Cedar SemiLinear, threshold 0)."""

    kind: Literal["relu", "semilinear"] = Field(description="semi-linear: beta * max(0, u - threshold)")
    beta: float = Field(1.0, description="slope above the threshold")
    threshold: float = Field(0.0, description="f is 0 at or below this activation")


class LinearSigmoid(Strict):
    """f(u) = factor * u + offset (Cedar LinearTransferFunction)."""

    kind: Literal["linear"] = Field(description="linear: factor * u + offset")
    factor: float = Field(1.0, description="slope")
    offset: float = Field(0.0, description="value at u = 0")


Sigmoid = Annotated[
    Union[ExpSigmoid, AbsSigmoid, HeavisideSigmoid, ReluSigmoid, LinearSigmoid],
    Field(discriminator="kind", description="the output (transfer) function f"),
]


def default_field_sigmoid() -> AbsSigmoid:
    return AbsSigmoid(kind="abs", beta=100.0, threshold=0.0)


def default_trace_sigmoid() -> AbsSigmoid:
    return AbsSigmoid(kind="abs", beta=1000.0, threshold=0.5)


# ----------------------------------------------------------------------------------------------
# Kernels


class _Window(Strict):
    """A Gaussian's sampling window: the Cedar window ceil(limit * sigma) at most ``MAX_KERNEL_CELLS``
    cells (COSIVINA's is capped at the field size)."""

    @model_validator(mode="after")
    def _bounded_window(self) -> "_Window":
        sigma = max(self.sigma)
        if getattr(self, "discretization", "cedar") == "cedar" and self.limit * sigma > MAX_KERNEL_CELLS:
            raise ValueError(
                f"the window limit * sigma = {self.limit * sigma:g} cells exceeds dfc's limit of {MAX_KERNEL_CELLS:,} cells; "
                "lower `sigma` or `limit` (a kernel wider than its field acts as a constant)"
            )
        return self


class GaussPart(_Window):
    """One Gaussian of a difference-of-Gaussians kernel."""

    amplitude: float = Field(description="signed amplitude; the two parts are summed")
    sigma: PerDimPositive = Field(description="standard deviation in cells, one value or one per dimension")
    normalize: bool = Field(True, description="scale the discrete kernel to sum to `amplitude` (Cedar) instead of peaking at it")
    limit: PositiveFloat = Field(5.0, description="half-width of the kernel window in sigmas: size = ceil(limit*sigma), made odd")


class GaussKernel(_Window):
    """A separable Gaussian k(x) = A * prod_d g_d(x_d), g_d(j) = exp(-(j - c_d - shift_d)^2 / (2 sigma_d^2)).

    Discretised as Cedar does: n_d = ceil(limit * sigma_d) cells, made odd, centred at n_d // 2; with
    ``normalize`` each g_d is divided by its own (truncated, discrete) sum, so the kernel sums to A.
    """

    kind: Literal["gauss"] = Field(description="a (separable) Gaussian kernel")
    amplitude: float = Field(1.0, description="A: the kernel's sum (normalize) or its peak (no normalize)")
    sigma: PerDimPositive = Field(description="standard deviation in cells, one value or one per dimension")
    normalize: bool = Field(True, description="divide each dimension by its discrete sum (Cedar's default)")
    limit: PositiveFloat = Field(5.0, description="half-width of the kernel window in sigmas: size = ceil(limit*sigma), made odd")
    shift: PerDimFloat = Field(default_factory=lambda: [0.0], description="offset of the sampled centre, in cells")
    discretization: Literal["cedar", "cosivina"] = Field(
        "cedar",
        description="`cedar`: window ceil(limit*sigma) made odd; `cosivina`: half-range ceil(limit*sigma) on each side, "
        "capped at the field size (COSIVINA's cutoffFactor)",
    )


class DogKernel(Strict):
    """Difference of Gaussians (Mexican hat): k = excitatory + inhibitory, amplitudes signed as written.

    The paper's action convolution is excitatory A = 3.5, sigma = 2 and inhibitory A = -4, sigma = 9.
    """

    kind: Literal["dog", "mexican_hat"] = Field(description="a difference of Gaussians (Mexican hat)")
    excitatory: GaussPart = Field(description="the narrow part (positive amplitude)")
    inhibitory: GaussPart = Field(description="the wide part (negative amplitude)")


class BoxKernel(Strict):
    """k = amplitude on a box of ``width`` cells per dimension (centred), 0 elsewhere; not normalised (Cedar Box)."""

    kind: Literal["box"] = Field(description="a box of equal values")
    amplitude: float = Field(1.0, description="value inside the box")
    width: PerDimCount = Field(description="box width in cells, one value or one per dimension")


def _array_shape(values: Any) -> tuple[int, ...]:
    """The shape of nested lists of finite numbers; ValueError if they are not rectangular."""
    if isinstance(values, (int, float)) and not isinstance(values, bool):
        if not math.isfinite(values):
            raise ValueError(f"{values} is not a finite number")
        return ()
    if not isinstance(values, list) or not values:
        raise ValueError(f"{values!r} is neither a number nor a non-empty list")
    shapes = {_array_shape(item) for item in values}
    if len(shapes) > 1:
        raise ValueError("its rows differ in length or depth")
    return (len(values),) + shapes.pop()


def _kernel_values(values: Any) -> Any:
    try:
        shape = _array_shape(values)
    except ValueError as exc:
        raise ValueError(f"must be nested lists of numbers, one level per dimension (e.g. [0.25, 0.5, 0.25]): {exc}") from None
    if not 1 <= len(shape) <= MAX_DIMENSIONS:
        raise ValueError(f"must be a list of numbers, or lists of such lists: 1 to {MAX_DIMENSIONS} dimensions, not {len(shape)}")
    return values


class ArrayKernel(Strict):
    """A literal kernel: nested lists of numbers, one nesting level per dimension, centred at size // 2."""

    kind: Literal["array"] = Field(description="a kernel given by its values")
    values: Annotated[
        Any,
        AfterValidator(_kernel_values),
        WithJsonSchema({"type": "array", "minItems": 1, "items": {"type": ["number", "array"]}}),
    ] = Field(description="kernel values, e.g. [0.25, 0.5, 0.25] or [[...], [...]]")


KernelSpec = Annotated[
    Union[GaussKernel, DogKernel, BoxKernel, ArrayKernel],
    Field(discriminator="kind"),
]


def _kernel_tag(value: Any) -> Optional[str]:
    """The union branch of a kernel: ``ref`` for a name, else its kind (None: not a kernel at all)."""
    if isinstance(value, str):
        return "ref"
    if isinstance(value, dict):
        return str(value.get("kind", "missing-kind"))
    if isinstance(value, BaseModel):
        return str(getattr(value, "kind", "missing-kind"))
    return None


KernelUse = Annotated[
    Union[
        Annotated[Name, Tag("ref")],
        Annotated[GaussKernel, Tag("gauss")],
        Annotated[DogKernel, Tag("dog")],
        Annotated[DogKernel, Tag("mexican_hat")],
        Annotated[BoxKernel, Tag("box")],
        Annotated[ArrayKernel, Tag("array")],
    ],
    Discriminator(_kernel_tag, custom_error_type="kernel", custom_error_message="a kernel is a name from `kernels:` or a mapping with `kind: gauss|dog|box|array`"),
]
KernelList = Annotated[list[KernelUse], BeforeValidator(_as_list), _Shorthand()]


class NoiseSpec(Strict):
    """Additive Gaussian noise q * sqrt(dt / 1 ms) / (tau / 1 ms) * (k * xi), xi ~ N(0, 1) fresh per cell and step."""

    strength: NonNegativeFloat = Field(0.0, description="q; 0 switches the noise off (no random numbers are drawn)")
    kernel: Optional[KernelUse] = Field(None, description="optional kernel convolved with the white noise (spatially correlated noise)")


def _noise_shorthand(value: Any) -> Any:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return {"strength": value}
    return value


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
        shape = info.data.get("shape")  # absent when the shape itself is invalid
        if shape is not None and len(values) not in (1, len(shape)):
            raise ValueError(f"has {len(values)} values for the {len(shape)} dimension(s) of `shape`; give one value, or one per dimension")
        return values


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


ElementSpec = Annotated[
    Union[
        FieldElement,
        MemoryTraceElement,
        SlowBoostElement,
        IterativeBoostElement,
        BoostElement,
        GaussInputElement,
        HebbianElement,
        InputPortElement,
        OutputPortElement,
        GainElement,
        ProjectionElement,
        ConvolutionElement,
        SumElement,
        ProductElement,
        ResizeElement,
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
