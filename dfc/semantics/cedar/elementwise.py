"""Cedar's element-wise steps. Each function states its equation and the Cedar file it was read from.

* ComponentMultiply (cedar/processing/steps/ComponentMultiply.cpp, class id ``cedar.processing.ComponentMultiply``;
  older files ``cedar.processing.steps.ComponentMultiply``): the ``operands`` collection; out = 1, then for each
  operand in order out = x·out when x is 0-D (a scalar factor) else out = out ⊙ x. Non-0-D operands must share
  one size; the output takes it (all 0-D: 0-D). Equal to dfc's ``product`` (pointwise, 0-D inputs broadcast).
* Flip (Flip.cpp): ``flipped dimensions`` (bools, one per dimension; legacy ``flip first dimension`` /
  ``flip second dimension``): out[i] = x[n − 1 − i] along every flipped dimension (cv::flip), 1-D to 3-D.
* TransferFunction (TransferFunction.cpp, ``cedar.processing.TransferFunction``, formerly
  ``cedar.processing.Sigmoid``): out = f(x) with the parameter ``function`` (formerly ``sigmoid``), default
  AbsSigmoid(θ 0, β 100); the sigmoids are dfc's (dfc.semantics.sigmoid).
* Threshold (Threshold.cpp): for float input, max value 1; lower = [x > θ_l] (cv::THRESH_BINARY, strict),
  upper = [x ≤ θ_u] (THRESH_BINARY_INV); out = lower·upper (bitwise and of the 0/1 floats) when both apply,
  the applied one alone, or x when neither (``apply lower threshold``, ``apply upper threshold``, defaults
  true; ``lower threshold`` 0, ``upper threshold`` 255). 0-D to 2-D.
* Normalization (Normalization.cpp, NormalizationType.cpp): ``normalization type`` None | InfinityNorm |
  L1Norm | L2Norm (default L2Norm), ``normalized dimensions`` (bools). All dimensions (or as many flags set as
  the input has dimensions): out = x / ‖x‖ (cv::norm; a zero norm counts as 1). One dimension of a 3-D input:
  every 1-D line along it divided by its own norm. Other cases Cedar throws (not implemented).
* MatrixTypeConverter (MatrixTypeConverter.cpp): ``target type`` (Float, Double, ...): a cast; in float it is
  the identity (dfc computes in float64 or float32 throughout).
* RemoveMean (RemoveMean.cpp): input ``matrix``, output ``mean-free matrix`` = x − mean(x) over all cells.
* ScalarDivision (ScalarDivision.cpp): inputs ``matrix`` and ``divisor`` (0-D), output ``result`` = x / d; with
  ``treat division by zero`` (default true) a divisor |d| ≤ FLT_EPSILON (float32's, 1.19e-7) is replaced by
  ``zero divisor replacement`` (default 1e-6).
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

NORMS = ("None", "InfinityNorm", "L1Norm", "L2Norm")


def component_multiply(operands: Sequence[np.ndarray]) -> np.ndarray:
    """out = Π operands, 0-D operands as scalar factors (ComponentMultiply.cpp)."""
    arrays = [np.asarray(x, dtype=np.float64) for x in operands]
    shapes = {a.shape for a in arrays if a.ndim}
    if len(shapes) > 1:
        raise ValueError(f"operands of different sizes {sorted(shapes)} (Cedar's SameSizedCollection check)")
    out = np.ones(next(iter(shapes)) if shapes else ())
    for a in arrays:
        out = float(a) * out if a.ndim == 0 else out * a
    return out


def flip(x: np.ndarray, flipped: Sequence[bool]) -> np.ndarray:
    """out[i] = x[n − 1 − i] along each flipped dimension (Flip.cpp, cv::flip)."""
    x = np.asarray(x, dtype=np.float64)
    if not 1 <= x.ndim <= 3 or len(flipped) != x.ndim:
        raise ValueError(f"`flipped dimensions` {list(flipped)} for a {x.ndim}-D input (Cedar flips 1-D to 3-D, one flag per dimension)")
    axes = tuple(d for d, f in enumerate(flipped) if f)
    return np.flip(x, axis=axes).copy() if axes else x.copy()


def transfer_function(x: np.ndarray, sigmoid: Any) -> np.ndarray:
    """out = f(x), f one of dfc's sigmoids (a dfc sigmoid spec; TransferFunction.cpp)."""
    from dfc.semantics.sigmoid import sigmoid as apply

    return apply(sigmoid, np.asarray(x, dtype=np.float64))


def threshold(x: np.ndarray, lower: float = 0.0, upper: float = 255.0, apply_lower: bool = True, apply_upper: bool = True) -> np.ndarray:
    """[x > lower]·[x ≤ upper] for the applied bounds, x unchanged when none is (Threshold.cpp, float input)."""
    x = np.asarray(x, dtype=np.float64)
    low = (x > lower).astype(np.float64)
    high = (x <= upper).astype(np.float64)
    if apply_lower and apply_upper:
        return low * high
    if apply_lower:
        return low
    if apply_upper:
        return high
    return x.copy()


def _norm(x: np.ndarray, kind: str) -> float:
    if kind == "InfinityNorm":
        value = float(np.max(np.abs(x))) if x.size else 0.0
    elif kind == "L1Norm":
        value = float(np.sum(np.abs(x)))
    else:
        value = float(np.sqrt(np.sum(x * x)))
    return value if value != 0.0 else 1.0


def normalization(x: np.ndarray, kind: str = "L2Norm", dimensions: Sequence[bool] | None = None) -> np.ndarray:
    """x / ‖x‖ over all dimensions, or each line along the one flagged dimension of a 3-D input (Normalization.cpp)."""
    x = np.asarray(x, dtype=np.float64)
    if kind not in NORMS:
        raise ValueError(f"normalization type {kind!r}: one of {', '.join(NORMS)}")
    if kind == "None":
        return x.copy()
    flags = list(dimensions) if dimensions is not None else [True] * x.ndim
    if x.ndim <= sum(flags):
        return x / _norm(x, kind)
    if sum(flags) == 1 and x.ndim == 3:
        axis = flags.index(True)
        moved = np.moveaxis(x, axis, -1)
        out = np.empty_like(moved)
        for index in np.ndindex(*moved.shape[:-1]):
            out[index] = moved[index] / _norm(moved[index], kind)
        return np.moveaxis(out, -1, axis)
    raise ValueError(f"normalizing {sum(flags)} of {x.ndim} dimensions: Cedar does not implement it")


def matrix_type_converter(x: np.ndarray) -> np.ndarray:
    """A cast (MatrixTypeConverter.cpp): the identity in float."""
    return np.asarray(x, dtype=np.float64).copy()


def remove_mean(x: np.ndarray) -> np.ndarray:
    """x − mean(x) (RemoveMean.cpp)."""
    x = np.asarray(x, dtype=np.float64)
    return x - float(np.mean(x))


FLT_EPSILON = float(np.finfo(np.float32).eps)


def scalar_division(x: np.ndarray, divisor: float, treat_zero: bool = True, replacement: float = 1e-6) -> np.ndarray:
    """x / d, a near-zero d replaced when ``treat division by zero`` (ScalarDivision.cpp)."""
    x = np.asarray(x, dtype=np.float64)
    if treat_zero and abs(divisor) <= FLT_EPSILON:
        return x / replacement
    return x / divisor
