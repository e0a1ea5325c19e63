"""Convolution methods the compiler can choose, all computing out[i] = sum_d k(d) x[i - d] exactly.

For one separable term with taps t_a over offsets lo_a.., the convolution along axis a is a linear map
``M_a`` on that axis (``axis_matrix``): zero borders drop taps that fall outside, cyclic borders wrap,
reflect (``dcba|abcd|dcba``) and replicate (``aaa|abcd|ddd``) fold them back. The N-D result applies
each ``M_a`` along its axis. Methods:

``matrix``  dense (n x n) operator matrices, one matmul per axis; any border; cost ~ n per output.
``banded``  zero border only: the input is copied into a zero-padded buffer; each block of ``s`` output
            rows is one small matmul with the same (s x (s+K-1)) Toeplitz block over a strided window
            (no copies); cost ~ s + K - 1 per output and axis.
``taps``    zero or cyclic border, separable: one statement per tap (or mirrored pair of taps) and axis over
            the padded input (zero margins, or margins copied from the other end: a cyclic kernel no longer
            than its axis); slow as NumPy (two or three calls each), fast as native kernels, which fuse an
            axis's taps into one loop: offered only to a step that runs them; cost ~ K per output and axis.
``fft``     any kernel (separable or dense): cyclic borders by circular FFT convolution, other borders
            by padding; cost ~ log n per output, independent of the kernel's size.

Each method emits the operations of the step IR (``emit``, dfc/ir/ops.py); ``dfc.compiler.convolution.apply``
runs exactly those operations as NumPy, so the tests that hold the methods equal test the generated code itself.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
import scipy.fft

from dfc.ir.ops import Copy, Einsum, Expr, Line, MatMul, Statement, Ufunc, View
from dfc.semantics.convolution import map_index
from dfc.semantics.kernels import Term, dense_kernel


def axis_matrix(taps: np.ndarray, low: int, n: int, border: str) -> np.ndarray:
    """The (n x n) matrix M with (M x)[i] = sum_j taps[j] x[map(i - (low + j))]."""
    m = np.zeros((n, n))
    for i in range(n):
        for j, weight in enumerate(taps):
            p = map_index(i - (low + j), n, border)
            if p is not None:
                m[i, p] += weight
    return m


def symmetric(weights: Sequence[float]) -> bool:
    """Taps equal to their mirror image (w_j = w_{K-1-j}), which the taps method sums in pairs."""
    return len(weights) > 1 and all(a == b for a, b in zip(weights, reversed(weights)))


def _tap_operations(K: int, paired: bool) -> int:
    """Arithmetic operations a cell of one pass costs: K products and K-1 sums, or 3 a pair when paired."""
    if not paired:
        return 2 * K - 1
    return 3 * (K // 2) - 1 + (2 if K % 2 else 0)


def _batched(ndim: int) -> str:
    return "..." if ndim else ""


@dataclass
class Emitted:
    """Code for one convolution: constants and scratch buffers it needs, and the items (ops and lines)."""

    constants: dict[str, np.ndarray] = field(default_factory=dict)
    scratch: dict[str, tuple[tuple[int, ...], bool]] = field(default_factory=dict)  # name -> (shape, zero-initialised)
    lines: list = field(default_factory=list)


class Convolution:
    """Convolve a (B, *shape) input with a list of terms; subclasses emit one method."""

    method = "abstract"

    def __init__(self, name: str, terms: Sequence[Term], shape: Sequence[int], border: str, batch: int, dtype: np.dtype):
        self.name = name
        self.terms = list(terms)
        self.shape = tuple(shape)
        self.border = border
        self.batch = batch
        self.dtype = np.dtype(dtype)

    def emit(self, src: View, dst: View, accumulate: bool) -> Emitted:
        raise NotImplementedError


@dataclass(frozen=True)
class Strided:
    """A strided view on a (B, ...) buffer, built once the buffers exist.

    ``inner_strides`` are in items and describe one batch item (assumed laid out row-major, as every
    dfc buffer and every view of a stacked buffer is); the batch stride is taken from the base.
    ``start`` indexes into the base before striding (e.g. the interior of a padded buffer).
    """

    base: str
    shape: tuple[int, ...]
    inner_strides: tuple[int, ...]
    start: tuple[int, ...] = ()
    writeable: bool = False

    def build(self, space: dict[str, object]) -> np.ndarray:
        base = space[self.base]
        assert isinstance(base, np.ndarray)
        if self.start:
            base = base[(slice(None),) + tuple(slice(i, None) for i in self.start)]
        item = base.itemsize
        strides = (base.strides[0],) + tuple(s * item for s in self.inner_strides)
        return np.lib.stride_tricks.as_strided(base, self.shape, strides, writeable=self.writeable)


def _accumulate(lines: list, result, dst: View, accumulate: bool, tmp: View) -> None:
    """``dst = result`` or ``dst += result`` (``result(out)`` is the operation writing into ``out``)."""
    if accumulate:
        lines.append(Line([result(tmp), Ufunc("add", (dst, tmp), dst)]))
    else:
        lines.append(result(dst))


class MatrixConvolution(Convolution):
    method = "matrix"

    def emit(self, src: View, dst: View, accumulate: bool) -> Emitted:
        code = Emitted()
        nd = len(self.shape)
        full = (self.batch,) + self.shape
        tmp = View(f"{self.name}_t")
        for k, term in enumerate(self.terms):
            mats = [axis_matrix(term.taps[a], term.lows[a], self.shape[a], self.border) for a in range(nd)]
            mats[-1] = mats[-1] * term.amplitude  # fold the amplitude into the last pass
            acc = accumulate or k > 0
            if acc:
                code.scratch[tmp.text] = (full, False)
            names = [f"{self.name}_m{k}_{a}" for a in range(nd)]
            m = [View(n) for n in names]
            if nd == 1:  # (B, 1, n) @ (n, n): one product per instance, so a batch equals its instances run alone
                code.constants[names[0]] = np.ascontiguousarray(mats[0].T, dtype=self.dtype)
                _accumulate(code.lines, lambda out, m=m: MatMul(src[":, None, :"], m[0], out[":, None, :"]), dst, acc, tmp)
            elif nd == 2:
                mid = View(f"{self.name}_r")
                code.scratch[mid.text] = (full, False)
                code.constants[names[0]] = np.ascontiguousarray(mats[0], dtype=self.dtype)
                code.constants[names[1]] = np.ascontiguousarray(mats[1].T, dtype=self.dtype)
                code.lines.append(MatMul(m[0], src, mid))
                _accumulate(code.lines, lambda out, m=m, mid=mid: MatMul(mid, m[1], out), dst, acc, tmp)
            else:  # 3-D: out[b,p,q,r] = sum M0[p,i] M1[q,j] M2[r,k] x[b,i,j,k]
                for a in range(nd):
                    code.constants[names[a]] = np.ascontiguousarray(mats[a], dtype=self.dtype)
                spec = "bijk,pi,qj,rk->bpqr"
                _accumulate(code.lines, lambda out, m=m, spec=spec: Einsum(spec, (src, *m), out), dst, acc, tmp)
        return code


class BandedConvolution(Convolution):
    """Zero border, separable terms, 1-D or 2-D. See the module docstring."""

    method = "banded"

    @staticmethod
    def block_size(n: int, taps: int, last_axis: bool = False) -> int:
        """The divisor s of n minimising the work per output, s + K - 1, plus a per-block overhead.

        Along the last axis a block is a product with only s output columns, which runs below full
        speed for s < 10 (measured here: AVX-512 holds 16 float32), so narrow blocks cost more there."""
        best, cost = n, math.inf
        for s in range(1, n + 1):
            if n % s == 0:
                if last_axis:
                    c = (s + taps - 1) * n / min(1.0, s / 10.0) + 100.0 * (n // s)
                else:
                    c = (s + taps - 1) * n + 40.0 * (n // s)
                if c < cost:
                    best, cost = s, c
        return best

    @staticmethod
    def _block_matrix(taps: np.ndarray, low: int, s: int, scale: float) -> np.ndarray:
        """A[r, c] = taps[j] where c = r + hi - (low + j): block rows r read window rows c."""
        K = len(taps)
        hi = low + K - 1
        block = np.zeros((s, s + K - 1))
        for r in range(s):
            for j, w in enumerate(taps):
                block[r, r + hi - (low + j)] = w * scale
        return block

    def emit(self, src: View, dst: View, accumulate: bool) -> Emitted:
        code = Emitted()
        nd = len(self.shape)
        assert self.border == "zero" and nd in (1, 2) and all(t.separable for t in self.terms)
        B = self.batch
        for k, term in enumerate(self.terms):
            acc = accumulate or k > 0
            lows, Ks = term.lows, [len(t) for t in term.taps]
            his = [lows[a] + Ks[a] - 1 for a in range(nd)]
            assert all(lo <= 0 <= hi for lo, hi in zip(lows, his)), "kernel windows contain offset 0"
            sizes = [self.block_size(self.shape[a], Ks[a], last_axis=(a == nd - 1 and nd > 1)) for a in range(nd)]
            pre = f"{self.name}_{k}"
            if nd == 1:
                (n,), (K,), (hi,), (s,) = self.shape, Ks, his, sizes
                nb = n // s
                pad = f"bp_{n}_{K}_{hi}"
                code.scratch[pad] = ((B, n + K - 1), True)
                code.lines.append(Copy(View(pad)[f":, {hi}:{hi + n}"], src))
                code.constants[f"{pre}_w"] = Strided(pad, (B, nb, s + K - 1), (s, 1))  # type: ignore[assignment]
                code.constants[f"{pre}_a"] = np.ascontiguousarray(self._block_matrix(term.taps[0], lows[0], s, term.amplitude).T, dtype=self.dtype)
                code.constants[f"{pre}_d"] = Strided(dst.text, (B, nb, s), (s, 1), writeable=True)  # type: ignore[assignment]
                w, a = View(f"{pre}_w"), View(f"{pre}_a")
            else:
                (n0, n1), (K0, K1), (h0, h1), (s0, s1) = self.shape, Ks, his, sizes
                nb0, nb1 = n0 // s0, n1 // s1
                # padded scratch is shared by every banded convolution of the same geometry (they run one
                # after the other; each fills the interior and the zero margins stay zero): a smaller cache
                # footprint per step
                p0, p1 = f"bp0_{n0}x{n1}_{K0}_{h0}", f"bp1_{n0}x{n1}_{K1}_{h1}"
                w0, w1 = n1, n1 + K1 - 1  # row lengths of the two padded buffers
                code.scratch[p0] = ((B, n0 + K0 - 1, n1), True)
                code.scratch[p1] = ((B, n0, n1 + K1 - 1), True)
                code.lines.append(Copy(View(p0)[f":, {h0}:{h0 + n0}, :"], src))
                code.constants[f"{pre}_w0"] = Strided(p0, (B, nb0, s0 + K0 - 1, n1), (s0 * w0, w0, 1))  # type: ignore[assignment]
                code.constants[f"{pre}_a0"] = np.ascontiguousarray(self._block_matrix(term.taps[0], lows[0], s0, 1.0), dtype=self.dtype)
                code.constants[f"{pre}_i1"] = Strided(p1, (B, nb0, s0, n1), (s0 * w1, w1, 1), start=(0, h1), writeable=True)  # type: ignore[assignment]
                code.lines.append(MatMul(View(f"{pre}_a0"), View(f"{pre}_w0"), View(f"{pre}_i1")))
                code.constants[f"{pre}_w1"] = Strided(p1, (B, nb1, n0, s1 + K1 - 1), (s1, w1, 1))  # type: ignore[assignment]
                code.constants[f"{pre}_a"] = np.ascontiguousarray(self._block_matrix(term.taps[1], lows[1], s1, term.amplitude).T, dtype=self.dtype)
                code.constants[f"{pre}_d"] = Strided(dst.text, (B, nb1, n0, s1), (s1, n1, 1), writeable=True)  # type: ignore[assignment]
                w, a = View(f"{pre}_w1"), View(f"{pre}_a")
            if acc:
                # the product goes to a scratch field laid out as dst (blocks strided the same way), so the
                # sum runs over two row-major fields; adding into the strided block view of dst would walk
                # inner loops of only s1 items (measured 14 us instead of 2 for a 100 x 100 float32 field)
                res = "br_" + "x".join(str(d) for d in self.shape)
                code.scratch[res] = ((B,) + self.shape, False)
                inner = code.constants[f"{pre}_d"]
                code.constants[f"{pre}_r"] = Strided(res, inner.shape, inner.inner_strides, writeable=True)  # type: ignore[assignment, union-attr]
                code.lines.append(Line([MatMul(w, a, View(f"{pre}_r")), Ufunc("add", (dst, View(res)), dst)]))
            else:
                code.lines.append(MatMul(w, a, View(f"{pre}_d")))
        return code


class TapsConvolution(Convolution):
    """Zero border, separable terms, 1-D or 2-D: one statement per tap (or mirrored pair) and axis,
    out += w_j * (window shifted by the tap's offset) over the zero-padded input. As NumPy statements it is
    slow (two or three calls each); it exists for the native kernels (native.py), which fuse each axis's
    taps into one loop."""

    method = "taps"

    def emit(self, src: View, dst: View, accumulate: bool) -> Emitted:
        """Zero border: zero margins that stay zero (buffers shared by every use of a geometry). Cyclic border:
        margins that are copies of the other end of the axis (``pad[p] = x[(p - hi) mod n]``, buffers ``bpc*``);
        the 2-D pass 0 writes the interior of pass 1's buffer, whose margins are then copied from it."""
        code = Emitted()
        nd = len(self.shape)
        assert taps_possible(self.terms, self.shape, self.border)
        cyclic = self.border == "cyclic"
        c = "c" if cyclic else ""
        B = self.batch
        tmp = View(f"{self.name}_t")
        code.scratch[tmp.text] = ((B,) + self.shape, False)
        res = View("tr_" + "x".join(str(d) for d in self.shape))
        code.scratch[res.text] = ((B,) + self.shape, False)
        for k, term in enumerate(self.terms):
            acc = accumulate or k > 0
            Ks = [len(t) for t in term.taps]
            his = [term.lows[a] + Ks[a] - 1 for a in range(nd)]
            assert all(lo <= 0 <= hi for lo, hi in zip(term.lows, his)), "kernel windows contain offset 0"
            if nd == 1:
                (n,), (K,), (hi,) = self.shape, Ks, his
                pad = View(f"bp{c}_{n}_{K}_{hi}")
                code.scratch[pad.text] = ((B, n + K - 1), not cyclic)
                _fill(code, pad, src, n, K, hi, ":, ", "", cyclic)
                windows = [pad[f":, {K - 1 - j}:{K - 1 - j + n}"] for j in range(K)]
                self._taps(code, windows, [w * term.amplitude for w in term.taps[0]], res, tmp)
            else:
                (n0, n1), (K0, K1), (h0, h1) = self.shape, Ks, his
                p1 = View(f"bp{c}1_{n0}x{n1}_{K1}_{h1}")
                code.scratch[p1.text] = ((B, n0, n1 + K1 - 1), not cyclic)
                interior = p1[f":, :, {h1}:{h1 + n1}"]
                for rows, (r0, m) in self._pass0(code, src, c, B, n0, n1, K0, h0, cyclic):
                    part = (lambda v: v[f":, {r0}:{r0 + m}, :"]) if m < n0 else (lambda v: v)
                    self._taps(code, rows, list(term.taps[0]), part(interior), part(tmp))
                if cyclic:
                    _fill(code, p1, interior, n1, K1, h1, ":, :, ", "", cyclic, interior=False)
                cols = [p1[f":, :, {K1 - 1 - j}:{K1 - 1 - j + n1}"] for j in range(K1)]
                self._taps(code, cols, [w * term.amplitude for w in term.taps[1]], res, tmp)
            code.lines.append(Ufunc("add", (dst, res), dst) if acc else Copy(dst, res))
        return code

    @staticmethod
    def _pass0(code: Emitted, src: View, c: str, B: int, n0: int, n1: int, K0: int, h0: int, cyclic: bool) -> list:
        """The row windows of the 2-D pass 0, as (windows, (first output row, rows)) pieces. Output row r reads
        input rows r + K0 - 1 - j - h0 (tap j). Cyclic, or a kernel as long as the field: one padded copy of
        the input. Zero border: the rows whose every tap is inside the field read the input itself; the
        ``h0`` rows above them read a pad of ``h0`` zero rows over the first K0 - 1 input rows, the rows below a
        pad of the last K0 - 1 rows over zeros, so only 2 (K0 - 1) rows are copied a pass, and every cell adds
        the same terms in the same order as over a fully padded copy (the margins' zeros are the pad's)."""
        def windows(buf: View, m: int) -> list[View]:
            return [buf[f":, {K0 - 1 - j}:{K0 - 1 - j + m}, :"] for j in range(K0)]

        a, b = h0, n0 - (K0 - 1 - h0)
        if cyclic or a >= b:
            p0 = View(f"bp{c}0_{n0}x{n1}_{K0}_{h0}")
            code.scratch[p0.text] = ((B, n0 + K0 - 1, n1), not cyclic)
            _fill(code, p0, src, n0, K0, h0, ":, ", ", :", cyclic)
            return [(windows(p0, n0), (0, n0))]
        pieces = []
        if a:
            top = View(f"bpt0_{n0}x{n1}_{K0}_{h0}")
            code.scratch[top.text] = ((B, h0 + K0 - 1, n1), True)
            code.lines.append(Copy(top[f":, {h0}:{h0 + K0 - 1}, :"], src[f":, 0:{K0 - 1}, :"]))
            pieces.append((windows(top, a), (0, a)))
        pieces.append((windows(src, b - a), (a, b - a)))
        if b < n0:
            bottom = View(f"bpb0_{n0}x{n1}_{K0}_{h0}")
            code.scratch[bottom.text] = ((B, n0 - b + K0 - 1, n1), True)
            code.lines.append(Copy(bottom[f":, 0:{K0 - 1}, :"], src[f":, {b - h0}:{n0}, :"]))
            pieces.append((windows(bottom, n0 - b), (b, n0 - b)))
        return pieces

    @staticmethod
    def _taps(code: Emitted, windows: list[View], weights: list[float], out: View, tmp: View) -> None:
        """out = sum_j weights[j] * windows[j]. Symmetric taps (w_j = w_{K-1-j}, every Gauss) are summed in
        pairs, w_j * (window_j + window_{K-1-j}) from the outermost pair in, the centre tap last: three
        operations a pair instead of four. The native kernel keeps the order (and fuses a pass into one
        loop: its first statement reads windows other than the one the statement before wrote)."""
        K = len(weights)
        if not symmetric(weights):
            code.lines.append(Ufunc("multiply", (windows[0], float(weights[0])), out))
            for window, w in zip(windows[1:], weights[1:]):
                code.lines.append(Line([Ufunc("multiply", (window, float(w)), tmp), Ufunc("add", (out, tmp), out)]))
            return
        code.lines.append(Line([Ufunc("add", (windows[0], windows[K - 1]), out), Ufunc("multiply", (out, float(weights[0])), out)]))
        for j in range(1, K // 2):
            code.lines.append(Line([Ufunc("add", (windows[j], windows[K - 1 - j]), tmp), Ufunc("multiply", (tmp, float(weights[j])), tmp), Ufunc("add", (out, tmp), out)]))
        if K % 2:
            code.lines.append(Line([Ufunc("multiply", (windows[K // 2], float(weights[K // 2])), tmp), Ufunc("add", (out, tmp), out)]))


def _fill(code: Emitted, pad: View, src: View, n: int, K: int, hi: int, lead: str, trail: str, cyclic: bool, interior: bool = True) -> None:
    """Fill a pad along one axis: its interior ``[hi, hi + n)`` from ``src`` (unless the interior already holds it:
    ``interior=False``, src its view); a cyclic pad's margins from the other end, ``pad[:hi] = x[n - hi:]`` and
    ``pad[hi + n:] = x[:K - 1 - hi]``. ``lead``/``trail``: the index text of the axes before and after."""
    if interior:
        code.lines.append(Copy(pad[f"{lead}{hi}:{hi + n}{trail}"], src))
    if not cyclic:
        return
    if hi:
        code.lines.append(Copy(pad[f"{lead}0:{hi}{trail}"], src[f"{lead}{n - hi}:{n}{trail}"]))
    if K - 1 - hi:
        code.lines.append(Copy(pad[f"{lead}{hi + n}:{n + K - 1}{trail}"], src[f"{lead}0:{K - 1 - hi}{trail}"]))


def taps_possible(terms: Sequence[Term], shape: Sequence[int], border: str) -> bool:
    """The taps method's domain: separable terms on 1-D or 2-D, zero border, or cyclic with every tap vector no
    longer than its axis (one copy of the other end fills a margin), windows holding offset 0."""
    if len(shape) not in (1, 2) or not all(t.separable for t in terms) or border not in ("zero", "cyclic"):
        return False
    if border == "zero":
        return True
    for t in terms:
        for a, n in enumerate(shape):
            K, lo = len(t.taps[a]), t.lows[a]
            if not (K <= n and lo <= 0 <= lo + K - 1):
                return False
    return True


def _pocketfft() -> str:
    """The module path of pocketfft's r2c/c2r under scipy.fft (private: "" when this scipy has no such module,
    and the FFT method then calls scipy.fft.rfftn/irfftn, the same numbers a little slower)."""
    try:
        from scipy.fft._pocketfft import pypocketfft
    except ImportError:
        return ""
    return "scipy.fft._pocketfft.pypocketfft" if hasattr(pypocketfft, "r2c") and hasattr(pypocketfft, "c2r") else ""


POCKETFFT = _pocketfft()


class FFTConvolution(Convolution):
    method = "fft"

    def emit(self, src: View, dst: View, accumulate: bool) -> Emitted:
        code = Emitted()
        nd = len(self.shape)
        kernel, lows = dense_kernel(self.terms)
        if kernel.ndim < nd:
            kernel = kernel.reshape(kernel.shape + (1,) * (nd - kernel.ndim))
            lows = lows + (0,) * (nd - len(lows))
        axes = tuple(range(1, nd + 1))
        if self.border == "cyclic":
            size = self.shape
            grid = np.zeros(size)
            for index in np.ndindex(*kernel.shape):
                grid[tuple((lows[a] + index[a]) % size[a] for a in range(nd))] += kernel[index]
            pad_src = src
            crop = ""
        else:
            size = tuple(scipy.fft.next_fast_len(self.shape[a] + kernel.shape[a] - 1, real=True) for a in range(nd))
            grid = np.zeros(size)
            for index in np.ndindex(*kernel.shape):
                grid[tuple((lows[a] + index[a]) % size[a] for a in range(nd))] += kernel[index]
            # place x at the origin of the padded grid; borders other than zero are filled by np.pad
            hi = [kernel.shape[a] - 1 + lows[a] for a in range(nd)]  # largest offset d
            lo = [lows[a] for a in range(nd)]  # smallest offset d
            before = [max(hi[a], 0) for a in range(nd)]
            after = [max(-lo[a], 0) for a in range(nd)]
            mode = {"zero": "constant", "reflect": "symmetric", "replicate": "edge"}[self.border]
            if self.border == "zero":
                pad_src = src
                shift = [0] * nd
            else:
                pad_src = View(f"{self.name}_x")
                code.lines.append(Statement(f"{pad_src} = np.pad({src}, {[(0, 0)] + list(zip(before, after))}, mode='{mode}')", (src,), (pad_src,)))
                shift = before
            crop = ", ".join([":"] + [f"{shift[a]}:{shift[a] + self.shape[a]}" for a in range(nd)])
        spectrum = scipy.fft.rfftn(grid, s=size)
        kname = f"{self.name}_k"
        code.constants[kname] = spectrum.astype(np.complex64 if self.dtype == np.float32 else np.complex128)
        spec = View(f"{self.name}_f")
        if self.border == "cyclic" and POCKETFFT:
            # the field itself is transformed (no padding): pocketfft's own r2c/c2r, which scipy.fft.rfftn/irfftn
            # call, without their argument handling (~15 us a call here) and writing the result in place
            code.lines.append(Line([Statement(f"{spec} = {POCKETFFT}.r2c({src}, {axes}, True, 0, None, 1)", (src,), (spec,)), Ufunc("multiply", (spec, View(kname)), spec)]))
            inverse = f"{POCKETFFT}.c2r({spec}, {axes}, {size[-1]}, False, 2, %s, 1)"
            if accumulate:
                code.lines.append(Ufunc("add", (dst, Expr(inverse % "None", (spec,))), dst))
            else:
                code.lines.append(Statement(inverse % dst, (spec,), (dst,)))
            return code
        code.lines.append(Line([Statement(f"{spec} = scipy.fft.rfftn({pad_src}, s={size}, axes={axes})", (pad_src,), (spec,)), Ufunc("multiply", (spec, View(kname)), spec)]))
        value = f"scipy.fft.irfftn({spec}, s={size}, axes={axes})"
        if crop:
            value += f"[{crop}]"
        elif any(size[a] != self.shape[a] for a in range(nd)):
            value += "[" + ", ".join([":"] + [f":{n}" for n in self.shape]) + "]"
        if accumulate:
            code.lines.append(Ufunc("add", (dst, Expr(value, (spec,))), dst))
        else:
            code.lines.append(Copy(dst, Expr(value, (spec,))))
        return code


METHODS = {"matrix": MatrixConvolution, "banded": BandedConvolution, "taps": TapsConvolution, "fft": FFTConvolution}


def available_methods(terms: Sequence[Term], shape: Sequence[int], border: str, native: bool = False) -> list[str]:
    """Methods that can compute this convolution (``taps`` only for a step that runs native kernels)."""
    out = []
    if all(t.separable for t in terms):
        out.append("matrix")
        if border == "zero" and len(shape) in (1, 2):
            out.append("banded")
        if native and taps_possible(terms, shape, border):
            out.append("taps")
    out.append("fft")
    return out


def estimated_cost_us(method: str, terms: Sequence[Term], shape: Sequence[int], batch: int, dtype: np.dtype, border: str = "zero") -> float:
    """A deterministic cost model (microseconds). Zero, reflect and replicate borders keep the figures of this
    project's first reference machine (2-core Xeon, AVX-512, OpenBLAS, float32 100x100 matmul 15 us, rfft2
    28 us): the golden record pins the choices they make (refitted to today's machine, 34 recorded choices of
    batched float64 fields would move from matrix to banded). A cyclic border, which no recorded architecture
    has, is costed with today's machine (AMD EPYC, AVX2: a 100x100 matmul 27 us float32, 52 float64; an rfft2 +
    irfft2 pair 99 and 139 us, ~33 of them fixed). docs/speed.md."""
    cells = batch * int(np.prod(shape))
    f32 = np.dtype(dtype) == np.float32
    flop_rate = (130e3 if f32 else 70e3) if border != "cyclic" else (73e3 if f32 else 38e3)  # flops per us
    call = 1.5  # overhead of one NumPy call, us
    if method == "matrix":
        work = sum(2.0 * cells * sum(shape) for _ in terms)
        return work / flop_rate + call * len(shape) * len(terms) * 1.5
    if method == "banded":
        total = 0.0
        for t in terms:
            for a, n in enumerate(shape):
                K = len(t.taps[a])
                s = BandedConvolution.block_size(n, K, last_axis=(a == len(shape) - 1 and len(shape) > 1))
                # the last term: the band matrices' memory traffic, which a step's working set keeps out of cache
                total += 2.0 * cells * (s + K - 1) / flop_rate + 2 * call + cells * 0.0008
        return total
    if method == "taps":  # fused C loops: one pass per axis, a multiply and an add per tap and cell
        # us per tap and cell of an unpaired pass, fitted to paired passes measured here (100 x 100 float32:
        # 15 taps 4.8 us, 45 taps 15 us) through the operation ratio below
        per_tap = 0.045e-3 if np.dtype(dtype) == np.float32 else 0.075e-3
        total = 0.0
        for t in terms:
            for a in range(len(shape)):
                K = len(t.taps[a])
                total += cells * K * per_tap * _tap_operations(K, symmetric(list(t.taps[a]))) / _tap_operations(K, False) + 0.5
                if border == "cyclic":  # the two margin copies of the pass: cells of the margins, a loop each
                    total += (K - 1) * cells / shape[a] * 0.3e-3 + 0.1
        return total
    # fft: forward + multiply + inverse, padded size (a cyclic border transforms the field itself)
    padded = 1
    for a, n in enumerate(shape):
        k = max(len(t.taps[a]) if t.separable else t.dense.shape[a] for t in terms) if terms else 1
        padded *= n if border == "cyclic" else n + k - 1
    if border == "cyclic":  # pocketfft's r2c/c2r called directly: ~8 us of fixed cost left
        return batch * padded * math.log2(max(padded, 2)) * (4.8e-4 if f32 else 7.9e-4) + (8.0 if POCKETFFT else 33.0)
    return batch * padded * math.log2(max(padded, 2)) * 6e-4 + 4 * call


def choose_method(terms: Sequence[Term], shape: Sequence[int], border: str, batch: int, dtype: np.dtype, native: bool = False) -> str:
    options = available_methods(terms, shape, border, native)
    return min(options, key=lambda m: estimated_cost_us(m, terms, shape, batch, dtype, border))


def make_convolution(method: str, name: str, terms: Sequence[Term], shape: Sequence[int], border: str, batch: int, dtype: np.dtype) -> Convolution:
    return METHODS[method](name, terms, shape, border, batch, dtype)
