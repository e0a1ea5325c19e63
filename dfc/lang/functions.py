"""The functions an element applies, as the file writes them: transfer functions ("sigmoids") f(u), kernels
(Gaussian, difference of Gaussians, box, literal arrays; by name or inline) and noise. Each class's docstring
states its equation; ``dfc.lang.schema`` is the format they belong to."""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal, Optional, Union

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    Discriminator,
    Field,
    Tag,
    WithJsonSchema,
    model_validator,
)

from dfc.lang.values import (
    MAX_DIMENSIONS,
    MAX_KERNEL_CELLS,
    Name,
    NonNegativeFloat,
    PerDimCount,
    PerDimFloat,
    PerDimPositive,
    PositiveFloat,
    Strict,
    _Shorthand,
    _as_list,
)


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
