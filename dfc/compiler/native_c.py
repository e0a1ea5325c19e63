"""C source of the native kernels (native.py finds them in a plan; this renders them).

Each run of statements is one ``int kN(void **P)`` that calls its body with the base pointers as ``restrict``
parameters (GCC trusts restrict on parameters, not on locals). The body holds the statements —
consecutive element-wise ones over the same cells fused into one loop nest (axes that every access walks
contiguously are merged, so a stack of fields is one flat loop), reductions as SIMD max/min with a NaN test,
zero flags and guards as blocked any-tests that vectorise — and the floating-point errors raised, as bits.
Rendering runs twice (``c_source``): the first pass finds the scratch buffers every loop writes before reading
them (and nothing outside the kernels reads), which the second keeps in registers.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dfc.compiler.native_ir import _BINARY, _COMPARE, _CTYPE, _MINMAX, Access, Any_, Elementwise, First, Flag, FlagRef, Item, Not, Operand, PhiloxNoise, Reduce, _collapse, compute_dtype
from dfc.compiler import native_noise
from dfc.semantics import philox

_PRELUDE = """\
#include <fenv.h>
#include <math.h>
/* a kernel returns the floating-point errors it raised (1 overflow, 2 invalid, 4 divide by zero), which
   the step reports as NumPy does for its own calls (np.errstate: raise, warn or ignore) */
static inline void dfc_clear(void) { feclearexcept(FE_OVERFLOW | FE_INVALID | FE_DIVBYZERO); }
static inline int dfc_errors(void) {
    int e = fetestexcept(FE_OVERFLOW | FE_INVALID | FE_DIVBYZERO);
    return (e & FE_OVERFLOW ? 1 : 0) | (e & FE_INVALID ? 2 : 0) | (e & FE_DIVBYZERO ? 4 : 0);
}
/* NumPy's maximum/minimum: a NaN in either argument gives NaN */
static inline float dfc_maxf(float a, float b) { return (a >= b || a != a) ? a : b; }
static inline float dfc_minf(float a, float b) { return (a <= b || a != a) ? a : b; }
static inline double dfc_maxd(double a, double b) { return (a >= b || a != a) ? a : b; }
static inline double dfc_mind(double a, double b) { return (a <= b || a != a) ? a : b; }
"""

_PAIRWISE = """
/* NumPy's pairwise summation of a contiguous run (numpy/_core/src/umath/loops_utils.h.src), operation for operation:
   under 8 values in order from -0; up to 128 a block (8 accumulators); above that halved at a multiple of 8 */
static inline T dfc_block_T(const T *a, long n) {
    T r[8];
    long i;
    for (int j = 0; j < 8; j++) r[j] = a[j];
    for (i = 8; i < n - (n % 8); i += 8)
        for (int j = 0; j < 8; j++) r[j] += a[i + j];
    T res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    for (; i < n; i++) res += a[i];
    return res;
}
/* the blocks of a run of more than 128 values, in order (64 to 128 values each: at most 33 in 4096) */
static void dfc_blocks_T(long off, long n, long *at, long *len, int *m) {
    if (n <= 128) {
        at[*m] = off;
        len[*m] = n;
        (*m)++;
        return;
    }
    long n2 = n / 2;
    n2 -= n2 % 8;
    dfc_blocks_T(off, n2, at, len, m);
    dfc_blocks_T(off + n2, n - n2, at, len, m);
}
/* the halving's sums over the block sums s, in the halving's order */
static T dfc_halves_T(const T *s, long n, int *k) {
    if (n <= 128) return s[(*k)++];
    long n2 = n / 2;
    n2 -= n2 % 8;
    T left = dfc_halves_T(s, n2, k);
    return left + dfc_halves_T(s, n - n2, k);
}
static T dfc_pairwise_T(const T *a, long n) {
    if (n < 8) {
        T res = -0.0; /* as NumPy: a sum of only -0 stays -0 */
        for (long i = 0; i < n; i++) res += a[i];
        return res;
    }
    if (n <= 128) return dfc_block_T(a, n);
    if (n <= 4096) { /* every block first (independent sums, which the CPU overlaps), then the halving's sums */
        long at[64], len[64];
        T s[64];
        int m = 0, k = 0;
        dfc_blocks_T(0, n, at, len, &m);
        for (int b = 0; b < m; b++) s[b] = dfc_block_T(a + at[b], len[b]);
        return dfc_halves_T(s, n, &k);
    }
    long n2 = n / 2;
    n2 -= n2 % 8;
    return dfc_pairwise_T(a, n2) + dfc_pairwise_T(a + n2, n - n2);
}
"""


class CRenderer:
    """Writes the kernels (lists of items over the base table ``P``) as one C file.

    ``dtypes``: each base's element type; ``nz_base``, ``starts_base``, ``literal_base``: the bases of the zero
    flags, the noise windows' starts and the literal table; ``candidates``: the bases nothing outside the kernels
    reads or writes (scratch that may live in registers)."""

    def __init__(self, kernels: list[list], dtypes: list[np.dtype], nz_base: int, starts_base: int, literal_base: int, candidates: set[int], philox: bool, first_base: int = -1):
        self.kernels = kernels
        self.dtypes = dtypes
        self._nz_base, self._starts_base, self._literal_base = nz_base, starts_base, literal_base
        self.candidates = candidates
        self.philox = philox
        self._first_base = first_base
        self.literal_values: list[float] = []
        self._locals: set[tuple[int, int]] = set()  # (loop, base): a temporary living in a register
        self._seen: dict[int, Any] = {}  # base -> [(loop, first access is a write)], or None: not a loop's
        self._label = 0
        self._loops = 0
        self._hoisted: dict[int, tuple[str, str]] = {}  # access -> (C name, "value" | "offset") in the loop being rendered
        self._sums: set[str] = set()  # C types of the pairwise sums the kernels call
        self._noise_sizes: list[int] = []  # the cells of each philox call site (its slot in native_noise)

    def _render(self, k: int, items: list[Item]) -> str:
        self._used: dict[int, str] = {}
        body = self._items(items, "    ")
        # the buffers as restrict parameters of the body: GCC trusts restrict on parameters (not on locals),
        # so it vectorises without run-time alias checks, and loop nests it would otherwise give up on
        used = sorted(self._used.items())
        params = ", ".join(f"{ct} *restrict b{base}" for base, ct in used) or "void"
        lines = [f"static __attribute__((noinline)) int k{k}_body({params}) {{", "    dfc_clear();"]
        lines += body + ["    return dfc_errors();", "}"]
        args = ", ".join(f"({ct} *)P[{base}]" for base, ct in used)
        lines.append(f"int k{k}(void **P) {{ return k{k}_body({args}); }}")
        return "\n".join(lines)

    def _items(self, items: list[Item], ind: str) -> list[str]:
        out: list[str] = []
        group: list[Elementwise] = []

        def flush() -> None:
            if group:
                out.extend(self._loop(group, ind))
                group.clear()

        for it in items:
            if isinstance(it, Elementwise):
                if group and not _fusable(group, it):
                    flush()
                group.append(it)
                continue
            flush()
            if isinstance(it, Reduce):
                out.extend(self._reduce_c(it, ind))
            elif isinstance(it, Flag):
                out.extend(self._any_c(it.src, it.shape, self._nz(it.slot), ind))
            elif isinstance(it, PhiloxNoise):
                out.append(self._philox_c(it, ind))
            else:
                var = self._var()
                out.append(f"{ind}int {var} = 0;")
                out.extend(self._cond_c(it.cond, var, ind))
                out.append(f"{ind}if ({var}) {{")
                out.extend(self._items(it.body, ind + "    "))
                if it.orelse:
                    out.append(f"{ind}}} else {{")
                    out.extend(self._items(it.orelse, ind + "    "))
                out.append(f"{ind}}}")
        flush()
        return out

    def _var(self) -> str:
        self._label += 1
        return f"c{self._label}"

    # ---------------------------------------------------------------- C rendering
    def _ptr(self, a: Access) -> str:
        self._used[a.base] = _CTYPE[a.dtype]
        return f"b{a.base}"

    def _nz(self, slot: int) -> str:
        self._used[self._nz_base] = "unsigned char"
        return f"b{self._nz_base}[{slot}]"

    def _loop(self, group: list[Elementwise], ind: str) -> list[str]:
        self._loops += 1
        loop = self._loops
        shape = group[0].shape
        accesses = [a for st in group for a in [st.out, *st.args, st.where] if isinstance(a, Access)]
        dims, strides = _collapse(shape, [a.strides for a in accesses])
        index = {id(a): s for a, s in zip(accesses, strides)}
        first: dict[int, bool] = {}
        for st in group:
            for a in [*st.args, st.where]:
                if isinstance(a, Access):
                    first.setdefault(a.base, False)
            first.setdefault(st.out.base, st.where is None)
        for base, writes_first in first.items():
            seen = self._seen.setdefault(base, [])
            if seen is not None:
                seen.append((loop, writes_first))
        lines = self._hoist(group, index, loop, ind) if dims else []
        temps = sorted(b for b in first if (loop, b) in self._locals)
        opened, inner = _open_loops(dims, ind)
        closed = _close_loops(dims, ind)
        if not dims and temps:  # a block of its own, so that two such groups may both declare their temporaries
            opened, inner, closed = [f"{ind}{{"], ind + "    ", [f"{ind}}}"]
        lines += opened
        lines += [f"{inner}{_CTYPE[self.dtypes[b]]} t{b};" for b in temps]
        for st in group:
            lines.append(inner + self._statement(st, index, loop) + ";")
        lines += closed
        self._hoisted = {}
        return lines

    def _hoist(self, group: list[Elementwise], index: dict, loop: int, ind: str) -> list[str]:
        """Declarations loading, once before the loop, the values it reads but never writes that are the same for
        every cell (a broadcast scalar, a noise window's start): the compiler then vectorises nests that hold them.
        ``self._hoisted`` maps each such access to its name until the loop is rendered."""
        written = {st.out.base for st in group}
        lines: list[str] = []
        self._hoisted = {}
        for st in group:
            for a in [*st.args, st.where]:
                if not isinstance(a, Access) or a.base in written:
                    continue
                if a.dynamic:
                    name = f"d{len(self._hoisted)}_{loop}"
                    self._used[self._starts_base] = "long long"
                    lines.append(f"{ind}const long {name} = {a.dynamic};")
                    self._hoisted[id(a)] = (name, "offset")
                elif not any(index[id(a)]):
                    name = f"h{len(self._hoisted)}_{loop}"
                    lines.append(f"{ind}const {_CTYPE[a.dtype]} {name} = {self._idx(a, index[id(a)])};")
                    self._hoisted[id(a)] = (name, "value")
        return lines

    def _outside_loops(self, a: Access) -> None:
        self._seen[a.base] = None

    def _idx(self, a: Access, strides: tuple[int, ...]) -> str:
        terms = [str(a.offset)] if a.offset else []
        hoisted = self._hoisted.get(id(a))
        if hoisted is not None and hoisted[1] == "offset":
            terms.append(hoisted[0])
        elif a.dynamic:
            self._used[self._starts_base] = "long long"
            terms.append(a.dynamic)
        terms += [f"i{d}" if s == 1 else f"i{d} * {s}" for d, s in enumerate(strides) if s]
        return f"{self._ptr(a)}[{' + '.join(terms) or '0'}]"

    def _statement(self, st: Elementwise, index: dict, loop: int) -> str:
        ct = compute_dtype(st)
        c = _CTYPE[ct] if ct.kind == "f" else "int"

        def load(a: Operand) -> str:
            if isinstance(a, float):
                return self._literal(a, c)
            hoisted = self._hoisted.get(id(a))
            if hoisted is not None and hoisted[1] == "value":
                text = hoisted[0]
            else:
                text = f"t{a.base}" if (loop, a.base) in self._locals else self._idx(a, index[id(a)])
            return text if a.dtype == ct else f"(({c}){text})"

        args = [load(a) for a in st.args]
        op = st.op
        if op in ("copy", "fill"):
            expr = args[0]
        elif op in _BINARY:
            expr = f"({args[0]} {_BINARY[op]} {args[1]})"
        elif op in _COMPARE:
            expr = f"({args[0]} {_COMPARE[op]} {args[1]})"
        elif op in _MINMAX:
            expr = f"dfc_{_MINMAX[op]}{'f' if ct == np.float32 else 'd'}({args[0]}, {args[1]})"
        elif op == "abs":
            expr = f"{'fabsf' if ct == np.float32 else 'fabs'}({args[0]})"
        else:
            expr = f"(-{args[0]})"
        target = f"t{st.out.base}" if (loop, st.out.base) in self._locals else self._idx(st.out, index[id(st.out)])
        if st.out.dtype.kind == "b":
            value = f"(unsigned char)(({expr}) != 0)"
        else:
            value = expr if st.out.dtype == ct and op not in _COMPARE else f"({_CTYPE[st.out.dtype]})({expr})"
        if st.where is not None:
            hoisted = self._hoisted.get(id(st.where))
            if hoisted is not None and hoisted[1] == "value":
                mask = hoisted[0]
            else:
                mask = f"t{st.where.base}" if (loop, st.where.base) in self._locals else self._idx(st.where, index[id(st.where)])
            return f"if ({mask}) {target} = {value}"
        return f"{target} = {value}"

    def _reduce_axes(self, r: Reduce) -> tuple:
        """The kept axes merged (their source and output strides) and the reduced axes merged (source strides)."""
        kept = [d for d in range(len(r.src_shape)) if d not in r.axes]
        kdims, (ks, ko) = _collapse(tuple(r.src_shape[d] for d in kept), [tuple(r.src.strides[d] for d in kept), r.out.strides])
        rdims, (rs,) = _collapse(tuple(r.src_shape[d] for d in r.axes), [tuple(r.src.strides[d] for d in r.axes)])
        self._outside_loops(r.src)
        self._outside_loops(r.out)
        return kdims, ks, ko, rdims, rs

    def _sum_c(self, r: Reduce, ind: str) -> list[str]:
        """A sum in NumPy's order (``native_ir.sum_order``): ``0 + pairwise(run)`` per cell, or the cells summed
        along the reduced axis in order, the kept axes innermost (a loop that vectorises)."""
        kdims, ks, ko, rdims, rs = self._reduce_axes(r)
        c = _CTYPE[r.src.dtype]
        self._sums.add(c)
        x, y = self._ptr(r.src), self._ptr(r.out)
        src = " + ".join([str(r.src.offset)] + [f"k{d} * {s}" for d, s in enumerate(ks) if s])
        out = " + ".join([str(r.out.offset)] + [f"k{d} * {s}" for d, s in enumerate(ko) if s])
        lines, inner = _open_loops(kdims, ind, "k")
        if r.order == "pairwise":
            n = rdims[0] if rdims else 1
            lines.append(f"{inner}{y}[{out}] = ({c})0 + dfc_pairwise_{c}({x} + {src}, {n});")
            return lines + _close_loops(kdims, ind)
        body = _close_loops(kdims, ind)
        zero = [f"{inner}{y}[{out}] = ({c})0;"]
        lines = lines + zero + body
        lines.append(f"{ind}for (long r = 0; r < {rdims[0]}; r++) {{")
        loops, deep = _open_loops(kdims, ind + "    ", "k")
        lines += loops + [f"{deep}{y}[{out}] = {y}[{out}] + {x}[{src} + r * {rs[0]}];"] + _close_loops(kdims, ind + "    ")
        lines.append(f"{ind}}}")
        return [f"{ind}{{"] + ["    " + line for line in lines] + [f"{ind}}}"]

    def _reduce_c(self, r: Reduce, ind: str) -> list[str]:
        """max/min over the reduced axes: a SIMD reduction (max and min are exact in any order) and a NaN
        test beside it, since NumPy's maximum/minimum propagate NaN."""
        if r.kind == "sum":
            return self._sum_c(r, ind)
        kdims, ks, ko, rdims, rs = self._reduce_axes(r)
        c = _CTYPE[r.src.dtype]
        if not rdims:  # reduced axes of length 1
            rdims, rs = [1], (0,)
        x = self._ptr(r.src)
        lines, inner = _open_loops(kdims, ind, "k")
        first = " + ".join([str(r.src.offset)] + [f"k{d} * {s}" for d, s in enumerate(ks) if s])
        cmp = ">" if r.kind == "max" else "<"
        lines.append(f"{inner}{c} m = {x}[{first}];")
        lines.append(f"{inner}int nan = 0;")
        outer, last = rdims[:-1], rdims[-1]
        body, deep = _open_loops(outer, inner, "j")
        lines += body
        row = " + ".join([first] + [f"j{d} * {s}" for d, s in enumerate(rs[:-1]) if s])
        lines.append(f"{deep}#pragma omp simd reduction({r.kind}:m) reduction(|:nan)")
        lines.append(f"{deep}for (long r = 0; r < {last}; r++) {{ {c} v = {x}[{row} + r * {rs[-1]}]; m = v {cmp} m ? v : m; nan |= v != v; }}")
        lines += _close_loops(outer, inner)
        lines.append(f"{inner}if (nan) m = NAN;")
        out_terms = [str(r.out.offset)] + [f"k{d} * {s}" for d, s in enumerate(ko) if s]
        lines.append(f"{inner}{self._ptr(r.out)}[{' + '.join(out_terms)}] = m;")
        lines += _close_loops(kdims, ind)
        return [f"{ind}{{"] + ["    " + line for line in lines] + [f"{ind}}}"]

    def _philox_c(self, it: PhiloxNoise, ind: str) -> str:
        """The call adding one stream's fresh noise (and advancing its counter): dfc/semantics/philox.py."""
        self._outside_loops(it.ctr)
        self._outside_loops(it.dst)
        ct = _CTYPE[it.dst.dtype]
        fn = "dfc_pnoise_f" if ct == "float" else "dfc_pnoise_d"
        self._noise_sizes.append(it.n)  # the call site's slot (dfc/compiler/native_noise.py)
        return f"{ind}{fn}({len(self._noise_sizes) - 1}, {self._ptr(it.ctr)} + {it.ctr.offset}, {self._ptr(it.dst)} + {it.dst.offset}, {it.n}, {self._literal(it.scale, ct)});"

    def _any_c(self, a: Access, shape: tuple[int, ...], target: str, ind: str) -> list[str]:
        """target = any cell not zero, tested in blocks of 256 cells (a block's test vectorises)."""
        self._outside_loops(a)
        dims, (strides,) = _collapse(shape, [a.strides])
        label = f"done{self._var()}"
        lines = [f"{ind}{target} = 0;"]
        if not dims:
            return lines + [f"{ind}{target} = {self._idx(a, strides)} != 0;"]
        d = len(dims) - 1
        loops, inner = _open_loops(dims[:-1], ind)
        lines += loops + [
            f"{inner}for (long s = 0; s < {dims[-1]}; s += 256) {{",
            f"{inner}    long e = s + 256 < {dims[-1]} ? s + 256 : {dims[-1]};",
            f"{inner}    int any = 0;",
            f"{inner}    for (long i{d} = s; i{d} < e; i{d}++) any |= {self._idx(a, strides)} != 0;",
            f"{inner}    if (any) {{ {target} = 1; goto {label}; }}",
            f"{inner}}}",
        ]
        lines += _close_loops(dims[:-1], ind)
        lines.append(f"{ind}{label}:;")
        return lines

    def _cond_c(self, cond: Any, var: str, ind: str) -> list[str]:
        if isinstance(cond, bool):
            return [f"{ind}{var} = {int(cond)};"]
        if isinstance(cond, FlagRef):
            return [f"{ind}{var} = {self._nz(cond.slot)};"]
        if isinstance(cond, First):
            self._used[self._first_base] = "unsigned char"
            return [f"{ind}{var} = b{self._first_base}[0];"]
        if isinstance(cond, Any_):
            return self._any_c(cond.src, cond.shape, var, ind)
        if isinstance(cond, Not):
            return self._cond_c(cond.value, var, ind) + [f"{ind}{var} = !{var};"]
        lines = self._cond_c(cond.values[0], var, ind)
        for value in cond.values[1:]:
            lines.append(f"{ind}if ({'' if cond.op == 'and' else '!'}{var}) {{")
            lines += self._cond_c(value, var, ind + "    ")
        lines += [f"{ind}}}"] * (len(cond.values) - 1)
        return lines

    def _literal(self, value: float, ctype: str) -> str:
        """A literal of the NumPy source, read from the literal table (float64, as Python holds it, then cast
        as NumPy casts a weak scalar): parameters live in data, so the C source, and the library built from
        it, is the same for every parameter set of an architecture."""
        slot = len(self.literal_values)
        self.literal_values.append(value)
        self._used[self._literal_base] = "const double"
        text = f"b{self._literal_base}[{slot}]"
        return f"((float){text})" if ctype == "float" else f"({text})"

    def c_source(self, title: str) -> str:
        """Render every kernel twice: the first pass finds the candidate buffers that every loop touching them
        writes before it reads them, such as ``tmpN_t = x * c; s += tmpN_t`` or the sigmoid's ``T``: the second
        pass keeps them in registers. ``literal_values`` holds the literal table's values afterwards."""
        self._loops, self._label, self.literal_values, self._noise_sizes = 0, 0, [], []
        for k, items in enumerate(self.kernels):
            self._render(k, items)
        for base, seen in self._seen.items():
            # every loop touching it writes it first: no value of it ever passes from one loop to another
            if base in self.candidates and seen and all(written for _, written in seen):
                self._locals.update((loop, base) for loop, _ in seen)
        self._loops, self._label, self.literal_values, self._noise_sizes = 0, 0, [], []
        kernels = [self._render(k, items) for k, items in enumerate(self.kernels)]
        prelude = _PRELUDE + "".join(_PAIRWISE.replace("T", ct) for ct in sorted(self._sums))
        if self.philox:  # the noise thread is POSIX (pthreads), not C99: declared before the first include
            prelude = "#define _POSIX_C_SOURCE 200809L\n" + prelude + philox.c_source() + native_noise.c_source(self._noise_sizes)
        return f"/* {title}: kernels of the native step, generated by dfc (dfc/compiler/native.py) */\n{prelude}\n" + "\n\n".join(kernels) + "\n"


def _fusable(group: list[Elementwise], st: Elementwise) -> bool:
    """One loop may run the statement with the group: same cells, and every buffer written in the group
    read and written through one and the same view."""
    if st.shape != group[0].shape:
        return False
    views: dict[int, tuple] = {}
    written: set[int] = set()
    for s in group + [st]:
        for a in [s.out, *s.args, s.where]:
            if isinstance(a, Access):
                views.setdefault(a.base, set()).add((a.offset, a.strides))
        written.add(s.out.base)
    return all(len(views[b]) == 1 for b in written)


def _open_loops(dims: list[int], ind: str, var: str = "i") -> tuple[list[str], str]:
    lines = []
    for d, n in enumerate(dims):
        lines.append(f"{ind}{'    ' * d}for (long {var}{d} = 0; {var}{d} < {n}; {var}{d}++) {{")
    return lines, ind + "    " * len(dims)


def _close_loops(dims: list[int], ind: str) -> list[str]:
    return [f"{ind}{'    ' * d}}}" for d in reversed(range(len(dims)))]
