"""Kernel discretisation: a kernel spec and the shape it is applied to -> separable terms.

A convolution is out[i] = sum_d k(d) x[i - d] (a true, flipped convolution, as Cedar and COSIVINA do).
Every kernel is a sum of ``Term`` s; a term is either separable, k(d) = amplitude * prod_a t_a(d_a), with
each 1-D tap vector t_a sampled at the integer offsets ``lo_a .. lo_a + len - 1``, or dense (an N-D array
with its own offsets). Discretisations:

* Cedar Gauss: n = ceil(limit * sigma) cells, made odd, offsets -(n // 2) .. n // 2, sampled at
  d - shift, each dimension divided by its own discrete sum when ``normalize`` (the kernel sums to A).
* COSIVINA Gauss (``discretization: cosivina``): half-range r = ceil(limit * sigma); with a cyclic border
  offsets -min(r, ceil((N-1)/2)) .. min(r, floor((N-1)/2)), else -min(r, N-1) .. min(r, N-1); normalised
  over the sampled offsets.
* Box: ``width`` ones per dimension, offsets -(w // 2) .. w - 1 - w // 2, times the amplitude.
* Array: the literal values, centred at size // 2.

A 0-D element is treated as a field of one cell in each of the kernel's dimensions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from dfc.lang.schema import ArrayKernel, BoxKernel, DogKernel, GaussKernel, GaussPart, KernelSpec


class KernelError(ValueError):
    """A kernel that does not fit the shape it is applied to."""


@dataclass(frozen=True)
class Term:
    """One separable (``taps``) or dense (``dense``) part of a kernel."""

    amplitude: float
    taps: tuple[np.ndarray, ...] = ()  # per dimension
    lows: tuple[int, ...] = ()  # offset of each tap vector's first sample
    dense: np.ndarray | None = None

    @property
    def separable(self) -> bool:
        return self.dense is None

    @property
    def ndim(self) -> int:
        return self.dense.ndim if self.dense is not None else len(self.taps)

    def array(self) -> np.ndarray:
        """The term as a dense N-D array (amplitude applied), with ``lows`` as its first offsets."""
        if self.dense is not None:
            return self.amplitude * self.dense
        out = np.array(self.amplitude)
        for t in self.taps:
            out = np.multiply.outer(out, t)
        return out


def _per_dim(values: Sequence[float], ndim: int, what: str) -> list[float]:
    if len(values) == 1:
        return list(values) * ndim
    if len(values) != ndim:
        raise KernelError(f"the kernel has {len(values)} values for `{what}` but is applied to {ndim} dimension(s)")
    return list(values)


def kernel_ndim(spec: KernelSpec, shape_ndim: int) -> int:
    """Dimensions the kernel spans: the shape's, or 1 for a 0-D element (or the kernel's own for arrays)."""
    if isinstance(spec, ArrayKernel):
        return np.asarray(spec.values, dtype=float).ndim
    return max(shape_ndim, 1)


def _cedar_gauss(sigma: float, limit: float, shift: float, normalize: bool) -> tuple[np.ndarray, int]:
    n = math.ceil(limit * sigma)
    if n % 2 == 0:
        n += 1
    centre = n // 2
    offsets = np.arange(n) - centre
    taps = np.exp(-((offsets - shift) ** 2) / (2.0 * sigma**2))
    if normalize:
        taps = taps / taps.sum()
    return taps, -centre


def _cosivina_gauss(sigma: float, limit: float, size: int, cyclic: bool, normalize: bool) -> tuple[np.ndarray, int]:
    r = math.ceil(sigma * limit)
    if cyclic:
        half = (size - 1) / 2
        right, left = min(r, math.floor(half)), min(r, math.ceil(half))
    else:
        right = left = min(r, size - 1)
    offsets = np.arange(-left, right + 1)
    taps = np.exp(-(offsets.astype(float) ** 2) / (2.0 * sigma**2))
    if normalize and taps.any():
        taps = taps / taps.sum()
    return taps, -left


def _gauss_terms(amplitude: float, sigma: list[float], limit: float, shift: list[float], normalize: bool, discretization: str, shape: Sequence[int], border: str) -> Term:
    ndim = len(sigma)
    taps, lows = [], []
    for axis in range(ndim):
        if discretization == "cosivina":
            size = shape[axis] if axis < len(shape) else 1
            t, lo = _cosivina_gauss(sigma[axis], limit, size, border == "cyclic", normalize)
        else:
            t, lo = _cedar_gauss(sigma[axis], limit, shift[axis], normalize)
        taps.append(t)
        lows.append(lo)
    return Term(amplitude, tuple(taps), tuple(lows))


def kernel_terms(spec: KernelSpec, shape: Sequence[int], border: str = "zero") -> list[Term]:
    """The separable/dense terms of ``spec`` applied to a field of ``shape`` (``[]`` for a 0-D node)."""
    ndim = kernel_ndim(spec, len(shape))
    if shape and isinstance(spec, ArrayKernel) and ndim != len(shape):
        raise KernelError(f"the array kernel has {ndim} dimension(s) but is applied to {len(shape)}")
    if isinstance(spec, GaussKernel):
        sigma = _per_dim(spec.sigma, ndim, "sigma")
        shift = _per_dim(spec.shift, ndim, "shift")
        return [_gauss_terms(spec.amplitude, sigma, spec.limit, shift, spec.normalize, spec.discretization, shape, border)]
    if isinstance(spec, DogKernel):
        parts: list[GaussPart] = [spec.excitatory, spec.inhibitory]
        return [
            _gauss_terms(p.amplitude, _per_dim(p.sigma, ndim, "sigma"), p.limit, [0.0] * ndim, p.normalize, "cedar", shape, border)
            for p in parts
        ]
    if isinstance(spec, BoxKernel):
        widths = [int(w) for w in _per_dim([float(w) for w in spec.width], ndim, "width")]
        return [Term(spec.amplitude, tuple(np.ones(w) for w in widths), tuple(-(w // 2) for w in widths))]
    assert isinstance(spec, ArrayKernel)
    values = np.asarray(spec.values, dtype=float)
    if values.ndim == 0 or values.size == 0 or not np.all(np.isfinite(values)):
        raise KernelError("an array kernel needs a non-empty nested list of finite numbers")
    lows = tuple(-(n // 2) for n in values.shape)
    if values.ndim == 1:
        return [Term(1.0, (values,), lows)]
    return [Term(1.0, (), lows, dense=values)]


def dense_kernel(terms: Sequence[Term]) -> tuple[np.ndarray, tuple[int, ...]]:
    """Sum of terms as one dense array over the union of their offset windows: (array, lows)."""
    ndim = terms[0].ndim
    lows = [min(t.lows[a] for t in terms) for a in range(ndim)]
    highs = [max(t.lows[a] + t.array().shape[a] - 1 for t in terms) for a in range(ndim)]
    out = np.zeros([h - lo + 1 for lo, h in zip(lows, highs)])
    for t in terms:
        arr = t.array()
        index = tuple(slice(t.lows[a] - lows[a], t.lows[a] - lows[a] + arr.shape[a]) for a in range(ndim))
        out[index] += arr
    return out, tuple(lows)


def centre_value(terms: Sequence[Term], border: str) -> float:
    """What a kernel does to a 0-D element (one cell): k(0) with a zero border, the sum of all taps else."""
    total = 0.0
    for t in terms:
        arr = t.array()
        if border == "zero":
            index = tuple(-lo for lo in t.lows)
            if all(0 <= i < n for i, n in zip(index, arr.shape)):
                total += float(arr[index])
        else:
            total += float(arr.sum())
    return total
