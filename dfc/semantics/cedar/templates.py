"""Cedar's SpatialTemplate in its older version (cedar/processing/sources/SpatialTemplate.cpp at commit 58e892d,
copyright 2011-2017; the current version, commits c505d9d and 0acb2f8, is ``dfc.semantics.cedar.sources.spatial_template``).

Parameters: ``invert sides`` s (-1 when true, else 1), ``horizontal pattern``, ``size x`` x ``size y`` (rows x
columns, default 10 x 10), ``sigma th hor`` σθ (0.25), ``mu r`` μr (an integer, 15), ``sigma r`` σr (100),
``sigma sigmoid fw`` c (0.475) and ``sigmoid`` f (a transfer function, default AbsSigmoid(θ 0, β 100)). For the cell
(i, j): x' = i − (size x − 1)/2, y' = j − (size y − 1)/2; (x, y) = (x', y'), or (y', x') with ``horizontal
pattern`` (the pattern turned by 90°);

    θ = atan2(y, s·x),  r = ln √(x² + y²),
    g = exp(−θ²/(2σθ²) − (r − μr)²/(2σr²))  (g = 0 at the centre cell),
    out = (1 − c)·g + c·s·f(x).

Unlike the current version there is no ``mu th`` (the cone points along +x, or −x with ``invert sides``, and θ is
not wrapped), and a sigmoid along x strengthens one side of the pattern and, with s = −1, subtracts from the other.
"""

from __future__ import annotations

import math
from typing import Any, Callable

import numpy as np

from dfc.semantics.cedar.sources import spatial_template
from dfc.semantics.sigmoid import sigmoid


def spatial_template_sigmoid(size_x: int = 10, size_y: int = 10, sigma_th: float = 0.25, mu_r: float = 15.0, sigma_r: float = 100.0, weight: float = 0.475,
                             f: Callable[[float], float] = lambda x: 0.5 * (1 + 100 * x / (1 + 100 * abs(x))), invert_sides: bool = False, horizontal: bool = False) -> np.ndarray:
    """The older SpatialTemplate's pattern, shape (size x, size y); ``f`` its sigmoid (default AbsSigmoid(0, 100))."""
    s = -1.0 if invert_sides else 1.0
    out = np.zeros((int(size_x), int(size_y)))
    for i in range(int(size_x)):
        for j in range(int(size_y)):
            xs, ys = i - (size_x - 1) / 2.0, j - (size_y - 1) / 2.0
            x, y = (ys, xs) if horizontal else (xs, ys)
            th = math.atan2(y, s * x)
            g = 0.0 if x == 0 and y == 0 else math.exp(-0.5 * th**2 / sigma_th**2 - 0.5 * (math.log(math.sqrt(x * x + y * y)) - mu_r) ** 2 / sigma_r**2)
            out[i, j] = (1 - weight) * g + weight * s * f(x)
    return out


def template_of(spec: Any) -> np.ndarray:
    """The pattern of a dfc ``spatial_template`` element (its ``variant``: the current or the older SpatialTemplate)."""
    rows, cols = spec.shape
    if spec.variant == "gaussian_sigmoid":
        def f(x: float) -> float:
            return float(sigmoid(spec.sigmoid, np.float64(x)))
        return spatial_template_sigmoid(rows, cols, spec.sigma_theta, spec.mu_r, spec.sigma_r, spec.sigmoid_weight, f, spec.invert_sides, spec.horizontal)
    return spatial_template(rows, cols, spec.mu_theta, spec.sigma_theta, spec.mu_r, spec.sigma_r)
