"""Cedar's Convolution with its ``kernel`` input (cedar/processing/steps/Convolution.cpp).

The step has inputs ``matrix`` and ``kernel`` and the parameter list ``kernels``. When the ``kernel`` slot is
connected, the convolution uses that matrix as the kernel and the ``kernels`` list is not used (the computed
kernel takes precedence); otherwise the sum of the listed kernels. The matrix kernel is centred as Cedar
centres any kernel (odd sizes: the middle cell; dfc rejects even sizes, where Cedar's flipped OpenCV anchor
puts the kernel one cell off), with the step's ``convolution.borderType``; ``mode`` Same keeps the size.

    out[i] = Σ_d k(d)·x[i − d],  d over the kernel's cells relative to its centre.
"""

from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

from dfc.semantics.convolution import map_index


def convolve_with_kernel(x: np.ndarray, kernel: np.ndarray, border: str = "zero") -> np.ndarray:
    """out = k * x ("same" size, true convolution) for a matrix kernel with odd sizes."""
    x = np.asarray(x, dtype=np.float64)
    k = np.asarray(kernel, dtype=np.float64)
    if k.ndim == 0:
        return float(k) * x
    if k.ndim != x.ndim or any(n % 2 == 0 for n in k.shape):
        raise ValueError(f"a kernel of shape {list(k.shape)} for a {x.ndim}-D input: same dimensionality, odd sizes")
    out = np.zeros_like(x)
    centre = tuple(n // 2 for n in k.shape)
    for kindex in np.ndindex(*k.shape):
        w = k[kindex]
        if w == 0:
            continue
        d = tuple(a - c for a, c in zip(kindex, centre))
        for index in np.ndindex(*x.shape):
            source = [map_index(i - di, n, border) for i, di, n in zip(index, d, x.shape)]
            if all(s is not None for s in source):
                out[index] += w * x[tuple(source)]
    return out


def convolution(x: np.ndarray, kernel_input: Optional[np.ndarray], kernel_list: Sequence[np.ndarray], border: str = "zero") -> np.ndarray:
    """The ``kernel`` input when connected, else Σ over the listed kernels; no kernel at all copies the input."""
    if kernel_input is not None:
        return convolve_with_kernel(x, kernel_input, border)
    if not kernel_list:
        return np.asarray(x, dtype=np.float64).copy()
    return sum(convolve_with_kernel(x, k, border) for k in kernel_list)
