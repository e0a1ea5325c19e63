"""dfc kernels as COSIVINA kernel elements, for ``dfc export-cosivina`` (docs/import-cosivina.md, "Export").

A dfc kernel list is a sum of separable Gaussian parts (a ``dog`` is two). Each part is written on
exactly the taps dfc uses: COSIVINA samples g(x) = exp(-x^2 / (2 sigma^2)) on the offsets of
``computeKernelRange(sigma, cutoffFactor, N, circular)`` (half-range ceil(sigma c), capped at the field)
and normalises over them. For dfc's Cedar window (2m + 1 cells, m = ceil(limit sigma) made odd // 2)
the cutoffFactor c is chosen so that COSIVINA's half-range is m; where COSIVINA caps the window at the
field (non-circular, m > N - 1) the part is written unnormalised with dfc's sum divided out. Every
part written is resampled as COSIVINA does (``cosivina_source``) and compared with dfc's taps.

The element: ``KernelFFT`` for cyclic parts that cover the whole ring (the importer's reading of a
KernelFFT), ``LateralInteractions1D/2D`` for a field's lateral kernel with global inhibition where one
cutoffFactor fits, else one ``GaussKernel1D/2D`` per part.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Optional

import numpy as np

from dfc.semantics.kernels import dense_kernel, kernel_terms
from dfc.io.cosivina_source import gauss_taps, kernel_range, plain
from dfc.lang.schema import DogKernel, GaussKernel


class Unexpressible(ValueError):
    """A kernel COSIVINA cannot sample as dfc does: the message says why, ``hint`` what to change."""

    def __init__(self, message: str, hint: str = ""):
        super().__init__(message)
        self.hint = hint


@dataclass
class Part:
    """One Gaussian part on ``shape``: the dfc spec, its sigma per axis, the half-ranges (right, left)
    COSIVINA must compute per axis, and the amplitude and normalisation to write."""

    spec: GaussKernel
    name: str  # "" or ", exc" / ", inh" for the parts of a dog
    sigma: list[float]
    want: list[tuple[int, int]]
    amplitude: float
    normalized: bool
    limit: Optional[float]  # the cutoffFactor of a `discretization: cosivina` part (it must be that)


def gauss_parts(kernels: list, shape: tuple[int, ...], circular: bool) -> list[Part]:
    """The Gaussian parts of a kernel list on a 1-D or 2-D ``shape``; raises ``Unexpressible``."""
    specs: list[tuple[GaussKernel, str]] = []
    for spec in kernels:
        if isinstance(spec, GaussKernel):
            if spec.discretization == "cedar" and any(s != 0 for s in spec.shift):
                raise Unexpressible("has a Gauss kernel with a `shift`; COSIVINA's kernels are centred")
            specs.append((spec, ""))
        elif isinstance(spec, DogKernel):
            for name, p in (("exc", spec.excitatory), ("inh", spec.inhibitory)):
                specs.append((GaussKernel(kind="gauss", amplitude=p.amplitude, sigma=p.sigma, normalize=p.normalize, limit=p.limit), f", {name}"))
        else:
            raise Unexpressible(f"has a `{spec.kind}` kernel; COSIVINA's kernels are Gaussians (GaussKernel1D/2D)", hint="approximate it by `gauss` or `dog` kernels")
    return [_part(spec, name, shape, circular) for spec, name in specs]


def _part(spec: GaussKernel, name: str, shape: tuple[int, ...], circular: bool) -> Part:
    sigma = list(spec.sigma) * len(shape) if len(spec.sigma) == 1 else list(spec.sigma)
    if spec.discretization == "cosivina":
        want = [kernel_range(s, spec.limit, n, circular) for s, n in zip(sigma, shape)]
        return Part(spec, name, sigma, want, spec.amplitude, spec.normalize, spec.limit)
    halves = [(math.ceil(spec.limit * s) | 1) // 2 for s in sigma]  # Cedar: ceil(limit sigma) cells, made odd
    caps = [(n - 1) // 2 if circular else n - 1 for n in shape]
    if circular and any(m > cap for m, cap in zip(halves, caps)):
        raise Unexpressible(
            f"a cyclic kernel of {2 * max(halves) + 1} cells on {list(shape)} cells wraps onto itself in dfc; COSIVINA cuts a circular kernel at half the field",
            hint="a smaller `limit` or `sigma`, or `discretization: cosivina`",
        )
    amplitude, normalized = spec.amplitude, spec.normalize
    if normalized and any(m > cap for m, cap in zip(halves, caps)):  # COSIVINA would normalise over the capped window
        sums = [float(np.exp(-(np.arange(-m, m + 1) ** 2) / (2.0 * s**2)).sum()) for s, m in zip(sigma, halves)]
        amplitude, normalized = amplitude / math.prod(sums), False
    want = [(min(m, cap), min(m, cap)) for m, cap in zip(halves, caps)]
    return Part(spec, name, sigma, want, amplitude, normalized, None)


def shared_cutoff(parts: list[Part], shape: tuple[int, ...], circular: bool) -> Optional[float]:
    """One cutoffFactor c for which COSIVINA computes every part's half-ranges (None: there is none)."""
    def fits(c: float) -> bool:
        return all(p.amplitude == 0 or kernel_range(s, c, n, circular) == w for p in parts for s, w, n in zip(p.sigma, p.want, shape))

    fixed = {p.limit for p in parts if p.limit is not None}
    if fixed:  # a `discretization: cosivina` part: its limit is COSIVINA's cutoffFactor
        c = fixed.pop()
        return c if not fixed and fits(c) else None
    for p in parts:
        for s, (right, _) in zip(p.sigma, p.want):
            c = right / s
            for _ in range(4):
                if fits(c):
                    return c
                c = math.nextafter(c, math.inf if math.ceil(s * c) < right else 0.0)
    return None


def check_taps(part: Part, shape: tuple[int, ...], circular: bool, cutoff: float) -> None:
    """COSIVINA's taps for ``part`` (computeKernelRange and gauss) must equal dfc's on every offset that
    reaches a cell; a difference is a bug of the export."""
    want, lows = dense_kernel(kernel_terms(part.spec, list(shape), "cyclic" if circular else "zero"))
    got, got_lows = np.array(part.amplitude), []
    for s, n in zip(part.sigma, shape):
        right, left = kernel_range((part.amplitude != 0) * s, cutoff, n, circular)
        got = np.multiply.outer(got, gauss_taps(np.arange(-left, right + 1), s, part.normalized))
        got_lows.append(-left)
    a, b = _reachable(want, lows, shape), _reachable(got, got_lows, shape)
    if np.abs(a - b).max() > 1e-12 * max(float(np.abs(a).max()), 1e-300):
        raise AssertionError(f"the COSIVINA kernel written for {part.spec} on {list(shape)} differs from dfc's (a bug of dfc's COSIVINA export)")


def _reachable(taps: np.ndarray, lows: list[int] | tuple[int, ...], shape: tuple[int, ...]) -> np.ndarray:
    """The kernel on the offsets -(n-1) .. n-1 of each axis (the others never reach a cell), zeros where it has no tap."""
    out = np.zeros([2 * n - 1 for n in shape])
    src, dst = [], []
    for lo, m, n in zip(lows, taps.shape, shape):
        first, last = max(lo, -(n - 1)), min(lo + m - 1, n - 1)
        src.append(slice(first - lo, max(last - lo + 1, first - lo)))
        dst.append(slice(first + n - 1, max(last + n, first + n - 1)))
    out[tuple(dst)] = taps[tuple(src)]
    return out


def _axes(names: tuple[str, ...], values: list) -> dict[str, Any]:
    """{"sigmaY": .., "sigmaX": ..} for 2-D, {"sigma": ..} for 1-D."""
    return {name: plain(v) for name, v in zip(names, values)}


def gauss_kernel(part: Part, shape: tuple[int, ...], circular: bool) -> tuple[str, dict[str, Any]]:
    """A GaussKernel1D/2D of one part."""
    cutoff = shared_cutoff([part], shape, circular)
    if cutoff is None:
        raise Unexpressible(
            f"no single COSIVINA cutoffFactor gives dfc's windows ({', '.join(str(right + left + 1) for right, left in part.want)} cells) for sigma {part.sigma}",
            hint="use one sigma for every dimension, or `discretization: cosivina`",
        )
    check_taps(part, shape, circular, cutoff)
    size = [1, shape[0]] if len(shape) == 1 else list(shape)
    if len(shape) == 1:
        axes = {"sigma": plain(part.sigma[0]), "amplitude": plain(part.amplitude), "circular": circular}
    else:
        axes = _axes(("sigmaY", "sigmaX"), part.sigma) | {"amplitude": plain(part.amplitude), "circularY": circular, "circularX": circular}
    return ("GaussKernel1D" if len(shape) == 1 else "GaussKernel2D"), {"size": size, **axes, "normalized": part.normalized, "cutoffFactor": plain(cutoff)}


def kernel_fft(parts: list[Part], shape: tuple[int, ...], circular: bool, global_amplitude: float) -> Optional[tuple[str, dict[str, Any]]]:
    """A KernelFFT when at most two cyclic parts cover the whole ring on every axis (None otherwise).
    cosivina_python's KernelFFT needs an even last dimension (its irfft2 has no size argument)."""
    whole = all(right + left + 1 == n for p in parts for (right, left), n in zip(p.want, shape))
    if not (circular and whole and 1 <= len(parts) <= 2 and len({p.normalized for p in parts}) == 1 and shape[-1] % 2 == 0):
        return None
    for p in parts:
        check_taps(p, shape, circular, 1e12)  # the whole ring: KernelFFT samples every offset
    exc, inh = parts[0], parts[1] if len(parts) == 2 else None
    param = {
        "size": [1, shape[0]] if len(shape) == 1 else list(shape), "sigmaExc": [[plain(s)] for s in exc.sigma], "amplitudeExc": plain(exc.amplitude),
        "sigmaInh": [[plain(s)] for s in (inh or exc).sigma], "amplitudeInh": plain(-inh.amplitude if inh else 0.0),
        "amplitudeGlobal": plain(global_amplitude), "circular": [[1] for _ in shape], "normalized": exc.normalized, "paddingFactor": 5,
    }
    return "KernelFFT", param


def lateral_interactions(parts: list[Part], shape: tuple[int, ...], circular: bool, global_amplitude: float) -> Optional[tuple[str, dict[str, Any]]]:
    """A field's lateral parts and its global inhibition as one LateralInteractions1D/2D (None where it
    cannot be exact: in 1-D both parts share one window, so only one part; in 2-D one cutoffFactor for all)."""
    if len(parts) > (1 if len(shape) == 1 else 2) or len({p.normalized for p in parts}) > 1:
        return None
    cutoff = shared_cutoff(parts, shape, circular) if parts else 5.0
    if cutoff is None:
        return None
    for p in parts:
        check_taps(p, shape, circular, cutoff)
    exc = parts[0] if parts else None
    inh = parts[1] if len(parts) == 2 else None
    sig_exc, sig_inh = (exc.sigma if exc else [1.0] * len(shape)), (inh.sigma if inh else exc.sigma if exc else [1.0] * len(shape))
    common = {"amplitudeGlobal": plain(global_amplitude), "normalized": exc.normalized if exc else True, "cutoffFactor": plain(cutoff)}
    amps = {"amplitudeExc": plain(exc.amplitude if exc else 0.0), "amplitudeInh": plain(-inh.amplitude if inh else 0.0)}
    if len(shape) == 1:
        param = {"size": [1, shape[0]], "sigmaExc": plain(sig_exc[0]), "sigmaInh": plain(sig_inh[0]), **amps, "circular": circular}
        return "LateralInteractions1D", param | common
    param = {"size": list(shape), **_axes(("sigmaExcY", "sigmaExcX"), sig_exc), **_axes(("sigmaInhY", "sigmaInhX"), sig_inh), **amps, "circularY": circular, "circularX": circular}
    return "LateralInteractions2D", param | common
