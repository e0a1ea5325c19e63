"""What a convolution computes, out[i] = sum_d k(d) x[i - d] with the border's rule for i - d outside the
field, written plainly (no method, no speed): the definition the compiler's methods (dfc/compiler/convolution.py)
and the reference interpreter are held to.

Borders: ``zero`` drops the taps that fall outside; ``cyclic`` wraps (p mod n); ``replicate`` repeats the edge
cell (``aaa|abcd|ddd``); ``reflect`` mirrors with the edge cell repeated (``dcba|abcd|dcba``).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from dfc.semantics.kernels import Term


def map_index(p: int, n: int, border: str) -> int | None:
    if 0 <= p < n:
        return p
    if border == "zero":
        return None
    if border == "cyclic":
        return p % n
    if border == "replicate":
        return min(max(p, 0), n - 1)
    q = p % (2 * n)  # reflect, with the edge sample repeated
    return q if q < n else 2 * n - 1 - q


def reference_convolve(x: np.ndarray, terms: Sequence[Term], border: str) -> np.ndarray:
    """Plain, obviously-correct convolution of x (shape (B, *shape)): pad by index mapping, sum shifted taps."""
    shape = x.shape[1:]
    nd = len(shape)
    out = np.zeros_like(x, dtype=np.float64)
    for term in terms:
        arr = term.array()
        arr = arr.reshape(arr.shape + (1,) * (nd - arr.ndim))
        lows = tuple(term.lows) + (0,) * (nd - len(term.lows))
        for index in np.ndindex(*arr.shape):
            w = arr[index]
            if w == 0.0:
                continue
            d = [lows[a] + index[a] for a in range(nd)]
            gathered = x.astype(np.float64)
            keep = np.ones(x.shape, dtype=bool)
            for a in range(nd):
                idx = [map_index(i - d[a], shape[a], border) for i in range(shape[a])]
                valid = np.array([p is not None for p in idx])
                take = np.array([p if p is not None else 0 for p in idx])
                gathered = np.take(gathered, take, axis=a + 1)
                mask_shape = [1] * (nd + 1)
                mask_shape[a + 1] = shape[a]
                keep = keep & valid.reshape(mask_shape)
            out += w * np.where(keep, gathered, 0.0)
    return out
