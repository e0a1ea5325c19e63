"""Native kernels: the generated step's element-wise NumPy statements, compiled to C in runs.

The generated step (codegen.py) is NumPy source, one call per operation: ~600 calls for the paper's
architecture, most of them on small arrays where NumPy's 1-3 us per call is the whole cost, and the rest
memory-bound passes over the 100x100 stacks. This pass reads that source back (``ast``) together with the
arrays it binds, finds every maximal run of statements it can translate, and writes each run as one C
function ``void kN(void **P)`` over the same buffers (``P``: their base pointers):

* element-wise ufunc calls with ``out=`` (add, subtract, multiply, divide, maximum, minimum, abs,
  negative, the comparisons), ``np.copyto`` (also with ``where=``), ``x.fill(v)``;
* ``np.maximum.reduce`` / ``np.minimum.reduce`` over axes;
* the zero flags ``nz = x.any()`` and the ``if`` guards built from ``.any()``, flags, ``and/or/not``.

Consecutive element-wise statements over the same cells become one loop (Euler update, sigmoid, a memory
trace: one pass instead of five to ten), unless a buffer written there is also read through another view.
Matrix products, FFTs, noise, ``np.add.reduce`` (NumPy sums pairwise) and ``tanh`` stay NumPy calls.

The arithmetic is NumPy's: the same IEEE operations in the same order and the same types (a float32 step
computes in float32; a Python literal takes the array's type, as NumPy's weak scalars do), compiled without
contraction into fused multiply-adds, so the native step is bit-identical to the NumPy step
(tests/compiler/test_native.py holds them equal on every example).
"""

from __future__ import annotations

import ast
import ctypes
import functools
import math
import warnings
from dataclasses import dataclass, field
from typing import Any, Optional, Union

import numpy as np

from dfc.compiler.cbuild import load

_BINARY = {"add": "+", "subtract": "-", "multiply": "*", "divide": "/"}
_COMPARE = {"greater": ">", "less": "<", "greater_equal": ">=", "less_equal": "<=", "equal": "==", "not_equal": "!="}
_MINMAX = {"maximum": "max", "minimum": "min"}
_UNARY = {"abs", "negative"}
_CTYPE = {np.dtype(np.float32): "float", np.dtype(np.float64): "double", np.dtype(np.bool_): "unsigned char", np.dtype(np.uint8): "unsigned char"}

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


class Untranslatable(Exception):
    pass


@dataclass(frozen=True)
class Access:
    """An array as the C code sees it: base pointer P[base], an offset and strides (in elements) over the
    iteration shape of its statement (0 where it broadcasts)."""

    base: int
    dtype: np.dtype
    offset: int
    strides: tuple[int, ...]
    dynamic: str = ""  # a C expression added to the offset (a noise window's start, drawn each step)


Operand = Union[Access, float]


@dataclass
class Elementwise:
    shape: tuple[int, ...]
    out: Access
    op: str  # a ufunc name, "copy" or "fill"
    args: list[Operand]
    where: Optional[Access] = None


@dataclass
class Reduce:
    kind: str  # max | min
    out: Access  # over the kept axes
    src: Access  # over the source's shape
    src_shape: tuple[int, ...]
    axes: tuple[int, ...]


@dataclass
class Flag:
    name: str
    slot: int
    src: Access
    shape: tuple[int, ...]


@dataclass
class Any_:
    src: Access
    shape: tuple[int, ...]


Cond = Union[Any_, "FlagRef", "BoolOp", "Not", bool]


@dataclass
class FlagRef:
    slot: int


@dataclass
class BoolOp:
    op: str  # and | or
    values: list


@dataclass
class Not:
    value: Any


@dataclass
class If:
    cond: Any
    body: list
    orelse: list


Item = Union[Elementwise, Reduce, Flag, If]


def _owner(arr: np.ndarray) -> np.ndarray:
    while isinstance(arr.base, np.ndarray):
        arr = arr.base
    return arr


@dataclass
class NativeStep:
    """The translated step: Python source calling the kernels, their C source and the bound kernels."""

    python_source: str
    c_source: str
    kernels: int
    statements: int  # NumPy statements the kernels replace
    namespace: dict[str, Any] = field(default_factory=dict)


class Translator:
    def __init__(self, env: dict[str, Any], keep: tuple = ()):
        self.env = env
        self.keep = keep  # arrays read from outside the step (probes, outputs): never kept in registers
        self.owners: list[np.ndarray] = []
        self._owner_index: dict[int, int] = {}
        self.flags: dict[str, int] = {}
        self.kernels: list[list] = []  # the items of each C function, rendered by c_source()
        self._locals: set[tuple[int, int]] = set()  # (loop, base): a temporary living in a register
        self._seen: dict[int, list] = {}  # base -> [(loop, first access is a write)], or None: not a loop's
        self.replaced = 0
        self.nz = np.zeros(0, np.uint8)
        self.starts = np.zeros(0, np.int64)  # this step's window start of every pool-noise stream
        self.streams: list[Any] = []
        self._pending: list[int] = []  # stream slots the run being built reads
        self.fillers: dict[str, Any] = {}  # Python callables drawing the starts before a kernel
        self._label = 0
        self._loops = 0

    # ---------------------------------------------------------------- operands
    def _base(self, owner: np.ndarray) -> int:
        key = id(owner)
        if key not in self._owner_index:
            self._owner_index[key] = len(self.owners)
            self.owners.append(owner)
        return self._owner_index[key]

    def _value(self, node: ast.expr) -> Any:
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
            return float(node.value)
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub) and isinstance(node.operand, ast.Constant):
            return -float(node.operand.value)
        try:
            value = eval(compile(ast.Expression(node), "<operand>", "eval"), {"np": np}, self.env)  # noqa: S307 - dfc's own source
        except Exception as exc:  # noqa: BLE001 - anything it cannot evaluate stays NumPy
            raise Untranslatable(f"cannot evaluate {ast.unparse(node)}") from exc
        if isinstance(value, np.ndarray):
            return value
        raise Untranslatable(f"{ast.unparse(node)} is not an array or a literal")

    def _access(self, arr: np.ndarray, shape: tuple[int, ...]) -> Access:
        if arr.dtype not in _CTYPE:
            raise Untranslatable(f"dtype {arr.dtype}")
        owner = _owner(arr)
        if not owner.flags.owndata:  # e.g. a strided window (as_strided): other views of its memory hide
            raise Untranslatable("an array that does not own its memory")
        if owner.dtype != arr.dtype:
            raise Untranslatable("a view with another dtype")
        try:
            view = np.broadcast_to(arr, shape)
        except ValueError as exc:
            raise Untranslatable("shapes do not broadcast") from exc
        size = arr.itemsize
        delta = arr.__array_interface__["data"][0] - owner.__array_interface__["data"][0]
        if delta % size or any(s % size for s in view.strides):
            raise Untranslatable("unaligned view")
        return Access(self._base(owner), arr.dtype, delta // size, tuple(s // size for s in view.strides))

    def _operand(self, node: ast.expr, shape: tuple[int, ...]) -> Operand:
        value = self._value(node)
        return value if isinstance(value, float) else self._access(value, shape)

    # ---------------------------------------------------------------- statements
    def item(self, st: ast.stmt, top: bool) -> Item:
        if isinstance(st, ast.Expr) and isinstance(st.value, ast.Call):
            return self._call(st.value)
        if isinstance(st, ast.Assign) and top and len(st.targets) == 1 and isinstance(st.targets[0], ast.Name):
            name = st.targets[0].id
            if name in self._assigned_once:
                src = self._any_source(st.value)
                if src is not None:
                    arr = self._value(src)
                    if isinstance(arr, np.ndarray):
                        slot = self.flags.setdefault(name, len(self.flags))
                        return Flag(name, slot, self._access(arr, arr.shape), arr.shape)
        if isinstance(st, ast.If):
            cond = self._cond(st.test)
            pending = len(self._pending)
            body, orelse = [self.item(s, False) for s in st.body], [self.item(s, False) for s in st.orelse]
            if len(self._pending) != pending:  # noise drawn only on some steps: its starts cannot be drawn ahead
                raise Untranslatable("noise under a guard")
            return If(cond, body, orelse)
        raise Untranslatable(type(st).__name__)

    @staticmethod
    def _any_source(node: ast.expr) -> Optional[ast.expr]:
        if isinstance(node, ast.Call) and not node.args and not node.keywords and isinstance(node.func, ast.Attribute) and node.func.attr == "any":
            return node.func.value
        return None

    def _cond(self, node: ast.expr) -> Any:
        src = self._any_source(node)
        if src is not None:
            arr = self._value(src)
            if not isinstance(arr, np.ndarray):
                raise Untranslatable("any() of a literal")
            return Any_(self._access(arr, arr.shape), arr.shape)
        if isinstance(node, ast.Name) and node.id in self.flags:
            return FlagRef(self.flags[node.id])
        if isinstance(node, ast.Constant) and isinstance(node.value, bool):
            return node.value
        if isinstance(node, ast.BoolOp):
            return BoolOp("and" if isinstance(node.op, ast.And) else "or", [self._cond(v) for v in node.values])
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.Not):
            return Not(self._cond(node.operand))
        raise Untranslatable(f"condition {ast.unparse(node)}")

    def _call(self, call: ast.Call) -> Union[Item, list]:
        func = call.func
        kw = {k.arg: k.value for k in call.keywords}
        if isinstance(func, ast.Name) and hasattr(self.env.get(func.id), "pool_windows") and len(call.args) == 1 and not kw:
            return self._pool_noise(self.env[func.id].pool_windows, self._value(call.args[0]))
        if isinstance(func, ast.Attribute) and func.attr == "fill" and len(call.args) == 1 and not kw:
            out = self._value(func.value)
            value = self._value(call.args[0])
            if not isinstance(out, np.ndarray) or not isinstance(value, float):
                raise Untranslatable("fill")
            return Elementwise(out.shape, self._access(out, out.shape), "fill", [value])
        name = ast.unparse(func)
        if name in ("np.maximum.reduce", "np.minimum.reduce"):
            return self._reduce(call, name.split(".")[1], kw)
        if not name.startswith("np."):
            raise Untranslatable(name)
        op = name[3:]
        if op == "copyto":
            if len(call.args) != 2 or set(kw) - {"where"}:
                raise Untranslatable("copyto arguments")
            dst = self._value(call.args[0])
            if not isinstance(dst, np.ndarray):
                raise Untranslatable("copyto target")
            where = None
            if "where" in kw:
                mask = self._value(kw["where"])
                if not isinstance(mask, np.ndarray) or mask.dtype != np.bool_:
                    raise Untranslatable("copyto where")
                where = self._access(mask, dst.shape)
            stmt = Elementwise(dst.shape, self._access(dst, dst.shape), "copy", [self._operand(call.args[1], dst.shape)], where)
            return self._checked(stmt)
        nin = 1 if op in _UNARY else 2 if op in _BINARY or op in _COMPARE or op in _MINMAX else 0
        if not nin or len(call.args) != nin or set(kw) != {"out"}:
            raise Untranslatable(name)
        out = self._value(kw["out"])
        if not isinstance(out, np.ndarray):
            raise Untranslatable("out")
        stmt = Elementwise(out.shape, self._access(out, out.shape), op, [self._operand(a, out.shape) for a in call.args])
        return self._checked(stmt)

    def _pool_noise(self, windows: tuple, dst: Any) -> list:
        """dst[b] += this step's window of instance b's pre-scaled pool (noise.py's pool adder)."""
        streams, pools, shape = windows
        if not isinstance(dst, np.ndarray) or dst.shape != (len(streams),) + tuple(shape):
            raise Untranslatable("noise target")
        items = []
        for b, (stream, pool) in enumerate(zip(streams, pools)):
            slot = len(self.streams)
            self.streams.append(stream)
            self._pending.append(slot)
            window = self._access(pool[: int(np.prod(shape))].reshape(shape), tuple(shape))
            window = Access(window.base, window.dtype, 0, window.strides, f"(long)b{self._starts_base}[{slot}]")
            target = self._access(dst[b], tuple(shape))
            items.append(Elementwise(tuple(shape), target, "add", [target, window]))
        return items

    def _checked(self, stmt: Elementwise) -> Elementwise:
        """NumPy buffers an input overlapping its output through another view; a C loop would not."""
        for a in stmt.args + ([stmt.where] if stmt.where else []):
            if isinstance(a, Access) and a.base == stmt.out.base and (a.offset, a.strides) != (stmt.out.offset, stmt.out.strides):
                raise Untranslatable("input overlaps the output")
        kinds = {a.dtype.kind for a in stmt.args if isinstance(a, Access)}
        if kinds - {"f", "b"} or stmt.out.dtype.kind not in "fb":
            raise Untranslatable("types")
        if stmt.op in _BINARY or stmt.op in _MINMAX or stmt.op in _UNARY:
            if self._compute_dtype(stmt).kind != "f":
                raise Untranslatable("arithmetic on booleans")
        return stmt

    def _reduce(self, call: ast.Call, kind: str, kw: dict) -> Reduce:
        if len(call.args) != 1 or set(kw) != {"axis", "out"}:
            raise Untranslatable("reduce arguments")
        src, out = self._value(call.args[0]), self._value(kw["out"])
        axes = ast.literal_eval(kw["axis"])
        axes = (axes,) if isinstance(axes, int) else tuple(axes)
        if not isinstance(src, np.ndarray) or not isinstance(out, np.ndarray) or src.dtype.kind != "f" or out.dtype != src.dtype:
            raise Untranslatable("reduce operands")
        axes = tuple(a % src.ndim for a in axes)
        kept = tuple(n for d, n in enumerate(src.shape) if d not in axes)
        if out.shape != kept or _owner(out) is _owner(src) or any(src.shape[a] == 0 for a in axes):
            raise Untranslatable("reduce shape")
        return Reduce("max" if kind == "maximum" else "min", self._access(out, out.shape), self._access(src, src.shape), src.shape, axes)

    @staticmethod
    def _compute_dtype(stmt: Elementwise) -> np.dtype:
        arrays = [a.dtype for a in stmt.args if isinstance(a, Access)]
        floats = [d for d in arrays if d.kind == "f"]
        if floats:
            return np.result_type(*floats)
        if arrays:
            return np.dtype(np.bool_)
        return stmt.out.dtype if stmt.out.dtype.kind == "f" else np.dtype(np.float64)

    # ---------------------------------------------------------------- blocks
    def block(self, stmts: list[ast.stmt], top: bool, prefix: str) -> list[ast.stmt]:
        """The statements with every translatable run replaced by a kernel call."""
        new: list[ast.stmt] = []
        run: list[Item] = []
        count = [0]

        def flush() -> None:
            if not run:
                return
            name = self._emit_kernel(run)
            if self._pending:
                new.append(ast.parse(f"_s{name}()").body[0])
                self.fillers[f"_s{name}"] = _starts_filler([(slot, self.streams[slot]) for slot in self._pending], self.starts)
                self._pending = []
            new.append(ast.parse(f"if (_e := {name}()):\n    _fp_errors(_e, {name[2:]})").body[0])
            flags = [it for it in run if isinstance(it, Flag)]
            if flags:
                lo, hi = flags[0].slot, flags[-1].slot + 1
                targets = ", ".join(f.name for f in flags)
                new.append(ast.parse(f"{targets}, = _NZ[{lo}:{hi}].tolist()").body[0])
            self.replaced += count[0]
            run.clear()
            count[0] = 0

        for st in stmts:
            pending = len(self._pending)
            try:
                it = self.item(st, top)
            except Untranslatable:
                del self._pending[pending:]
                flush()
                if isinstance(st, ast.If):
                    st.body = self.block(st.body, False, prefix) or [ast.Pass()]
                    st.orelse = self.block(st.orelse, False, prefix)
                new.append(st)
                continue
            run.extend(it if isinstance(it, list) else [it])
            count[0] += _count(st)
        flush()
        return new

    def _emit_kernel(self, items: list[Item]) -> str:
        self.kernels.append(list(items))
        return f"_k{len(self.kernels) - 1}"

    def _render(self, k: int, items: list[Item]) -> str:
        self._used: dict[int, str] = {}
        body = self._items(items, "    ")
        lines = [f"int k{k}(void **P) {{"]
        lines += [f"    {ct} *restrict b{base} = ({ct} *)P[{base}];" for base, ct in sorted(self._used.items())]
        lines += ["    dfc_clear();"] + body + ["    return dfc_errors();", "}"]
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
        for base, written in first.items():
            seen = self._seen.setdefault(base, [])
            if seen is not None:
                seen.append((loop, written))
        lines, inner = _open_loops(dims, ind)
        temps = sorted(b for b in first if (loop, b) in self._locals)
        lines += [f"{inner}{_CTYPE[self.owners[b].dtype]} t{b};" for b in temps]
        for st in group:
            lines.append(inner + self._statement(st, index, loop) + ";")
        lines += _close_loops(dims, ind)
        return lines

    def _outside_loops(self, a: Access) -> None:
        self._seen[a.base] = None

    def _idx(self, a: Access, strides: tuple[int, ...]) -> str:
        terms = [str(a.offset)] if a.offset else []
        if a.dynamic:
            self._used[self._starts_base] = "long long"
            terms.append(a.dynamic)
        terms += [f"i{d}" if s == 1 else f"i{d} * {s}" for d, s in enumerate(strides) if s]
        return f"{self._ptr(a)}[{' + '.join(terms) or '0'}]"

    def _statement(self, st: Elementwise, index: dict, loop: int) -> str:
        ct = self._compute_dtype(st)
        c = _CTYPE[ct] if ct.kind == "f" else "int"

        def load(a: Operand) -> str:
            if isinstance(a, float):
                return _literal(a, c)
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
            mask = f"t{st.where.base}" if (loop, st.where.base) in self._locals else self._idx(st.where, index[id(st.where)])
            return f"if ({mask}) {target} = {value}"
        return f"{target} = {value}"

    def _reduce_c(self, r: Reduce, ind: str) -> list[str]:
        """max/min over the reduced axes: a SIMD reduction (max and min are exact in any order) and a NaN
        test beside it, since NumPy's maximum/minimum propagate NaN."""
        kept = [d for d in range(len(r.src_shape)) if d not in r.axes]
        kdims, (ks, ko) = _collapse(tuple(r.src_shape[d] for d in kept), [tuple(r.src.strides[d] for d in kept), r.out.strides])
        rdims, (rs,) = _collapse(tuple(r.src_shape[d] for d in r.axes), [tuple(r.src.strides[d] for d in r.axes)])
        self._outside_loops(r.src)
        self._outside_loops(r.out)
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

    # ---------------------------------------------------------------- whole functions
    def translate(self, tree: ast.Module, functions: tuple[str, ...]) -> None:
        bind = next(n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "bind")
        self.nz = np.zeros(1024, np.uint8)  # flag slots
        self._nz_base = self._base(self.nz)
        self.starts = np.zeros(1024, np.int64)
        self._starts_base = self._base(self.starts)
        for fn in bind.body:
            if isinstance(fn, ast.FunctionDef) and fn.name in functions:
                assigned: dict[str, int] = {}
                for node in ast.walk(fn):
                    if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
                        assigned[node.id] = assigned.get(node.id, 0) + 1
                self._assigned_once = {n for n, k in assigned.items() if k == 1}
                fn.body = self.block(fn.body, True, fn.name)
        if len(self.flags) > len(self.nz) or len(self.streams) > len(self.starts):
            raise Untranslatable("too many flags or noise streams")  # the NumPy step runs
        names = [f"_k{i}" for i in range(len(self.kernels))] + ["_NZ", "_fp_errors"] + sorted(self.fillers)
        bind.body[:0] = [ast.parse(f"{n} = ns[{n!r}]").body[0] for n in names]
        ast.fix_missing_locations(tree)

    def c_source(self, title: str, tree: ast.Module) -> str:
        """Render every kernel twice: the first pass finds the scratch buffers that every loop touching them
        writes before it reads them, that no Python statement reads and that no probe reads (``keep``), such
        as ``tmpN_t = x * c; s += tmpN_t`` or the sigmoid's ``T``: the second pass keeps them in registers."""
        bind = next(n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "bind")
        loads = {n.id for fn in bind.body if isinstance(fn, ast.FunctionDef) for n in ast.walk(fn) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load)}
        # memory that Python statements or outside readers touch, under any name (views, strided windows)
        outside = [_bounds(v) for n, v in self.env.items() if isinstance(v, np.ndarray) and n in loads]
        outside += [_bounds(v) for v in self.keep]
        candidates = set()
        for base, owner in enumerate(self.owners):
            lo, hi = _bounds(owner)
            if not any(a < hi and lo < b for a, b in outside):
                candidates.add(base)
        self._loops, self._label = 0, 0
        for k, items in enumerate(self.kernels):
            self._render(k, items)
        for base, seen in self._seen.items():
            # every loop touching it writes it first: no value of it ever passes from one loop to another
            if base in candidates and seen and all(written for _, written in seen):
                self._locals.update((loop, base) for loop, _ in seen)
        self._loops, self._label = 0, 0
        kernels = [self._render(k, items) for k, items in enumerate(self.kernels)]
        return f"/* {title}: kernels of the native step, generated by dfc (dfc/compiler/native.py) */\n{_PRELUDE}\n" + "\n\n".join(kernels) + "\n"


def _fp_errors(bits: int, number: int) -> None:
    """Report the floating-point errors a kernel raised as NumPy reports its own (``np.seterr``)."""
    settings = np.geterr()
    for bit, kind, text in ((4, "divide", "divide by zero"), (1, "over", "overflow"), (2, "invalid", "invalid value")):
        if bits & bit and settings[kind] != "ignore":
            message = f"{text} encountered in native kernel k{number}"
            if settings[kind] == "raise":
                raise FloatingPointError(message)
            warnings.warn(message, RuntimeWarning, stacklevel=3)


def _bounds(arr: np.ndarray) -> tuple[int, int]:
    return np.lib.array_utils.byte_bounds(arr)


def _starts_filler(slots: list[tuple[int, Any]], starts: np.ndarray) -> Any:
    def fill() -> None:
        for slot, stream in slots:
            starts[slot] = stream.start()

    return fill


def _count(st: ast.stmt) -> int:
    return sum(isinstance(n, ast.Call) for n in ast.walk(st))


def _literal(value: float, ctype: str) -> str:
    if math.isnan(value):
        text = "NAN"
    elif math.isinf(value):
        text = "INFINITY" if value > 0 else "(-INFINITY)"
    else:
        text = repr(float(value))
    return f"(({ctype}){text})" if ctype == "float" else f"({text})"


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


def _collapse(shape: tuple[int, ...], strides: list[tuple[int, ...]]) -> tuple[list[int], list[tuple[int, ...]]]:
    """Drop axes of length 1 and merge neighbouring axes every access walks contiguously."""
    keep = [d for d, n in enumerate(shape) if n != 1]
    dims = [shape[d] for d in keep]
    cols = [[s[d] for d in keep] for s in strides]
    d = len(dims) - 2
    while d >= 0:
        if all(c[d] == c[d + 1] * dims[d + 1] for c in cols):
            dims[d] *= dims[d + 1]
            del dims[d + 1]
            for c in cols:
                c[d] = c[d + 1]
                del c[d + 1]
        d -= 1
    return dims, [tuple(c) for c in cols]


def _open_loops(dims: list[int], ind: str, var: str = "i") -> tuple[list[str], str]:
    lines = []
    for d, n in enumerate(dims):
        lines.append(f"{ind}{'    ' * d}for (long {var}{d} = 0; {var}{d} < {n}; {var}{d}++) {{")
    return lines, ind + "    " * len(dims)


def _close_loops(dims: list[int], ind: str) -> list[str]:
    return [f"{ind}{'    ' * d}}}" for d in reversed(range(len(dims)))]


def closure_env(*functions: Any) -> dict[str, Any]:
    """The names a generated step binds (its closure), for evaluating the operands of its statements."""
    env: dict[str, Any] = {}
    for fn in functions:
        for name, cell in zip(fn.__code__.co_freevars, fn.__closure__ or ()):
            try:
                env[name] = cell.cell_contents
            except ValueError:  # a cell not filled yet (the other nested function)
                pass
    return env


def accelerate(source: str, env: dict[str, Any], title: str, keep: tuple = ()) -> NativeStep:
    """Translate a generated step; raises ``NativeUnavailable`` when no C compiler works. ``keep``: the
    buffers read from outside the step (every output location), which stay in memory."""
    tree = ast.parse(source)
    tr = Translator(env, keep)
    tr.translate(tree, ("outputs", "step"))
    c_source = tr.c_source(title, tree)
    lib = load(c_source)
    table = (ctypes.c_void_p * len(tr.owners))(*[o.ctypes.data for o in tr.owners])
    namespace: dict[str, Any] = {"_NZ": tr.nz, "_fp_errors": _fp_errors, "_native_table": table, "_native_owners": tr.owners, "_native_lib": lib, **tr.fillers}
    for i in range(len(tr.kernels)):
        fn = getattr(lib, f"k{i}")
        fn.restype = ctypes.c_int
        fn.argtypes = [ctypes.c_void_p]
        namespace[f"_k{i}"] = functools.partial(fn, table)
    return NativeStep(ast.unparse(tree), c_source, len(tr.kernels), tr.replaced, namespace)
