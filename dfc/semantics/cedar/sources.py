"""Cedar's constant and template sources.

* ConstMatrix (cedar/processing/sources/ConstMatrix.cpp): ``sizes`` (two, default 50 x 50), ``value`` (1):
  out = value everywhere, a sizes[0] x sizes[1] matrix (Cedar reads only the first two sizes).
* ConstVector (cedar/processing/steps/ConstVector.cpp): ``number of vector entries`` N, ``entries``: the N x 1
  column of the entries (entries beyond N ignored, missing ones 0).
* BoxInput (cedar/processing/sources/BoxInput.cpp, cedar/auxiliaries/math/functions.cpp ``boxMatrix``):
  ``dimensionality`` (1–4), ``sizes``, ``amplitude`` (1), ``reference level`` (0), ``widths`` (10),
  ``left bounds`` (0): out = reference level everywhere and amplitude on the box [left, left + width) of every
  dimension (clipped to the size); a left bound at or beyond the size leaves no box.
* SpatialTemplate (cedar/processing/sources/SpatialTemplate.cpp): a size x by size y matrix; with the cell
  (i, j) relative to the centre, x = i − (size x − 1)/2, y = j − (size y − 1)/2, θ = atan2(y, x) wrapped into
  (μ_θ − π, μ_θ + π], r = ln √(x² + y²): out = exp(−½(θ − μ_θ)²/σ_θ² − ½(r − μ_r)²/σ_r²), 0 at the centre cell.
  Parameters (this parameter set): ``size x`` 50, ``size y`` 50, ``mu th`` 0, ``sigma th hor`` 0.25,
  ``mu r`` 15, ``sigma r`` 100. Files of the other (pre-2019) parameter set are listed as not yet read
  (docs/import-cedar.md).
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np


def const_matrix(sizes: Sequence[int], value: float = 1.0) -> np.ndarray:
    """value everywhere, sizes[0] x sizes[1] (ConstMatrix.cpp)."""
    if len(sizes) < 2:
        raise ValueError(f"ConstMatrix reads two sizes, got {list(sizes)}")
    return np.full((int(sizes[0]), int(sizes[1])), float(value))


def const_vector(n: int, entries: Sequence[float]) -> np.ndarray:
    """(n,) of the entries, 0 where none is given (ConstVector.cpp)."""
    out = np.zeros(int(n))
    for i, v in enumerate(list(entries)[: int(n)]):
        out[i] = float(v)
    return out


def box_input(sizes: Sequence[int], amplitude: float = 1.0, reference: float = 0.0, widths: Sequence[int] = (), lefts: Sequence[int] = ()) -> np.ndarray:
    """reference everywhere, amplitude on [left, left + width) per dimension (BoxInput.cpp / boxMatrix)."""
    shape = tuple(int(s) for s in sizes)
    out = np.full(shape, float(reference))
    box = []
    for n, w, left in zip(shape, widths, lefts):
        if left >= n:
            return out
        box.append(slice(int(left), min(int(left) + int(w), n)))
    out[tuple(box)] = float(amplitude)
    return out


def spatial_template(size_x: int = 50, size_y: int = 50, mu_th: float = 0.0, sigma_th: float = 0.25, mu_r: float = 15.0, sigma_r: float = 100.0) -> np.ndarray:
    """The log-polar Gaussian cone of SpatialTemplate.cpp, shape (size x, size y)."""
    out = np.zeros((int(size_x), int(size_y)))
    for i in range(int(size_x)):
        for j in range(int(size_y)):
            x, y = i - (size_x - 1) / 2.0, j - (size_y - 1) / 2.0
            if x == 0 and y == 0:
                continue
            a = math.atan2(y, x) - mu_th - math.pi
            th = mu_th - math.pi + (a - 2 * math.pi * math.floor(a / (2 * math.pi)))
            r = math.log(math.sqrt(x * x + y * y))
            out[i, j] = math.exp(-0.5 * (th - mu_th) ** 2 / sigma_th**2 - 0.5 * (r - mu_r) ** 2 / sigma_r**2)
    return out
