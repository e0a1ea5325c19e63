"""Cedar's steps that cut or assemble matrices.

* MatrixSlice (cedar/processing/steps/MatrixSlice.cpp): input ``matrix``, output ``slice``; parameters
  ``anchor type`` Absolute | Center, ``range lower``, ``range upper`` (one per dimension). Per dimension of
  size n: Absolute takes [lower, upper); Center reads upper as the size w of a centred window and lower as an
  offset: lower' = n//2 − (w − w//2) + lower, upper' = n//2 + w//2. Then: swapped if lower > upper; an empty
  range grows by one (upper + 1, or lower − 1 at the end); both clamped to [0, n]. out = x[lower':upper'].
* ScalarsToVector (ScalarsToVector.cpp, a looped step): inputs ``scalar 0`` … ``scalar N−1`` (0-D), ``number of
  vector entries`` N; out = the N x 1 column of the inputs, 0 where a slot is unconnected.
* VectorToScalars (VectorToScalars.cpp): input ``input vector`` (N x 1, N = ``number of vector entries``,
  default 3); outputs ``scalar i`` = entry i.
"""

from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

ANCHORS = ("Absolute", "Center")


def slice_range(n: int, lower: int, upper: int, anchor: str = "Absolute") -> tuple[int, int]:
    """[start, end) that MatrixSlice cuts from a dimension of size n."""
    if anchor not in ANCHORS:
        raise ValueError(f"anchor type {anchor!r}: one of {', '.join(ANCHORS)}")
    if anchor == "Center":
        width = upper // 2
        lower = n // 2 - (upper - width) + lower
        upper = n // 2 + width
    if lower > upper:
        lower, upper = upper, lower
    elif lower == upper:
        if upper < n:
            upper += 1
        else:
            lower -= 1
    return min(max(lower, 0), n), min(max(upper, 0), n)


def matrix_slice(x: np.ndarray, lower: Sequence[int], upper: Sequence[int], anchor: str = "Absolute") -> np.ndarray:
    """x[start_d:end_d] per dimension (MatrixSlice.cpp)."""
    x = np.asarray(x, dtype=np.float64)
    if x.ndim == 0 or len(lower) != x.ndim or len(upper) != x.ndim:
        raise ValueError(f"`range lower` {list(lower)} / `range upper` {list(upper)} for a {x.ndim}-D input: one per dimension")
    index = tuple(slice(*slice_range(n, int(lo), int(up), anchor)) for n, lo, up in zip(x.shape, lower, upper))
    return x[index].copy()


def scalars_to_vector(scalars: Sequence[Optional[float]]) -> np.ndarray:
    """(N,) from N 0-D inputs, 0 for an unconnected slot (ScalarsToVector.cpp)."""
    return np.array([0.0 if s is None else float(s) for s in scalars])


def vector_to_scalars(x: np.ndarray) -> list[float]:
    """Entry i of an N x 1 input becomes output ``scalar i`` (VectorToScalars.cpp)."""
    x = np.asarray(x, dtype=np.float64)
    if x.ndim != 1:
        raise ValueError(f"VectorToScalars takes an N x 1 vector, not shape {list(x.shape)}")
    return [float(v) for v in x]
