"""Native kernels: the generated step's element-wise NumPy statements, compiled to C in runs.

The generated step (codegen.py) is NumPy source, one call per operation: ~600 calls for the paper's
architecture, most of them on small arrays where NumPy's 1-3 us per call is the whole cost, and the rest
memory-bound passes over the 100x100 stacks. This pass reads that source back (``ast``) together with the
arrays it binds, finds every maximal run of statements it can translate (native_ir.py), and has each run
written as one C function ``int kN(void **P)`` over the same buffers (native_c.py; ``P``: their base pointers):

* element-wise ufunc calls with ``out=`` (add, subtract, multiply, divide, maximum, minimum, abs,
  negative, the comparisons), ``np.copyto`` (also with ``where=``), ``x.fill(v)``;
* ``np.maximum.reduce`` / ``np.minimum.reduce`` over axes;
* the zero flags ``nz = x.any()`` and the ``if`` guards built from ``.any()``, flags, ``and/or/not``;
* the pool-noise windows (noise.py; their offsets are still drawn by each element's own stream, just before
  the kernel runs) and the counter-based noise (``philox``: generated inside the kernel, bit for bit the
  numbers of the NumPy step, dfc/semantics/philox.py).

The step then calls the kernels where the runs were; matrix products, FFTs, ``np.add.reduce`` (NumPy sums
pairwise), ``tanh`` and the 0-D noise groups stay NumPy calls. The arithmetic is NumPy's: the same IEEE
operations in the same order and the same types (a float32 step computes in float32; a Python literal takes
the array's type, as NumPy's weak scalars do), compiled without contraction into fused multiply-adds, so the
native step is bit-identical to the NumPy step (tests/compiler/test_native.py).
"""

from __future__ import annotations

import ast
import ctypes
import functools
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional, Union

import numpy as np

from dfc.compiler.native_c import CRenderer
from dfc.compiler.native_ir import _BINARY, _COMPARE, _CTYPE, _MINMAX, _UNARY, Access, Any_, BoolOp, Elementwise, Flag, FlagRef, If, Item, Not, Operand, PhiloxNoise, Reduce, Untranslatable
from dfc.compiler.native_ir import owner as _owner
from dfc.compiler.native_ir import squeezed

@dataclass
class NativeStep:
    """The translated step: Python source calling the kernels, their C source and the bound kernels."""

    python_source: str
    c_source: str
    kernels: int
    statements: int  # NumPy statements the kernels replace
    namespace: dict[str, Any] = field(default_factory=dict)


class Translator(CRenderer):
    """Reads a generated step (``translate``) into kernels and rewrites it to call them."""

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
        self.fillers: dict[str, Any] = {}  # name -> the (slot, stream) pairs whose starts it draws before a kernel
        self.philox = False  # a kernel generates counter-based noise: the C source includes its generator
        self._label = 0
        self._loops = 0
        self._hoisted: dict[int, tuple[str, str]] = {}  # access -> (C name, "value" | "offset") in the loop being rendered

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
        if isinstance(func, ast.Name) and hasattr(self.env.get(func.id), "philox_streams") and len(call.args) == 1 and not kw:
            return self._philox_noise(self.env[func.id].philox_streams, self._value(call.args[0]))
        if isinstance(func, ast.Attribute) and func.attr == "fill" and len(call.args) == 1 and not kw:
            out = self._value(func.value)
            value = self._value(call.args[0])
            if not isinstance(out, np.ndarray) or not isinstance(value, float):
                raise Untranslatable("fill")
            return squeezed(Elementwise(out.shape, self._access(out, out.shape), "fill", [value]))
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
            items.append(squeezed(Elementwise(tuple(shape), target, "add", [target, window])))
        return items

    def _philox_noise(self, spec: tuple, dst: Any) -> list:
        """dst[b] += scale * xi_b, xi_b this step's numbers of instance b's counter-based stream (noise.py)."""
        streams, shape, scale = spec
        if not isinstance(dst, np.ndarray) or dst.shape != (len(streams),) + tuple(shape) or dst.dtype.kind != "f":
            raise Untranslatable("noise target")
        n = int(np.prod(shape))
        items: list = []
        for b, stream in enumerate(streams):
            row = dst[b]
            if not row.flags.c_contiguous:
                raise Untranslatable("noise target not contiguous")
            items.append(PhiloxNoise(self._access(stream.ctr, (4,)), self._access(row.reshape(n), (n,)), n, float(scale)))
        self.philox = True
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
        return squeezed(stmt)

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
    def block(self, stmts: list[ast.stmt], top: bool) -> list[ast.stmt]:
        """The statements with every translatable run replaced by a kernel call."""
        new: list[ast.stmt] = []
        run: list[Item] = []
        count = [0]

        def flush() -> None:
            if not run:
                return
            self.kernels.append(list(run))
            name = f"_k{len(self.kernels) - 1}"
            if self._pending:
                new.append(ast.parse(f"_s{name}()").body[0])
                self.fillers[f"_s{name}"] = [(slot, self.streams[slot]) for slot in self._pending]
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
                    st.body = self.block(st.body, False) or [ast.Pass()]
                    st.orelse = self.block(st.orelse, False)
                new.append(st)
                continue
            run.extend(it if isinstance(it, list) else [it])
            count[0] += _count(st)
        flush()
        return new

    def translate(self, tree: ast.Module, functions: tuple[str, ...]) -> None:
        bind = next(n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "bind")
        # the flag and noise-start tables: placeholders now, sized once their slots are known (below)
        self._nz_base = self._base(self.nz)
        self._starts_base = self._base(self.starts)
        # at most one table slot per literal of the source (values filled in by c_source)
        count = sum(isinstance(n, ast.Constant) and isinstance(n.value, float) or isinstance(n, ast.Constant) and type(n.value) is int for n in ast.walk(tree))
        self.literals = np.zeros(max(count, 1), np.float64)
        self._literal_base = self._base(self.literals)
        for fn in bind.body:
            if isinstance(fn, ast.FunctionDef) and fn.name in functions:
                assigned: dict[str, int] = {}
                for node in ast.walk(fn):
                    if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
                        assigned[node.id] = assigned.get(node.id, 0) + 1
                self._assigned_once = {n for n, k in assigned.items() if k == 1}
                fn.body = self.block(fn.body, True)
        self.nz = self.owners[self._nz_base] = np.zeros(max(len(self.flags), 1), np.uint8)
        self.starts = self.owners[self._starts_base] = np.zeros(max(len(self.streams), 1), np.int64)
        self.fillers = {name: _starts_filler(slots, self.starts) for name, slots in self.fillers.items()}
        names = [f"_k{i}" for i in range(len(self.kernels))] + ["_NZ", "_fp_errors"] + sorted(self.fillers)
        bind.body[:0] = [ast.parse(f"{n} = ns[{n!r}]").body[0] for n in names]
        ast.fix_missing_locations(tree)


def _fp_errors(bits: int, number: int) -> None:
    """Report the floating-point errors a kernel raised as NumPy reports its own (``np.seterr``)."""
    settings = np.geterr()
    for bit, kind, text in ((4, "divide", "divide by zero"), (1, "over", "overflow"), (2, "invalid", "invalid value")):
        if bits & bit and settings[kind] != "ignore":
            message = f"{text} encountered in native kernel k{number}"
            if settings[kind] == "raise":
                raise FloatingPointError(message)
            warnings.warn(message, RuntimeWarning, stacklevel=3)


def _starts_filler(slots: list[tuple[int, Any]], starts: np.ndarray) -> Any:
    """This step's window offsets of every stream a kernel reads (``_PoolStream.start``, inlined)."""
    def fill() -> None:
        for slot, stream in slots:
            i = stream.next
            if i >= len(stream.offsets):
                starts[slot] = stream.start()
                continue
            starts[slot] = stream.offsets[i]
            stream.next = i + 1

    return fill


def _count(st: ast.stmt) -> int:
    return sum(isinstance(n, ast.Call) for n in ast.walk(st))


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


@dataclass
class NativePlan:
    """A translated step whose kernels' library may not be built yet: ``bind`` it to the built library."""

    python_source: str
    c_source: str
    translator: Translator

    def bind(self, library: Path) -> NativeStep:
        tr = self.translator
        lib = ctypes.CDLL(str(library))
        table = (ctypes.c_void_p * len(tr.owners))(*[o.ctypes.data for o in tr.owners])
        namespace: dict[str, Any] = {"_NZ": tr.nz, "_fp_errors": _fp_errors, "_native_table": table, "_native_owners": tr.owners, "_native_lib": lib, **tr.fillers}
        for i in range(len(tr.kernels)):
            fn = getattr(lib, f"k{i}")
            fn.restype = ctypes.c_int
            fn.argtypes = [ctypes.c_void_p]
            namespace[f"_k{i}"] = functools.partial(fn, ctypes.addressof(table))  # an int converts fastest
        return NativeStep(self.python_source, self.c_source, len(tr.kernels), tr.replaced, namespace)


def translate_step(source: str, env: dict[str, Any], title: str, keep: tuple = ()) -> NativePlan:
    """Translate a generated step into kernels (no compiler needed yet). ``keep``: the buffers read from
    outside the step (every output location), which stay in memory."""
    tree = ast.parse(source)
    tr = Translator(env, keep)
    tr.translate(tree, ("outputs", "step"))
    c_source = tr.c_source(title, tree)
    return NativePlan(ast.unparse(tree), c_source, tr)
