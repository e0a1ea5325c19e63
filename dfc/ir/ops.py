"""The step IR: typed buffers with roles, views on them, and the operations of one step.

A ``Plan`` (plan.py) holds the buffers and, per phase, a list of items in order. An item is an operation,
a ``Line`` (operations a NumPy rendering writes on one line), a ``Comment``, or a ``Guard`` (a block run only
when its condition holds: a zero flag, ``first``). Every operation declares what it ``reads`` and ``writes``
(``accumulates``: it adds into its output, ``out += value``), as Nengo's operators declare reads/sets/incs.

Operands are ``View`` objects (a buffer or a view of one: ``U_g0[:, 1]``, ``bp_100_15_7[:, 7:107]``), float
literals, or, for the few statements only NumPy runs (the FFT), an opaque ``Expr``. A view's structure (base
buffer, offset, strides) is derived symbolically from its index text by ``views.resolve`` against the plan's
buffers: no array is needed to know what two views share.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import Optional, Union


class Role(str, Enum):
    """What a buffer holds (a ``str`` enum: ``Role.STATE == "state"``)."""

    STATE = "state"  # persists from step to step (checkpointed): u, v, W
    PORT = "port"  # written from outside between steps (a top-level input port)
    OUTPUT = "output"  # an element's output, read by probes and couplings
    INPUT = "input"  # an input sum (S of a field, a slot's sum)
    SCRATCH = "scratch"  # temporaries of one step
    CONSTANT = "constant"  # set once (a gauss input)


@dataclass
class Buffer:
    """A (B, *shape) array of the step (``shape`` includes the batch axis)."""

    shape: tuple[int, ...]
    role: Role
    description: str = ""
    zeroed: bool = True
    boolean: bool = False
    internal: bool = False  # a coupling step's output: only its consumers read it (a pass may forward it)


@dataclass(frozen=True)
class View:
    """A buffer, a view of it or a constant, as the NumPy source names it (``text``)."""

    text: str

    def __str__(self) -> str:
        return self.text

    @property
    def name(self) -> str:
        """The name the view starts from (a buffer, a layout view, a bind view or a constant)."""
        for i, ch in enumerate(self.text):
            if not (ch.isalnum() or ch == "_"):
                return self.text[:i]
        return self.text

    def __getitem__(self, index: str) -> "View":
        return View(f"{self.text}[{index}]")

    def suffix(self, text: str) -> "View":
        return View(self.text + text) if text else self


@dataclass(frozen=True)
class Expr:
    """A NumPy expression no other backend runs (e.g. an inverse FFT), with the views it reads."""

    text: str
    reads: tuple[View, ...] = ()

    def __str__(self) -> str:
        return self.text


Operand = Union[View, float, Expr]


def lit(x: float) -> str:
    """A float literal that reads back to the same double."""
    return repr(float(x))


def text(a: Operand) -> str:
    return lit(a) if isinstance(a, (int, float)) else str(a)


def is_lit(a: Operand, value: float) -> bool:
    """``a`` is the literal ``value`` as written (``-0.0`` is not ``0.0``)."""
    return isinstance(a, float) and lit(a) == lit(value)


def bcast(nd: int) -> str:
    """Index turning a (B,) array into (B, 1, ..., 1) with nd trailing axes."""
    return "" if nd == 0 else "[:, " + ", ".join(["None"] * nd) + "]"


# ---------------------------------------------------------------------------------------------- operations
class Op:
    """An operation: ``reads`` its operands, ``writes`` its output (``accumulates`` when it adds into it)."""

    out: View

    @property
    def reads(self) -> tuple[View, ...]:
        return ()

    @property
    def writes(self) -> tuple[View, ...]:
        return (self.out,)

    @property
    def accumulates(self) -> bool:
        return False


def _views(*operands: object) -> tuple[View, ...]:
    found: list[View] = []
    for a in operands:
        if isinstance(a, View):
            found.append(a)
        elif isinstance(a, Expr):
            found.extend(a.reads)
    return tuple(found)


@dataclass
class Ufunc(Op):
    """out = op(*args), element-wise with NumPy's broadcasting (add, multiply, greater, tanh, ...)."""

    op: str
    args: tuple[Operand, ...]
    out: View

    @property
    def reads(self) -> tuple[View, ...]:
        return _views(*self.args)

    @property
    def accumulates(self) -> bool:
        """out += value (the value being the other argument)."""
        return self.op == "add" and len(self.args) == 2 and self.args[0] == self.out


def Add(out: View, value: Operand) -> Ufunc:
    """out += value."""
    return Ufunc("add", (out, value), out)


@dataclass
class Copy(Op):
    """out = src (where ``where``), broadcasting src."""

    out: View
    src: Operand
    where: Optional[View] = None

    @property
    def reads(self) -> tuple[View, ...]:
        return _views(self.src, self.where)


@dataclass
class Fill(Op):
    """Every cell of out = value."""

    out: View
    value: float


@dataclass
class Reduce(Op):
    """out = reduction (add, mean, maximum, minimum) of src over ``axes``."""

    fn: str
    src: View
    axes: tuple[int, ...]
    out: View

    @property
    def reads(self) -> tuple[View, ...]:
        return (self.src,)


@dataclass
class MatMul(Op):
    """out = a @ b (NumPy's matmul: batched over leading axes)."""

    a: View
    b: View
    out: View

    @property
    def reads(self) -> tuple[View, ...]:
        return (self.a, self.b)


@dataclass
class Einsum(Op):
    spec: str
    operands: tuple[View, ...]
    out: View

    @property
    def reads(self) -> tuple[View, ...]:
        return self.operands


@dataclass
class RowMatMul(Op):
    """out[:, k] = W[:, k] . x for the rows k below ``bound`` (a Hebbian readout), 0 for the others."""

    W: View
    x: View
    out: View
    bound: View

    @property
    def reads(self) -> tuple[View, ...]:
        return (self.W, self.x, self.bound)


@dataclass
class RaiseRowBound(Op):
    """bound = max(bound, 1 + the last row of ``changed`` that is not zero) (mask, any_row: scratch)."""

    out: View  # the bound
    changed: View
    mask: View
    any_row: View

    @property
    def reads(self) -> tuple[View, ...]:
        return (self.out, self.changed)

    @property
    def writes(self) -> tuple[View, ...]:
        return (self.out, self.mask, self.any_row)


@dataclass
class Noise(Op):
    """out += scale * xi, xi this step's numbers of the stream(s) of request ``adder`` (plan.noise)."""

    adder: str
    out: View

    @property
    def reads(self) -> tuple[View, ...]:
        return (self.out,)

    @property
    def accumulates(self) -> bool:
        return True


@dataclass(eq=False)
class Convolve(Op):
    """out (+)= k * src, k the sum of ``terms`` (dfc.semantics.kernels.Term) over ``shape`` with ``border``: the
    lowering's form of a convolution, before a method is chosen. The passes fold a following gain into its
    terms, fuse it into its consumer's sum and share a term between uses of one source (``shareable``: a whole
    output that phase 2 does not change); ``expand_convolutions`` replaces it by its method's operations
    (dfc/ir/convolution.py), whose constants and scratch buffers take ``name`` as prefix. ``where``, ``label``:
    the element and kernels, for the convolution choices the plan lists."""

    out: View
    src: View
    terms: tuple
    shape: tuple[int, ...]
    border: str
    accumulate: bool
    name: str
    where: str = ""
    label: str = ""
    shareable: bool = False
    per_term: bool = True  # a backend offering taps may give each term its own method (False: one for all)

    @property
    def reads(self) -> tuple[View, ...]:
        return (self.src, self.out) if self.accumulate else (self.src,)

    @property
    def accumulates(self) -> bool:
        return self.accumulate

    def _key(self) -> tuple:
        terms = tuple((t.amplitude, tuple(t.lows), tuple(a.tobytes() for a in t.taps), None if t.dense is None else t.dense.tobytes()) for t in self.terms)
        return (self.out, self.src, terms, self.shape, self.border, self.accumulate, self.name, self.where, self.label, self.shareable, self.per_term)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Convolve) and self._key() == other._key()

    __hash__ = None  # type: ignore[assignment]


@dataclass
class Statement(Op):
    """A statement only NumPy runs (an FFT, a pad), as NumPy source, with what it reads and writes."""

    source: str
    read: tuple[View, ...] = ()
    written: tuple[View, ...] = ()

    @property
    def reads(self) -> tuple[View, ...]:
        return self.read

    @property
    def writes(self) -> tuple[View, ...]:
        return self.written


@dataclass
class SetFlag(Op):
    """flag = any cell of src is not zero (a zero flag, read by the guards after it)."""

    flag: str
    src: View

    @property
    def reads(self) -> tuple[View, ...]:
        return (self.src,)

    @property
    def writes(self) -> tuple[View, ...]:
        return ()


# ---------------------------------------------------------------------------------------------- conditions
@dataclass(frozen=True)
class AnyOf:
    """Some cell of the view is not zero."""

    src: View


@dataclass(frozen=True)
class FlagRef:
    name: str


@dataclass(frozen=True)
class Const:
    value: bool


@dataclass(frozen=True)
class First:
    """The step is the first after a reset."""


@dataclass(frozen=True)
class BoolOp:
    """and/or of conditions; ``wrap_each``/``wrap`` say where the NumPy text puts parentheses."""

    op: str
    values: tuple
    wrap_each: bool = True
    wrap: bool = False


Cond = Union[AnyOf, FlagRef, Const, First, BoolOp]
TRUE = Const(True)
"""The condition of a guard whose input may be anything (its block always runs)."""
FALSE = Const(False)
"""The condition of a guard whose input is known to be exactly zero (its ``orelse`` runs)."""


def any_of(conds: list[Optional[Cond]], op: str = "or") -> Optional[Cond]:
    """None (always) when one is always true; else their disjunction (``FALSE`` when there are none)."""
    if any(c is None for c in conds):
        return None
    return BoolOp(op, tuple(conds)) if conds else FALSE


# ---------------------------------------------------------------------------------------------- structure
@dataclass
class Line:
    """Operations in order that the NumPy source writes on one line (``; ``), with a trailing comment."""

    ops: list[Op]
    comment: str = ""


@dataclass
class Comment:
    text: str


@dataclass
class Guard:
    """``body`` when ``cond`` holds, else ``orelse``."""

    cond: Cond
    body: list = field(default_factory=list)
    orelse: list = field(default_factory=list)


@dataclass
class Starts:
    """The start of a stack's input sums (S = h, then each field's noise) in two equivalent forms: ``joined``, one
    statement over the whole stack, or ``split``, field by field (each field's start and noise one pass of a fused
    loop). A backend's pass picks one (passes/core.py); ``joined_constants`` are the constants only ``joined`` reads."""

    joined: list
    split: list
    joined_constants: tuple[str, ...] = ()


Item = Union[Op, Line, Comment, Guard, Starts]


def walk(items: list) -> list[Op]:
    """Every operation of a list of items, in order (guarded ones included)."""
    ops: list[Op] = []
    for it in items:
        if isinstance(it, Line):
            ops.extend(it.ops)
        elif isinstance(it, Guard):
            ops.extend(walk(it.body) + walk(it.orelse))
        elif isinstance(it, Starts):
            ops.extend(walk(it.joined))
        elif isinstance(it, Op):
            ops.append(it)
    return ops
