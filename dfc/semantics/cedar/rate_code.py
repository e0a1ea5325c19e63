"""Cedar's rate-code dynamics.

SpaceToRateCode (cedar/dynamics/steps/SpaceToRateCode.cpp, ``cedar.dynamics.SpaceToRateCode``, a looped step):
a 0-D state x relaxing to the centre of mass of its 1-D input a (usually a field's f(u)),

    τ dx/dt = −s·x + o,   s = Σ_i a_i,   o = Σ_i p_i·a_i,

with positions p = ``cedar::aux::math::ramp(n, lowerLimit, upperLimit)`` (defaults 0 and 1; cedar/auxiliaries/
math/tools.h, commit fbb01b2: step = (upper − lower)/(n − 1), p_0 = lower, p_{i+1} = p_i + step accumulated in
double, n > 1; an older tools.h, commit 012c7d0, divides by n instead, so its last cell sits one step short of
upper). Parameters ``tau`` (100 ms), ``jump to fixed point`` (false), ``use cyclic mean`` (false; not
implemented here). Each Cedar step of length dt is integrated in sub-steps: h = dt, or h = τ/s when
h·s/τ ≥ 2 (the stability bound); T = ⌊dt/h⌋ sub-steps of h and a rest h_r = dt − T·h, in closed form:
v = 1 − h·s/τ, v_r = 1 − h_r·s/τ, S_T = (1 − v^T)/(1 − v) (T when v = 1),

    x ← v_r·(v^T·x + h·o/τ·S_T) + h_r·o/τ.

``jump to fixed point``: x ← o/s at once. The buffer ``fix point`` is o/s; for s = 0 (no peak) one stored
version of the file (commit 038bcee) sets it, and the jump, to 0 ("workaround"), another (eeda0d6, without the
jump option) divides, giving NaN: ``nan_if_no_peak`` chooses. Cedar holds x in float32; these functions in float64.

RateMatrixToSpaceCode (cedar/dynamics/steps/RateMatrixToSpaceCode.cpp and .h): input ``bin map`` B (1-D N x 1
or 2-D), optional ``values`` V of the same size; ``lower limit`` l (0), ``upper limit`` u (1), ``number of
bins`` K (10). Output N x K (1-D) or rows x cols x K (2-D), 0 except out[..., k] = V (or 1) where
k = round((B − l)/(u − l)·(K − 1)) for (B − l)/(u − l) in [0, 1] (NaN and out-of-range entries place nothing).
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np


def ramp(n: int, lower: float = 0.0, upper: float = 1.0) -> np.ndarray:
    """The positions of SpaceToRateCode's cells: Cedar's ramp, the step accumulated (see the module docstring)."""
    if int(n) < 2:
        raise ValueError(f"Cedar's ramp needs at least 2 cells, not {n}")
    step = (upper - lower) / (int(n) - 1)
    values, value = [], float(lower)
    for _ in range(int(n)):
        values.append(value)
        value += step
    return np.array(values)


def space_to_rate_fixed_point(a: np.ndarray, positions: np.ndarray, nan_if_no_peak: bool = False) -> float:
    """o/s, the centre of mass of a (0 or NaN when s = 0)."""
    s = float(np.sum(a))
    if s == 0:
        return math.nan if nan_if_no_peak else 0.0
    return float(np.sum(np.asarray(a) * positions)) / s


def space_to_rate_step(x: float, a: np.ndarray, positions: np.ndarray, dt_ms: float, tau_ms: float = 100.0, jump: bool = False, nan_if_no_peak: bool = False) -> float:
    """One Cedar Euler step of SpaceToRateCode with its adaptive sub-steps (closed form)."""
    a = np.asarray(a, dtype=np.float64)
    if a.ndim != 1 or len(positions) != a.shape[0]:
        raise ValueError("SpaceToRateCode takes a 1-D input and one position per cell")
    if jump:
        return space_to_rate_fixed_point(a, positions, nan_if_no_peak)
    s = float(np.sum(a))
    o = float(np.sum(a * positions))
    h = dt_ms
    if h / tau_ms * s >= 2:
        h = tau_ms / s
    steps = math.floor(dt_ms / h)
    h_r = dt_ms - h * steps
    v = 1.0 - h * s / tau_ms
    v_r = 1.0 - h_r * s / tau_ms
    v_t = v**steps
    s_t = (1 - v_t) / (1 - v) if v != 1.0 else float(steps)
    return v_r * (v_t * x + h * o / tau_ms * s_t) + h_r * o / tau_ms


def rate_to_bin(value: float, lower: float, upper: float, bins: int) -> int:
    """The bin of one rate value, -1 outside [lower, upper] or for NaN (RateMatrixToSpaceCode.h)."""
    t = (value - lower) / (upper - lower)
    if t >= 0.0 and t <= 1.0:
        return int(math.floor(t * (bins - 1) + 0.5))  # t >= 0: Cedar's round is floor(x + 0.5) here
    return -1


def rate_matrix_to_space_code(bin_map: np.ndarray, lower: float = 0.0, upper: float = 1.0, bins: int = 10, values: Optional[np.ndarray] = None) -> np.ndarray:
    """One more dimension of K bins, value (or 1) in the bin of each entry (RateMatrixToSpaceCode.cpp)."""
    b = np.asarray(bin_map, dtype=np.float64)
    if b.ndim not in (1, 2):
        raise ValueError(f"the bin map must be 1-D or 2-D, not shape {list(b.shape)}")
    if values is not None and np.shape(values) != b.shape:
        values = None  # Cedar ignores a `values` input of another size
    if lower == upper:
        upper = lower + 0.1  # Cedar resets the upper limit so
    out = np.zeros(b.shape + (int(bins),))
    for index in np.ndindex(*b.shape):
        k = rate_to_bin(float(b[index]), lower, upper, int(bins))
        if k != -1:
            out[index + (k,)] = 1.0 if values is None else float(np.asarray(values)[index])
    return out
