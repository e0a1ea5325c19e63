"""Cedar's Resize step (``cedar.processing.Resize``), read from cedar/processing/steps/Resize.cpp.

Parameters: ``output size`` (one size per input dimension) and ``interpolation`` (LINEAR, NEAREST, AREA,
CUBIC, LANCZOS4; the values of OpenCV's ``cv::InterpolationFlags``).

* 1-D: Cedar first makes the input a column (``canonicalRowVector`` transposes a 1 x N row to N x 1) and calls
  ``cv::resize`` to ``cv::Size(width 1, height n_out)``: a resize along the rows only, the single column kept.
* 2-D: ``cv::resize`` to ``cv::Size(width = output size[1], height = output size[0])``.
* >= 3-D: only LINEAR, Cedar's own mapping (not cv::resize): for output index t along a dimension with input
  size n and output size m, the source position is s = t·n/m (no half-cell shift); lo = floor(s),
  hi = min(ceil(s), n − 1), d = s − lo. Along the last dimension the two samples combine as
  d·(x[lo] − x[hi]) + x[hi] = d·x[lo] + (1 − d)·x[hi] — the weights swapped with respect to ordinary linear
  interpolation (a Cedar bug, kept: it is what Cedar computes); along every other dimension the recursion
  combines (1 − d)·a + d·b where, by the bit rule of ``linearInterpolationNDRecursion``, a is the value taken at
  hi and b the value taken at lo, i.e. the same swap. So each dimension weighs lo by d and hi by 1 − d.

cv::resize's rules (OpenCV imgproc/resize.cpp; the functions below are held to ``cv2.resize`` in the tests):
with scale = n_in / n_out per axis,

* LINEAR: s = (t + ½)·scale − ½, clamped to [0, n − 1]; x[⌊s⌋]·(1 − f) + x[⌊s⌋ + 1]·f. (OpenCV computes the
  weights in float32, so float64 results agree to ~1e-7 relative.)
* NEAREST: index ⌊t·scale⌋, at most n − 1 (no half-cell shift: not centre-aligned).
* AREA: when no axis is enlarged, each output cell is the mean of the input over [t·scale, (t + 1)·scale)
  (fractional cells weighted by their overlap); when an axis is enlarged it is a linear interpolation with
  s = ⌊t·scale⌋ and f = frac((t + 1) − (s + 1)/scale) (0 if ≤ 0), on every axis.
* CUBIC: s as LINEAR; 4 taps x[⌊s⌋ − 1 … ⌊s⌋ + 2] with Keys' cubic, A = −0.75, indices clamped (edge
  repeated).
* LANCZOS4: s as LINEAR; 8 taps x[⌊s⌋ − 3 … ⌊s⌋ + 4], weights sinc(u)·sinc(u/4) normalised to sum 1,
  indices clamped.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

INTERPOLATIONS = ("LINEAR", "NEAREST", "AREA", "CUBIC", "LANCZOS4")
OPENCV_METHODS = {"opencv_nearest": "NEAREST", "opencv_area": "AREA", "opencv_cubic": "CUBIC", "opencv_lanczos4": "LANCZOS4"}
"""dfc ``resize`` methods that are cv::resize interpolations (dfc's ``linear`` is INTER_LINEAR; its ``nearest``,
centre-aligned, is not INTER_NEAREST)."""


def _clamp(index: np.ndarray, n: int) -> np.ndarray:
    return np.clip(index, 0, n - 1)


def _two_taps(row: np.ndarray, lo: int, f: float) -> None:
    """row[lo] += 1 − f, row[lo + 1] += f, with cv::resize's clamping at both ends (weight 1 on the edge cell)."""
    n = row.shape[0]
    if lo < 0:
        lo, f = 0, 0.0
    if lo >= n - 1:
        lo, f = n - 1, 0.0
    row[lo] += 1.0 - f
    if f:
        row[lo + 1] += f


def _linear_weights(n_in: int, n_out: int) -> np.ndarray:
    """(n_out, n_in) matrix of cv::resize INTER_LINEAR along one axis."""
    scale = n_in / n_out
    w = np.zeros((n_out, n_in))
    for t in range(n_out):
        s = (t + 0.5) * scale - 0.5
        _two_taps(w[t], math.floor(s), s - math.floor(s))
    return w


def _nearest_weights(n_in: int, n_out: int) -> np.ndarray:
    scale = n_in / n_out
    w = np.zeros((n_out, n_in))
    for t in range(n_out):
        w[t, min(math.floor(t * scale), n_in - 1)] = 1.0
    return w


def _area_down_weights(n_in: int, n_out: int) -> np.ndarray:
    """Mean over [t·scale, (t + 1)·scale), fractional edge cells by overlap (no axis enlarged)."""
    scale = n_in / n_out
    w = np.zeros((n_out, n_in))
    for t in range(n_out):
        a, b = t * scale, (t + 1) * scale
        width = min(scale, n_in - a)
        for i in range(math.floor(a), min(math.ceil(b), n_in)):
            overlap = min(b, i + 1) - max(a, i)
            if overlap > 1e-3 or (overlap > 0 and a <= i and i + 1 <= b):
                w[t, i] = overlap / width
    return w


def _area_up_weights(n_in: int, n_out: int) -> np.ndarray:
    """INTER_AREA when some axis is enlarged: linear with s = floor(t·scale), f = frac((t+1) − (s+1)/scale)."""
    scale = n_in / n_out
    w = np.zeros((n_out, n_in))
    for t in range(n_out):
        s = math.floor(t * scale)
        f = (t + 1) - (s + 1) / scale
        _two_taps(w[t], s, 0.0 if f <= 0 else f - math.floor(f))
    return w


def _cubic_coefficients(f: float) -> list[float]:
    a = -0.75
    c0 = ((a * (f + 1) - 5 * a) * (f + 1) + 8 * a) * (f + 1) - 4 * a
    c1 = ((a + 2) * f - (a + 3)) * f * f + 1
    c2 = ((a + 2) * (1 - f) - (a + 3)) * (1 - f) * (1 - f) + 1
    return [c0, c1, c2, 1.0 - c0 - c1 - c2]


def _lanczos4_coefficients(f: float) -> list[float]:
    if f < np.finfo(np.float32).eps:
        return [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0]
    c = []
    for i in range(8):
        u = f + 3 - i
        c.append(math.sin(math.pi * u) * math.sin(math.pi * u / 4) / (math.pi**2 * u * u / 4))
    total = sum(c)
    return [x / total for x in c]


def _kernel_weights(n_in: int, n_out: int, taps: int) -> np.ndarray:
    scale = n_in / n_out
    w = np.zeros((n_out, n_in))
    for t in range(n_out):
        s = (t + 0.5) * scale - 0.5
        lo = math.floor(s)
        f = s - lo
        coefficients = _cubic_coefficients(f) if taps == 4 else _lanczos4_coefficients(f)
        first = lo - (taps // 2 - 1)
        for k, c in enumerate(coefficients):
            w[t, min(max(first + k, 0), n_in - 1)] += c
    return w


def axis_weights(n_in: int, n_out: int, interpolation: str, enlarged: bool = False) -> np.ndarray:
    """The (n_out, n_in) matrix cv::resize applies along one axis (``enlarged``: some axis grows, for AREA)."""
    if interpolation == "LINEAR":
        return _linear_weights(n_in, n_out)
    if interpolation == "NEAREST":
        return _nearest_weights(n_in, n_out)
    if interpolation == "AREA":
        return _area_up_weights(n_in, n_out) if enlarged else _area_down_weights(n_in, n_out)
    if interpolation == "CUBIC":
        return _kernel_weights(n_in, n_out, 4)
    if interpolation == "LANCZOS4":
        return _kernel_weights(n_in, n_out, 8)
    raise ValueError(f"interpolation {interpolation!r}: one of {', '.join(INTERPOLATIONS)}")


def cv_resize(x: np.ndarray, rows: int, cols: int, interpolation: str) -> np.ndarray:
    """``cv::resize(x, cv::Size(cols, rows), 0, 0, interpolation)`` of a 2-D array, separably."""
    x = np.asarray(x, dtype=np.float64)
    enlarged = rows > x.shape[0] or cols > x.shape[1]
    wr = axis_weights(x.shape[0], rows, interpolation, enlarged)
    wc = axis_weights(x.shape[1], cols, interpolation, enlarged)
    return wr @ x @ wc.T


def nd_linear_weights(n_in: int, n_out: int) -> np.ndarray:
    """(n_out, n_in) matrix of Cedar's own N-D linear mapping along one axis: s = t·n_in/n_out, lo weighted by d,
    hi by 1 − d (the swap of linearInterpolationND)."""
    w = np.zeros((n_out, n_in))
    for t in range(n_out):
        s = t * n_in / n_out
        lo, hi = math.floor(s), min(math.ceil(s), n_in - 1)
        d = s - lo
        w[t, lo] += d
        w[t, hi] += 1.0 - d
    return w


def nd_linear(x: np.ndarray, out_shape: Sequence[int]) -> np.ndarray:
    """Cedar's own N-D linear mapping (>= 3-D): lo weighted by d, hi by 1 − d on every dimension."""
    y = np.asarray(x, dtype=np.float64)
    for axis, m in enumerate(out_shape):
        w = nd_linear_weights(y.shape[axis], m)
        y = np.moveaxis(np.tensordot(w, np.moveaxis(y, axis, 0), axes=(1, 0)), 0, axis)
    return y


def axis_matrices(in_shape: Sequence[int], out_shape: Sequence[int], interpolation: str) -> list[np.ndarray]:
    """The (out_d, in_d) matrix per dimension whose successive application is Cedar's Resize of ``in_shape``
    to ``out_shape`` (every cv::resize interpolation of a float image is separable): 1-D as Cedar's N x 1
    column (the single column kept), 2-D by cv::resize, >= 3-D by Cedar's own linear mapping."""
    if interpolation == "ND_LINEAR" or len(in_shape) > 2:
        return [nd_linear_weights(n, m) for n, m in zip(in_shape, out_shape)]
    enlarged = any(m > n for n, m in zip(in_shape, out_shape))
    return [axis_weights(n, m, interpolation, enlarged) for n, m in zip(in_shape, out_shape)]


def resize(x: np.ndarray, output_size: Sequence[int], interpolation: str = "LINEAR") -> np.ndarray:
    """What Cedar's Resize outputs for input ``x`` (dfc shapes: (N,) or (rows, cols) or N-D)."""
    x = np.asarray(x, dtype=np.float64)
    size = [int(s) for s in output_size]
    if x.ndim != len(size) or x.ndim == 0:
        raise ValueError(f"output size {size} for an input of shape {list(x.shape)}: one size per input dimension")
    if interpolation not in INTERPOLATIONS:
        raise ValueError(f"interpolation {interpolation!r}: one of {', '.join(INTERPOLATIONS)}")
    if x.ndim == 1:
        return cv_resize(x.reshape(-1, 1), size[0], 1, interpolation).reshape(size[0])
    if x.ndim == 2:
        return cv_resize(x, size[0], size[1], interpolation)
    if interpolation != "LINEAR":
        raise ValueError(f"Cedar resizes {x.ndim}-D matrices with LINEAR only (it asserts so), not {interpolation}")
    return nd_linear(x, size)
