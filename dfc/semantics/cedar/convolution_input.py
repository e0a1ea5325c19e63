"""Cedar's Convolution with its ``kernel`` input (cedar/processing/steps/Convolution.cpp; the OpenCV engine,
cedar/auxiliaries/convolution/OpenCV.cpp, and cedar/auxiliaries/convolution/Convolution.cpp).

The step has inputs ``matrix`` and ``kernel`` and the parameter list ``kernels``. When the ``kernel`` slot is
connected, the step convolves ``matrix`` by that matrix (``Convolution::convolve(matrix, kernel)``, no anchor
given) and the ``kernels`` list is not used; otherwise by the sum of the listed kernels. What the OpenCV engine
does with a matrix kernel (mode Same; 1-D data are N x 1 columns, the kernel too):

1. the kernel is flipped along both axes (``cv::flip(kernel, flipped, -1)``): the result is a true convolution,
   ``cv::filter2D`` being a correlation;
2. the anchor (the flipped kernel's cell over the output cell) is OpenCV's default, K // 2 per axis; with the
   convolution's ``alternate even kernel center`` it is K // 2 − 1 along an even axis. In the unflipped kernel
   the cell over the output cell is therefore c = K − 1 − anchor: (K − 1) // 2 by default (an even kernel's
   lower middle), K // 2 with the alternate centre;
3. border ``Zero`` (BORDER_CONSTANT, 0 outside), ``Reflect`` (BORDER_REFLECT, ``dcba|abcd``), ``Replicate``;
   a kernel more than twice the input along an axis is first cut to the 2n + 1 cells around K // 2 and that
   axis' anchor reset to the middle (only the alternate centre of an even kernel sees the difference);
4. border ``Cyclic``: the input is wrapped (``copyMakeBorder(..., BORDER_WRAP)``) before ``filter2D``. A kernel
   larger than the input along an axis is first folded onto the input's size: the flipped kernel, placed at
   offset ⌊(⌈K/n⌉·n − K)/2⌋ of a kernel ⌈K/n⌉·n long, summed modulo n; both anchors reset to the middle of the
   folded kernel. (For an odd K this shifts the result against a plain cyclic convolution, out[i] = plain[i + s],
   s = (⌊m/2⌋ + ⌊K/2⌋ − ⌊n/2⌋) mod n with m = ⌈K/n⌉·n − K, 0 when m is even; which
   is what Cedar computes.) An axis that is not folded while another is must be at most one cell shorter than
   the input (otherwise Cedar's OpenCV range is invalid: error).

The 0-D case (a 1 x 1 kernel) is k·x. More than 2 dimensions: Cedar's OpenCV engine throws.
"""

from __future__ import annotations

import math
from typing import Optional, Sequence

import numpy as np

from dfc.semantics.convolution import map_index

BORDERS = ("zero", "cyclic", "reflect", "replicate")


def _anchor(size: int, alternate: bool) -> int:
    return size // 2 - 1 if alternate and size % 2 == 0 and size // 2 > 0 else size // 2


def _fold_index(size: int, n: int) -> list[int]:
    """Where each cell of a flipped kernel of ``size`` cells lands when Cedar folds it onto ``n`` cells."""
    if size > n:
        top = (math.ceil(size / n) * n - size) // 2
        return [(j + top) % n for j in range(size)]
    if n - size > 1:
        raise ValueError(f"a kernel of {size} cells along an axis of {n}, folded because another axis is larger than the input: Cedar's fold fails there")
    return list(range(size))


def fold_fails(shape: Sequence[int], kernel_shape: Sequence[int]) -> bool:
    """Whether Cedar's fold of a Cyclic kernel fails (an OpenCV range error): some axis longer than the input, and
    another more than one cell shorter (1-D data as N x 1 columns)."""
    pairs = list(zip(kernel_shape, shape)) + ([(1, 1)] if len(shape) == 1 else [])
    return any(k > n for k, n in pairs) and any(n - k > 1 for k, n in pairs)


def convolve_with_kernel(x: np.ndarray, kernel: np.ndarray, border: str = "zero", alternate_even_centre: bool = False) -> np.ndarray:
    """What Cedar's Convolution outputs for ``matrix`` x and ``kernel`` input k (mode Same, OpenCV engine)."""
    x = np.asarray(x, dtype=np.float64)
    k = np.asarray(kernel, dtype=np.float64)
    if k.ndim == 0:
        return float(k) * x
    if border not in BORDERS:
        raise ValueError(f"border {border!r}: one of {', '.join(BORDERS)}")
    if k.ndim != x.ndim or not 1 <= x.ndim <= 2:
        raise ValueError(f"a kernel of shape {list(k.shape)} for an input of shape {list(x.shape)}: the same dimensionality, 1-D or 2-D")
    x2 = x.reshape(-1, 1) if x.ndim == 1 else x
    flipped = (k.reshape(-1, 1) if k.ndim == 1 else k)[::-1, ::-1]
    anchor = [_anchor(size, alternate_even_centre) for size in flipped.shape]
    if border == "zero":
        for axis, (size, n) in enumerate(zip(flipped.shape, x2.shape)):
            if size > 2 * n:
                cut = [slice(None), slice(None)]
                cut[axis] = slice(size // 2 - n, size // 2 + n + 1)
                flipped, anchor[axis] = flipped[tuple(cut)], n
    if border == "cyclic" and any(size > n for size, n in zip(flipped.shape, x2.shape)):
        rows, cols = (_fold_index(size, n) for size, n in zip(flipped.shape, x2.shape))
        folded = np.zeros(tuple(min(size, n) for size, n in zip(flipped.shape, x2.shape)))
        for (a, b), w in np.ndenumerate(flipped):
            folded[rows[a], cols[b]] += w
        flipped, anchor = folded, [folded.shape[0] // 2, folded.shape[1] // 2]
    out = np.zeros_like(x2)
    for (a, b), w in np.ndenumerate(flipped):  # filter2D: out[i] = sum_a flipped[a] x[i + a - anchor]
        for (i, j) in np.ndindex(*x2.shape):
            p, q = map_index(i + a - anchor[0], x2.shape[0], border), map_index(j + b - anchor[1], x2.shape[1], border)
            if p is not None and q is not None:
                out[i, j] += w * x2[p, q]
    return out.reshape(x.shape)


def tap_offsets(size: int, n: int, border: str, alternate_even_centre: bool, folded: bool) -> list[int]:
    """Along one axis: the offset d of each cell b of the (unflipped) kernel, out[i] += k[b]·x[i + d] (the
    position i + d read through the border); ``folded``: Cedar folds the kernel (cyclic, some axis larger than
    the input). The same numbers as ``convolve_with_kernel``, computed per cell instead of per pass."""
    if folded:
        land = _fold_index(size, n)
        middle = (n if size > n else size) // 2
        return [land[size - 1 - b] - middle for b in range(size)]
    anchor = size // 2 if border == "zero" and size > 2 * n else _anchor(size, alternate_even_centre)
    return [size - 1 - b - anchor for b in range(size)]


def convolution(x: np.ndarray, kernel_input: Optional[np.ndarray], kernel_list: Sequence[np.ndarray], border: str = "zero") -> np.ndarray:
    """The ``kernel`` input when connected, else the sum over the listed kernels; no kernel at all copies the input."""
    if kernel_input is not None:
        return convolve_with_kernel(x, kernel_input, border)
    if not kernel_list:
        return np.asarray(x, dtype=np.float64).copy()
    return sum(convolve_with_kernel(x, k, border) for k in kernel_list)
