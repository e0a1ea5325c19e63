"""The C backend: a plan's element-wise operations compiled to C kernels, in runs.

The NumPy step is one call per operation: ~600 calls for the paper's architecture, most of them on small arrays
where NumPy's 1-3 us per call is the whole cost, and the rest memory-bound passes over the 100x100 stacks. This
backend walks the plan (dfc/ir), finds every maximal run of operations it can run as C (``Translator``) and has
each run written as one C function ``int kN(void **P)`` over the same buffers (native_c.py; ``P``: their base
pointers, bound when the library is loaded):

* ``Ufunc`` (add, subtract, multiply, divide, maximum, minimum, abs, negative, the comparisons), ``Copy`` (also
  with ``where``), ``Fill``; ``Reduce`` with max or min, and sums in NumPy's own order (``native_ir.sum_order``);
* the zero flags (``SetFlag``) and the ``Guard`` blocks whose conditions are built from them, ``AnyOf`` and
  ``First`` (the step's ``first``, which the step writes to a one-byte table before its first kernel);
* the pool-noise windows (their offsets are still drawn by each element's own stream, just before the kernel
  runs) and the counter-based noise (``philox``: generated inside the kernel, bit for bit the numbers of the
  NumPy step, dfc/semantics/philox.py).

Every operand's base, offset and strides come from its view's text (dfc/ir/views.py), so the C source needs no
array; aliasing is decided on those symbolic layouts. Matrix products, FFTs, sums (NumPy sums pairwise), ``tanh``
and the 0-D noise groups stay NumPy statements, rendered by the NumPy backend around the kernel calls. The
arithmetic is NumPy's: the same IEEE operations in the same order and types (a float32 step computes in float32;
a literal takes the array's type, as NumPy's weak scalars do), compiled without contraction into fused
multiply-adds, so the native step is bit-identical to the NumPy step (tests/compiler/test_native.py).
"""

from __future__ import annotations

import ctypes
import functools
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

import numpy as np

from dfc.compiler.native_c import CRenderer
from dfc.compiler import native_noise
from dfc.compiler.native_ir import _BINARY, _COMPARE, _CTYPE, _MINMAX, _UNARY, Access, Any_, BoolOp, Elementwise, First, Flag, FlagRef, If, Item, Operand, PhiloxNoise, Reduce, Untranslatable, compute_dtype, squeezed, sum_order
from dfc.compiler.numpy_backend import render
from dfc.ir import ops as o
from dfc.ir.plan import Plan
from dfc.ir.views import Layout, Resolver, Unresolvable


@dataclass(frozen=True)
class NoiseBinding:
    """How the runtime adds one noise request: ``pool`` windows (``streams`` instances) or ``philox`` streams;
    anything else stays a NumPy call."""

    kind: str  # "pool" | "philox"
    instances: int
    shape: tuple[int, ...]
    scale: float = 0.0


@dataclass
class NativeStep:
    """The translated step: Python source calling the kernels, their C source and the bound kernels."""

    python_source: str
    c_source: str
    kernels: int
    statements: int  # NumPy statements the kernels replace
    namespace: dict[str, Any] = field(default_factory=dict)


_ELEMENTWISE = set(_BINARY) | set(_COMPARE) | set(_MINMAX) | _UNARY


class Translator:
    """Finds the runs of a plan's operations the kernels run (``items``) and the C items of each run."""

    def __init__(self, plan: Plan, noise: dict[str, NoiseBinding], keep: set[str]):
        self.plan = plan
        self.res = Resolver(plan)
        self.noise = noise
        self.bases: list[tuple[str, Any]] = []  # ("array", name) | ("table", nz|starts|literals) | ("pool"|"ctr", adder, b)
        self.dtypes: list[np.dtype] = []
        self._index: dict[tuple, int] = {}
        self.flags: dict[str, int] = {}
        self.kernels: list[list] = []
        self.streams: list[tuple[str, int]] = []  # pool-noise slots: (adder, instance)
        self._pending: list[int] = []
        self.fillers: dict[str, list[int]] = {}  # name -> the stream slots whose starts it draws before a kernel
        self.philox = False
        self.replaced = 0
        self.outside: set[str] = {self._owner(n) for n in keep}  # bases read or written outside the kernels
        self.nz_base = self._base(("table", "nz"), np.dtype(np.uint8))
        self.starts_base = self._base(("table", "starts"), np.dtype(np.int64))
        self.literal_base = self._base(("table", "literals"), np.dtype(np.float64))
        self.first_base = -1  # the table holding the step's `first`, once a kernel tests it
        self.first_ok = False  # `first` exists where the items being translated run (the step, not outputs())

    def _owner(self, name: str) -> str:
        try:
            return self.res.name(name).base
        except Unresolvable:
            return name

    def _base(self, key: tuple, dtype: np.dtype) -> int:
        if key not in self._index:
            self._index[key] = len(self.bases)
            self.bases.append(key)
            self.dtypes.append(np.dtype(dtype))
        return self._index[key]

    # ---------------------------------------------------------------- operands
    def _layout(self, view: Any) -> Layout:
        if not isinstance(view, o.View):
            raise Untranslatable("not a view")
        try:
            lay = self.res.view(view)
        except Unresolvable as exc:
            raise Untranslatable(str(exc)) from exc
        if lay.dtype not in _CTYPE:
            raise Untranslatable(f"dtype {lay.dtype}")
        return lay

    def _access(self, lay: Layout, shape: tuple[int, ...]) -> Access:
        try:
            strides = lay.broadcast(shape)
        except Unresolvable as exc:
            raise Untranslatable(str(exc)) from exc
        return Access(self._base(("array", lay.base), lay.dtype), lay.dtype, lay.offset, strides)

    def _operand(self, a: o.Operand, shape: tuple[int, ...]) -> Operand:
        if isinstance(a, float):
            return a
        return self._access(self._layout(a), shape)

    # ---------------------------------------------------------------- operations
    def item(self, op: Any, top: bool) -> Any:
        if isinstance(op, o.Guard):
            cond = self._cond(op.cond)
            pending = len(self._pending)
            body = [x for it in op.body for x in self._items(it, False)]
            orelse = [x for it in op.orelse for x in self._items(it, False)]
            if len(self._pending) != pending:  # noise drawn only on some steps: its starts cannot be drawn ahead
                raise Untranslatable("noise under a guard")
            return If(cond, body, orelse)
        if isinstance(op, o.SetFlag):
            if not top:
                raise Untranslatable("a flag set under a guard")
            lay = self._layout(op.src)
            slot = self.flags.setdefault(op.flag, len(self.flags))
            return Flag(op.flag, slot, self._access(lay, lay.shape), lay.shape)
        if isinstance(op, o.Noise):
            return self._noise(op)
        if isinstance(op, o.Fill):
            lay = self._layout(op.out)
            return squeezed(Elementwise(lay.shape, self._access(lay, lay.shape), "fill", [float(op.value)]))
        if isinstance(op, o.Copy):
            lay = self._layout(op.out)
            where = None
            if op.where is not None:
                mask = self._layout(op.where)
                if mask.dtype != np.bool_:
                    raise Untranslatable("copyto where")
                where = self._access(mask, lay.shape)
            return self._checked(Elementwise(lay.shape, self._access(lay, lay.shape), "copy", [self._operand(op.src, lay.shape)], where))
        if isinstance(op, o.Ufunc) and op.op in _ELEMENTWISE:
            lay = self._layout(op.out)
            return self._checked(Elementwise(lay.shape, self._access(lay, lay.shape), op.op, [self._operand(a, lay.shape) for a in op.args]))
        if isinstance(op, o.Reduce) and op.fn in ("max", "min", "sum"):
            return self._reduce(op)
        raise Untranslatable(type(op).__name__)

    def _items(self, it: Any, top: bool) -> list:
        ops = it.ops if isinstance(it, o.Line) else [] if isinstance(it, o.Comment) else [it]
        found: list = []
        for op in ops:
            x = self.item(op, top)
            found.extend(x if isinstance(x, list) else [x])
        return found

    def _cond(self, cond: Any) -> Any:
        if isinstance(cond, o.AnyOf):
            lay = self._layout(cond.src)
            return Any_(self._access(lay, lay.shape), lay.shape)
        if isinstance(cond, o.FlagRef) and cond.name in self.flags:
            return FlagRef(self.flags[cond.name])
        if isinstance(cond, o.Const):
            return cond.value
        if isinstance(cond, o.First) and self.first_ok:
            if self.first_base < 0:
                self.first_base = self._base(("table", "first"), np.dtype(np.uint8))
            return First()
        if isinstance(cond, o.BoolOp):
            return BoolOp(cond.op, [self._cond(v) for v in cond.values])
        raise Untranslatable(f"condition {cond}")

    def _noise(self, op: o.Noise) -> list:
        binding = self.noise.get(op.adder)
        if binding is None:
            raise Untranslatable("noise drawn by NumPy")
        lay = self._layout(op.out)
        shape = binding.shape
        if lay.shape != (binding.instances,) + tuple(shape):
            raise Untranslatable("noise target")
        n = int(np.prod(shape))
        items: list = []
        for b in range(binding.instances):
            row = Layout(lay.base, lay.dtype, lay.offset + b * lay.strides[0], lay.shape[1:], lay.strides[1:])
            target = self._access(row, tuple(shape))
            if binding.kind == "pool":
                slot = len(self.streams)
                self.streams.append((op.adder, b))
                self._pending.append(slot)
                pool = self._base(("pool", op.adder, b), lay.dtype)
                strides = tuple(int(np.prod(shape[d + 1:])) for d in range(len(shape)))  # the window, row-major
                window = Access(pool, lay.dtype, 0, strides, f"(long)b{self.starts_base}[{slot}]")
                items.append(squeezed(Elementwise(tuple(shape), target, "add", [target, window])))
            else:
                if lay.dtype.kind != "f" or not row.contiguous():
                    raise Untranslatable("noise target not contiguous")
                ctr = Access(self._base(("ctr", op.adder, b), np.dtype(np.uint32)), np.dtype(np.uint32), 0, (1,))
                flat = Access(target.base, lay.dtype, row.offset, (1,))
                items.append(PhiloxNoise(ctr, flat, n, float(binding.scale)))
                self.philox = True
        return items

    def _checked(self, stmt: Elementwise) -> Elementwise:
        """NumPy buffers an input overlapping its output through another view; a C loop would not."""
        for a in stmt.args + ([stmt.where] if stmt.where else []):
            if isinstance(a, Access) and a.base == stmt.out.base and (a.offset, a.strides) != (stmt.out.offset, stmt.out.strides):
                if not _disjoint(a, stmt.out, stmt.shape):
                    raise Untranslatable("input overlaps the output")
        kinds = {a.dtype.kind for a in stmt.args if isinstance(a, Access)}
        if kinds - {"f", "b"} or stmt.out.dtype.kind not in "fb":
            raise Untranslatable("types")
        if (stmt.op in _BINARY or stmt.op in _MINMAX or stmt.op in _UNARY) and compute_dtype(stmt).kind != "f":
            raise Untranslatable("arithmetic on booleans")
        return squeezed(stmt)

    def _reduce(self, op: o.Reduce) -> Reduce:
        src, out = self._layout(op.src), self._layout(op.out)
        if src.dtype.kind != "f" or out.dtype != src.dtype:
            raise Untranslatable("reduce operands")
        axes = tuple(a % len(src.shape) for a in op.axes)
        kept = tuple(n for d, n in enumerate(src.shape) if d not in axes)
        if out.shape != kept or out.base == src.base or any(src.shape[a] == 0 for a in axes):
            raise Untranslatable("reduce shape")
        reduce = Reduce(op.fn, self._access(out, out.shape), self._access(src, src.shape), src.shape, axes)
        if op.fn == "sum":
            reduce.order = sum_order(reduce)
        return reduce

    # ---------------------------------------------------------------- blocks
    def block(self, items: list, top: bool) -> list:
        """The items with every translatable run replaced by a kernel call (``o.Statement``s)."""
        new: list = []
        run: list[Item] = []
        count = [0]

        def flush() -> None:
            if not run:
                return
            self.kernels.append(list(run))
            k = len(self.kernels) - 1
            if self._pending:
                new.append(o.Statement(f"_s_k{k}()"))
                self.fillers[f"_s_k{k}"] = list(self._pending)
                self._pending = []
            new.append(o.Statement(f"if (_e := _k{k}()):\n    _fp_errors(_e, {k})"))
            flags = [it for it in run if isinstance(it, Flag)]
            if flags:
                lo, hi = flags[0].slot, flags[-1].slot + 1
                new.append(o.Statement(f"{', '.join(f.name for f in flags)}, = _NZ[{lo}:{hi}].tolist()"))
            self.replaced += count[0]
            run.clear()
            count[0] = 0

        for it in items:
            ops = it.ops if isinstance(it, o.Line) else [it]
            for op in ops:
                if isinstance(op, o.Comment):
                    continue
                pending = len(self._pending)
                try:
                    found = self.item(op, top)
                except Untranslatable:
                    del self._pending[pending:]
                    flush()
                    if isinstance(op, o.Guard):
                        op = o.Guard(op.cond, self.block(op.body, False), self.block(op.orelse, False))
                    self._python(op)
                    new.append(op)
                    continue
                run.extend(found if isinstance(found, list) else [found])
                count[0] += _calls(op)
        flush()
        return new

    def _python(self, op: Any) -> None:
        """Record the bases a statement left to NumPy touches: they stay in memory."""
        if isinstance(op, o.Guard):
            for view in _cond_views(op.cond):
                self.outside.add(self._owner(view.text))
            return
        for view in (*op.reads, *op.writes):
            self.outside.add(self._owner(view.text))

    def candidates(self) -> set[int]:
        return {i for i, key in enumerate(self.bases) if key[0] == "array" and key[1] not in self.outside and key[1] in self.plan.buffers}


def _disjoint(a: Access, b: Access, shape: tuple[int, ...], limit: int = 1 << 18) -> bool:
    """No element read through ``a`` is one written through ``b`` (two views of one buffer, e.g. a cyclic pad's
    margin copied from its interior): a C loop then computes what NumPy's buffered copy does. Decided on the
    element offsets themselves, up to ``limit`` cells (beyond: not known, so not disjoint)."""
    if a.dynamic or b.dynamic or int(np.prod(shape)) > limit:
        return False

    def cells(x: Access) -> np.ndarray:
        grid = np.full(shape, x.offset, np.int64)
        for d, (n, s) in enumerate(zip(shape, x.strides)):
            grid += (np.arange(n, dtype=np.int64) * s).reshape((n,) + (1,) * (len(shape) - d - 1))
        return grid.ravel()

    return not np.intersect1d(cells(a), cells(b)).size


def _calls(op: Any) -> int:
    if isinstance(op, o.Guard):
        return sum(1 for _ in _cond_views(op.cond)) + sum(_calls(x) for it in op.body + op.orelse for x in (it.ops if isinstance(it, o.Line) else [it]) if not isinstance(x, o.Comment))
    return 1


def _cond_views(cond: Any) -> list[o.View]:
    if isinstance(cond, o.AnyOf):
        return [cond.src]
    if isinstance(cond, o.BoolOp):
        return [v for c in cond.values for v in _cond_views(c)]
    return []


@dataclass
class NativePlan:
    """A translated plan whose kernels' library may not be built yet: ``bind`` it to the built library and the
    step's arrays."""

    python_source: str
    c_source: str
    translator: Translator
    literal_values: list[float]

    def bind(self, library: Path, ns: dict[str, Any]) -> NativeStep:
        tr = self.translator
        nz = np.zeros(max(len(tr.flags), 1), np.uint8)
        starts = np.zeros(max(len(tr.streams), 1), np.int64)
        literals = np.array(self.literal_values or [0.0], np.float64)
        tables = {"nz": nz, "starts": starts, "literals": literals, "first": np.zeros(1, np.uint8)}
        owners: list[np.ndarray] = []
        for key in tr.bases:
            if key[0] == "table":
                owners.append(tables[key[1]])
            elif key[0] == "array":
                owners.append(_owning(ns[key[1]]))
            elif key[0] == "pool":
                owners.append(ns[key[1]].pool_windows[1][key[2]])
            else:
                owners.append(ns[key[1]].philox_streams[0][key[2]].ctr)
        for arr, dtype in zip(owners, tr.dtypes):
            assert arr.dtype == dtype and arr.flags.c_contiguous, "a kernel's base array is not what the plan says"
        lib = ctypes.CDLL(str(library))
        if tr.philox:  # the next step's noise on a worker thread, when this process may use two cores
            lib.dfc_prefetch.argtypes = [ctypes.c_int]
            lib.dfc_prefetch(int(native_noise.prefetch()))
        table = (ctypes.c_void_p * len(owners))(*[a.ctypes.data for a in owners])
        fillers = {name: _starts_filler([(slot, ns[tr.streams[slot][0]].pool_windows[0][tr.streams[slot][1]]) for slot in slots], starts) for name, slots in tr.fillers.items()}
        namespace: dict[str, Any] = {"_NZ": nz, "_FIRST": tables["first"], "_fp_errors": _fp_errors, "_native_table": table, "_native_owners": owners, "_native_lib": lib, **fillers}
        for i in range(len(tr.kernels)):
            fn = getattr(lib, f"k{i}")
            fn.restype = ctypes.c_int
            fn.argtypes = [ctypes.c_void_p]
            namespace[f"_k{i}"] = functools.partial(fn, ctypes.addressof(table))  # an int converts fastest
        return NativeStep(self.python_source, self.c_source, len(tr.kernels), tr.replaced, namespace)


def _owning(arr: np.ndarray) -> np.ndarray:
    """The array owning a buffer's memory (a buffer is allocated whole; a constant may be a view of one)."""
    while isinstance(arr.base, np.ndarray):
        arr = arr.base
    return arr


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


def translate_plan(plan: Plan, noise: dict[str, NoiseBinding], title: str, keep: Optional[set[str]] = None) -> NativePlan:
    """The kernels of a plan and the Python step calling them (no array and no compiler needed). ``noise``: how
    the runtime adds each noise request (``noise_bindings``); ``keep``: the names read from outside the step
    (every output location and state), which stay in memory."""
    tr = Translator(plan, noise, keep or set())
    # a step's phases are one sequence, so a run of operations (and a kernel) may span them
    step = [it for phase in ("flags", "flow", "updates", "fields") for it in plan.phase(phase)]
    tr.first_ok = True
    merged = tr.block(step, True)
    tr.first_ok = False
    if tr.first_base >= 0:  # the kernels test `first`: the step writes it where they read it
        merged.insert(0, o.Statement("_FIRST[0] = first"))
    merged.insert(0, o.Comment("phases 1 to 4 as one sequence: kernels (a run may span phases) and NumPy calls"))
    translated = {"outputs": tr.block(plan.outputs, True), "flags": [], "flow": merged, "updates": [], "fields": []}
    renderer = CRenderer(tr.kernels, tr.dtypes, tr.nz_base, tr.starts_base, tr.literal_base, tr.candidates(), tr.philox, tr.first_base)
    c_source = renderer.c_source(title)
    names = [f"_k{i}" for i in range(len(tr.kernels))] + ["_NZ", "_fp_errors"] + (["_FIRST"] if tr.first_base >= 0 else []) + sorted(tr.fillers)
    native = _with_phases(plan, translated)
    return NativePlan(render(native, names), c_source, tr, renderer.literal_values)


def _with_phases(plan: Plan, phases: dict[str, list]) -> Plan:
    from dataclasses import replace

    return replace(plan, **phases)


def noise_bindings(plan: Plan, ns: dict[str, Any]) -> dict[str, NoiseBinding]:
    """How the runtime's adders (``ns``) add each noise request: pool windows, philox streams or NumPy."""
    found = {}
    for request in plan.noise:
        adder = ns.get(request.name)
        if hasattr(adder, "pool_windows"):
            streams, _, shape = adder.pool_windows
            found[request.name] = NoiseBinding("pool", len(streams), tuple(shape))
        elif hasattr(adder, "philox_streams"):
            streams, shape, scale = adder.philox_streams
            found[request.name] = NoiseBinding("philox", len(streams), tuple(shape), float(scale))
    return found
