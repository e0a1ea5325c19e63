"""The element kinds of the architecture file, as pydantic models: a discriminated union on ``kind``
(``ElementSpec``). Each class's docstring states the equation it implements; docs/language.md is the
reference; ``dfc.lang.kinds`` holds each kind's slots, outputs and state. Importable from ``dfc.lang.schema``.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal, Optional, Union

from pydantic import (
    BeforeValidator,
    Field,
    ValidationInfo,
    field_validator,
    model_validator,
)

from dfc.lang.functions import (
    KernelList,
    NoiseSpec,
    Sigmoid,
    _noise_shorthand,
    default_field_sigmoid,
    default_trace_sigmoid,
)
from dfc.lang.kinds import kinds_with
from dfc.lang.values import (
    Border,
    MAX_CELLS,
    MAX_DIMENSIONS,
    PerDimBool,
    PerDimFloat,
    PerDimPositive,
    PositiveDuration,
    Rate,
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


class SpaceToRateCodeElement(ElementBase, _InitialState):
    """A rate code relaxing to the centre of mass of its 1-D input a (Cedar SpaceToRateCode), a 0-D state x:

    tau dx/dt = -s x + o, s = sum_i a_i, o = sum_i p_i a_i, p_i = lower + i (upper - lower) / (size - 1);
    each step of dt in Cedar's sub-steps h = dt, or h = tau / s when dt s / tau >= 2, in closed form
    (dfc.semantics.cedar.rate_code.space_to_rate_step). With ``jump``: x = o / s at once (``no_peak`` when s = 0).
    Starts at 0 unless ``initial`` says otherwise.
    """

    kind: Literal["space_to_rate_code"] = Field(description="a 0-D rate code of the centre of mass of a 1-D input (Cedar SpaceToRateCode)")
    size: Annotated[int, Field(ge=2, le=MAX_CELLS)] = Field(description="cells of its 1-D input")
    tau: PositiveDuration = Field(description="time constant, e.g. `100 ms`")
    lower: float = Field(0.0, description="the position of the input's first cell")
    upper: float = Field(1.0, description="the position of the input's last cell")
    jump: bool = Field(False, description="jump to the fixed point o / s every step (Cedar's `jump to fixed point`)")
    no_peak: Literal["zero", "nan"] = Field("zero", description="the fixed point of a jump when the input sums to 0: 0, or NaN (o / s, as one Cedar version divides)")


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
    """Resample the input to ``shape``, one linear map per axis: ``linear`` or ``nearest`` with cell centres
    aligned (1-D, 2-D); cv::resize's INTER_NEAREST, INTER_AREA, INTER_CUBIC, INTER_LANCZOS4 (``opencv_*``, 1-D, 2-D;
    a 1-D input resized as Cedar does, as an N x 1 column); Cedar's own N-D linear mapping (``cedar_nd_linear``,
    1-D to 3-D). The maps are dfc.semantics.cedar.resize's."""

    kind: Literal["resize"] = Field(description="resample the input to another number of cells")
    shape: Shape  # type: ignore[assignment]
    method: Literal["linear", "nearest", "opencv_nearest", "opencv_area", "opencv_cubic", "opencv_lanczos4", "cedar_nd_linear"] = Field(
        "linear", description="interpolation: linear, nearest (cell centres aligned), opencv_nearest/area/cubic/lanczos4 (cv::resize), cedar_nd_linear (Cedar's N-D mapping)"
    )

    @model_validator(mode="after")
    def _dimensions_of_the_method(self) -> "ResizeElement":
        most = 3 if self.method == "cedar_nd_linear" else 2
        if not 1 <= len(self.shape) <= most:
            raise ValueError(
                f"a `{self.method}` resize resamples {'1 to 3' if most == 3 else '1 or 2'} dimensions, not {len(self.shape)}; give {'1 to 3' if most == 3 else '1 or 2'} sizes"
                + ("" if most == 3 else " (3-D: method cedar_nd_linear, Cedar's own mapping)")
            )
        return self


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


class MatrixSliceElement(_Processing):
    """A sub-block of the input (Cedar MatrixSlice): per dimension d of size n, the cells [start_d, end_d) with
    (anchor ``absolute``) start = lower_d, end = upper_d, or (anchor ``center``) upper_d the window's size and
    lower_d an offset of its start: start = n//2 - (upper_d - upper_d//2) + lower_d, end = n//2 + upper_d//2; then
    swapped when start > end, an empty range grown by one cell (end + 1, or start - 1 at the end), both clamped
    to [0, n] (dfc.semantics.cedar.slicing.slice_range)."""

    kind: Literal["matrix_slice"] = Field(description="cut a sub-block out of the input")
    lower: list[Annotated[int, Field(ge=0)]] = Field(min_length=1, max_length=MAX_DIMENSIONS, description="per input dimension: the first cell (absolute) or the offset (center)")
    upper: list[Annotated[int, Field(ge=0)]] = Field(min_length=1, max_length=MAX_DIMENSIONS, description="per input dimension: the end cell, exclusive (absolute) or the window's size (center)")
    anchor: Literal["absolute", "center"] = Field("absolute", description="how `lower` and `upper` are read")
    squeeze: bool = Field(False, description="drop the dimensions the slice leaves with one cell (as Cedar, whose 1 x 1 matrix is 0-D and 1 x N is 1-D)")

    @model_validator(mode="after")
    def _as_many_lower_as_upper(self) -> "MatrixSliceElement":
        if len(self.lower) != len(self.upper):
            raise ValueError(f"`lower` has {len(self.lower)} values and `upper` {len(self.upper)}; give one of each per input dimension")
        return self


class ThresholdElement(_Processing):
    """out = [in > lower] * [in <= upper] cell by cell, for the bounds applied (Cedar Threshold, float input,
    max value 1): the lower bound alone gives [in > lower], the upper alone [in <= upper], neither the input."""

    kind: Literal["threshold"] = Field(description="1 where the input is between the bounds, else 0")
    lower: Optional[float] = Field(0.0, description="the lower bound (strict: in > lower); null: not applied")
    upper: Optional[float] = Field(None, description="the upper bound (inclusive: in <= upper); null: not applied")


class NormalizationElement(_Processing):
    """out = in / ||in|| (Cedar Normalization), the norm over every cell, or with ``along`` over each line of
    cells along that dimension (each line divided by its own norm); a zero norm counts as 1."""

    kind: Literal["normalization"] = Field(description="divide the input by its norm")
    norm: Literal["l1", "l2", "inf"] = Field("l2", description="l1: sum of |x|; l2: sqrt of sum of x^2; inf: max |x|")
    along: Optional[Annotated[int, Field(ge=0, lt=MAX_DIMENSIONS)]] = Field(None, description="normalise each line along this dimension by its own norm; null: the whole input")


class RemoveMeanElement(_Processing):
    """out = in - mean(in), the mean over every cell (Cedar RemoveMean)."""

    kind: Literal["remove_mean"] = Field(description="subtract the mean over all cells")


class ConstVectorElement(ElementBase):
    """A constant vector: out[i] = values[i] (Cedar ConstVector)."""

    kind: Literal["const_vector"] = Field(description="a constant 1-D vector of given values")
    values: list[float] = Field(min_length=1, max_length=MAX_CELLS, description="the entries, one per cell")

    @property
    def shape(self) -> list[int]:
        """One dimension, one cell per value."""
        return [len(self.values)]



class RateToSpaceCodeElement(_Processing):
    """Rate code to space code (Cedar RateMatrixToSpaceCode): one more dimension of ``bins`` cells; for each cell
    of the 1-D or 2-D ``input`` (the bin map) with t = (in - lower) / (upper - lower) in [0, 1], the cell
    k = floor(t (bins - 1) + 1/2) of the new dimension holds the ``values`` input there (1 when unconnected),
    every other cell 0 (dfc.semantics.cedar.rate_code.rate_matrix_to_space_code)."""

    kind: Literal["rate_to_space_code"] = Field(description="place each input cell's value as a 1 (or its `values` entry) in one of `bins` cells of a new last dimension")
    bins: Annotated[int, Field(ge=1, le=MAX_CELLS)] = Field(10, description="cells of the new last dimension")
    lower: float = Field(0.0, description="the rate that maps to the first bin")
    upper: float = Field(1.0, description="the rate that maps to the last bin")

    @model_validator(mode="after")
    def _an_interval(self) -> "RateToSpaceCodeElement":
        if self.lower == self.upper:
            raise ValueError(f"`lower` and `upper` are both {self.lower:g}; the rates need an interval")
        return self


class ScalarDivisionElement(_Processing):
    """out = in / d, d the 0-D `divisor` input (Cedar ScalarDivision); with ``treat_zero`` a divisor |d| <= FLT_EPSILON
    (float32's, 1.19e-7; also an unconnected divisor, 0) is replaced by ``replacement``."""

    kind: Literal["scalar_division"] = Field(description="divide the input by a 0-D divisor")
    treat_zero: bool = Field(True, description="replace a divisor within FLT_EPSILON of 0 (Cedar's `treat division by zero`)")
    replacement: float = Field(1e-6, description="the divisor used instead (Cedar's `zero divisor replacement`)")

    @model_validator(mode="after")
    def _a_divisor(self) -> "ScalarDivisionElement":
        if self.treat_zero and self.replacement == 0.0:
            raise ValueError("`replacement` 0 would divide by zero; give a number other than 0")
        return self


class KernelConvolutionElement(_Processing):
    """out = k * in, the kernel k the `kernel` input of shape ``kernel_shape`` (Cedar's Convolution by its `kernel`
    input): a true convolution of the input's size, the kernel's cell (K - 1) // 2 (``alternate_even_centre``:
    K // 2) over the output cell, ``border`` as Cedar's OpenCV engine applies it (dfc.semantics.cedar.convolution_input);
    a 0-D kernel (``kernel_shape: []``, Cedar's 1 x 1 matrix) scales the input: out = k·in."""

    kind: Literal["kernel_convolution"] = Field(description="convolve the input by the kernel given at the `kernel` slot")
    kernel_shape: Annotated[Shape, Field(max_length=2)] = Field(description="the kernel input's shape: the input's dimensionality (1-D or 2-D), or [] (0-D)")
    border: Border = Field("zero", description="border treatment")
    alternate_even_centre: bool = Field(False, description="an even kernel axis centred on cell K // 2 instead of (K - 1) // 2 (Cedar's `alternate even kernel center`)")


MAX_SCALARS = 255
"""Slots of a scalars_to_vector (Cedar's ScalarsToVector takes at most 255 entries)."""


class ScalarsToVectorElement(ElementBase):
    """A vector of 0-D inputs (Cedar ScalarsToVector): out[i] = the input at slot ``scalar_i``, 0 where nothing is
    connected; ``size`` cells (one cell: 0-D, Cedar's 1 x 1 matrix)."""

    kind: Literal["scalars_to_vector"] = Field(description="a 1-D vector assembled from 0-D inputs, one per slot scalar_0, scalar_1, ...")
    size: Annotated[int, Field(ge=1, le=MAX_SCALARS)] = Field(description="cells (slots scalar_0 .. scalar_<size - 1>)")

    @property
    def shape(self) -> list[int]:
        return [self.size] if self.size > 1 else []


class SpatialTemplateElement(ElementBase):
    """A static log-polar Gaussian cone (Cedar SpatialTemplate): for the cell (i, j) relative to the centre,
    x = i - (rows - 1)/2, y = j - (cols - 1)/2, theta = atan2(y, x) wrapped into (mu_theta - pi, mu_theta + pi],
    r = ln sqrt(x^2 + y^2): out = exp(-(theta - mu_theta)^2 / (2 sigma_theta^2) - (r - mu_r)^2 / (2 sigma_r^2)),
    0 at the centre cell (dfc.semantics.cedar.sources.spatial_template). ``variant: gaussian_sigmoid`` is the older
    SpatialTemplate (no mu_theta): (x, y) swapped with ``horizontal``, s = -1 with ``invert_sides`` (else 1),
    theta = atan2(y, s x) unwrapped, out = (1 - w) g + w s f(x), g the Gaussian above with mu_theta 0, w
    ``sigmoid_weight``, f ``sigmoid`` (dfc.semantics.cedar.templates.spatial_template_sigmoid)."""

    kind: Literal["spatial_template"] = Field(description="a static cone-shaped template of a spatial relation")
    shape: Annotated[Shape, Field(min_length=2, max_length=2)]
    mu_theta: float = Field(0.0, ge=-math.pi, le=math.pi, description="the cone's direction (radians; 0 along the rows, pi/2 along the columns)")
    sigma_theta: float = Field(0.25, gt=0, description="the cone's angular width (radians)")
    mu_r: float = Field(15.0, ge=0, description="the preferred log distance from the centre, ln(cells)")
    sigma_r: float = Field(100.0, gt=0, description="the width in log distance")
    variant: Literal["gaussian", "gaussian_sigmoid"] = Field("gaussian", description="gaussian: Cedar's current SpatialTemplate; gaussian_sigmoid: its older one")
    invert_sides: bool = Field(False, description="gaussian_sigmoid: the cone along -x, the sigmoid subtracted")
    horizontal: bool = Field(False, description="gaussian_sigmoid: x and y swapped (the pattern turned by 90 degrees)")
    sigmoid_weight: float = Field(0.475, ge=0, le=1, description="gaussian_sigmoid: the sigmoid's weight w (Cedar's `sigma sigmoid fw`)")
    sigmoid: Sigmoid = Field(default_factory=default_field_sigmoid, description="gaussian_sigmoid: f, of x; default abs, beta 100, threshold 0")

    @model_validator(mode="after")
    def _no_direction_in_the_older_variant(self) -> "SpatialTemplateElement":
        if self.variant == "gaussian_sigmoid" and self.mu_theta != 0.0:
            raise ValueError("the gaussian_sigmoid variant has no `mu_theta` (its cone points along x; turn it with `horizontal`, `invert_sides`)")
        return self


class NormElement(_Processing):
    """out = sqrt(sum of in^2) over every cell, 0-D (Cedar Norm: cv::norm, its L2 norm); one input coupling."""

    kind: Literal["norm"] = Field(description="the L2 norm of the input, a 0-D output")


class SineElement(_Processing):
    """out = factor * sin(in), cell by cell (Cedar SinusDynamics: factor = -lambda)."""

    kind: Literal["sine"] = Field(description="factor times the sine of the input, cell by cell")
    factor: float = Field(1.0, description="the amplitude (Cedar SinusDynamics: -lambda)")


class SwitchElement(ElementBase):
    """out = g * input + (1 - g) * other, g the 0-D `factor` input (0 when unconnected), or its sign (-1, 0, 1)
    with ``binary`` (Cedar Switch: input 1, input 2, factor; `make binary`)."""

    kind: Literal["switch"] = Field(description="a blend of the inputs `input` and `other` by a 0-D `factor` input")
    binary: bool = Field(False, description="use the sign of the factor (-1, 0 or 1), Cedar's `make binary`")
    shape: Optional[Shape] = Field(None, description="expected output shape (checked); inferred when omitted")


ElementSpec = Annotated[
    Union[
        FieldElement, MemoryTraceElement, SlowBoostElement, IterativeBoostElement, SpaceToRateCodeElement,
        BoostElement, GaussInputElement, BoxInputElement, HebbianElement, InputPortElement, OutputPortElement,
        GainElement, ProjectionElement, ConvolutionElement, SumElement, ProductElement, ResizeElement,
        TransferFunctionElement, FlipElement, MatrixSliceElement, ThresholdElement, NormalizationElement,
        RemoveMeanElement, ConstVectorElement, SpatialTemplateElement, ScalarsToVectorElement,
        KernelConvolutionElement, RateToSpaceCodeElement, ScalarDivisionElement, NormElement, SineElement,
        SwitchElement,
    ],
    Field(discriminator="kind"),
]

DYNAMIC_KINDS = kinds_with("dynamic")
SOURCE_KINDS = kinds_with("source")
PROCESSING_KINDS = kinds_with("processing")
