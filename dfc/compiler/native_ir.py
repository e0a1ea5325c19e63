"""The native kernels' intermediate form: what native.py makes of a plan's operations, and native_c.py writes as C.

An ``Access`` is an array as C sees it (a base pointer, an offset and strides in elements over the iteration
shape of its statement); a statement is an ``Elementwise`` ufunc/copy/fill, a ``Reduce`` (max or min over axes),
a ``Flag`` (``nz = x.any()``), a ``PhiloxNoise`` (fresh noise added into a field) or an ``If`` whose condition is built
from ``Any_``, ``FlagRef``, ``First``, ``BoolOp`` and ``Not``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional, Union

import numpy as np

_BINARY = {"add": "+", "subtract": "-", "multiply": "*", "divide": "/"}
_COMPARE = {"greater": ">", "less": "<", "greater_equal": ">=", "less_equal": "<=", "equal": "==", "not_equal": "!="}
_MINMAX = {"maximum": "max", "minimum": "min"}
_UNARY = {"abs", "negative"}
_CTYPE = {np.dtype(np.float32): "float", np.dtype(np.float64): "double", np.dtype(np.bool_): "unsigned char", np.dtype(np.uint8): "unsigned char", np.dtype(np.uint32): "unsigned int"}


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


def squeezed(st: Elementwise) -> Elementwise:
    """The statement over its cells without the axes of length 1 (a batch of one, a field's leading axis),
    so that statements over the same cells have one shape and may share a loop."""
    keep = [d for d, n in enumerate(st.shape) if n != 1]
    if len(keep) == len(st.shape):
        return st

    def drop(a: Any) -> Any:
        if not isinstance(a, Access):
            return a
        return Access(a.base, a.dtype, a.offset, tuple(a.strides[d] for d in keep), a.dynamic)

    return Elementwise(tuple(st.shape[d] for d in keep), drop(st.out), st.op, [drop(a) for a in st.args], drop(st.where))


@dataclass
class Reduce:
    kind: str  # max | min | sum
    out: Access  # over the kept axes
    src: Access  # over the source's shape
    src_shape: tuple[int, ...]
    axes: tuple[int, ...]
    order: str = ""  # sum: "pairwise" | "sequential" (sum_order)


def sum_order(r: Reduce) -> str:
    """The order in which ``np.add.reduce`` sums each output cell, mirrored by the kernel bit for bit.

    NumPy starts from the identity (0) and its iterator puts the axis of smallest source stride innermost. When
    the reduced axes merge into one contiguous run (stride 1), every cell is ``0 + pairwise(run)`` (NumPy's
    pairwise summation: blocks of at most 128 summed with 8 accumulators, halved at multiples of 8 above that);
    when a kept axis is the contiguous one and the reduced axes merge into one, every cell is summed along it in
    order, ``((0 + x0) + x1) + ...``. Any other layout is left to NumPy."""
    kept = [d for d in range(len(r.src_shape)) if d not in r.axes]
    rdims, (rs,) = _collapse(tuple(r.src_shape[d] for d in r.axes), [tuple(r.src.strides[d] for d in r.axes)])
    ks = [r.src.strides[d] for d, n in zip(kept, (r.src_shape[d] for d in kept)) if n != 1]
    if len(rdims) <= 1 and (not rdims or rs[0] == 1):
        return "pairwise"
    if len(rdims) == 1 and 1 in ks and rs[0] != 0:
        return "sequential"
    raise Untranslatable("a sum over this layout (NumPy's order is not known)")


@dataclass
class PhiloxNoise:
    """dst += scale * xi over n contiguous cells, xi this step's normals of one counter-based stream, whose
    counter ``ctr`` (key, step) the kernel advances (dfc/semantics/philox.py: dfc_noise_f, dfc_noise_d)."""

    ctr: Access
    dst: Access
    n: int
    scale: float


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


Cond = Union[Any_, "FlagRef", "First", "BoolOp", "Not", bool]


@dataclass
class FlagRef:
    slot: int


@dataclass
class First:
    """The step is the first after a reset (a byte the step writes before its kernels run)."""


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


Item = Union[Elementwise, Reduce, Flag, If, PhiloxNoise]


def compute_dtype(stmt: Elementwise) -> np.dtype:
    """The type NumPy computes a statement in: its float arrays' (a literal takes the array's type, as NumPy's
    weak scalars do), bool for comparisons of booleans, else the output's."""
    arrays = [a.dtype for a in stmt.args if isinstance(a, Access)]
    floats = [d for d in arrays if d.kind == "f"]
    if floats:
        return np.result_type(*floats)
    if arrays:
        return np.dtype(np.bool_)
    return stmt.out.dtype if stmt.out.dtype.kind == "f" else np.dtype(np.float64)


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
