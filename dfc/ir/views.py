"""Views as a backend sees them: a base array, an offset and strides in elements (``Layout``), derived from a
view's text without any array (``resolve``).

A view's text is a name followed by index and reshape steps, the only ones the lowering writes:
``[:, 1]``, ``[:, 3:103]``, ``[:, None, :]``, ``[..., None]``, ``.reshape(1, 4, 1)``, ``.T``,
``.transpose((0, 2, 1))``. The name is a buffer (row-major, its shape with the batch axis), a layout view, a
bind view, an alias or a constant (a convolution's ``Strided`` window included); ``resolve`` follows it to the
array that owns the memory. Two views alias exactly when they resolve to the same base.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any, Optional

import numpy as np

from dfc.ir.ops import View
from dfc.ir.plan import Plan


class Unresolvable(Exception):
    """A view whose layout is not known before the arrays exist (a local of the step, a complex constant)."""


@dataclass(frozen=True)
class Layout:
    base: str  # the buffer or constant owning the memory
    dtype: np.dtype
    offset: int
    shape: tuple[int, ...]
    strides: tuple[int, ...]  # in elements

    def broadcast(self, shape: tuple[int, ...]) -> tuple[int, ...]:
        """Strides over ``shape`` (NumPy's broadcasting: 0 along the axes it repeats)."""
        if len(shape) < len(self.shape):
            raise Unresolvable("does not broadcast")
        lead = len(shape) - len(self.shape)
        out = [0] * lead
        for n, have, s in zip(shape[lead:], self.shape, self.strides):
            if have == n:
                out.append(s)
            elif have == 1:
                out.append(0)
            else:
                raise Unresolvable("shapes do not broadcast")
        return tuple(out)

    def contiguous(self) -> bool:
        expect = 1
        for n, s in zip(reversed(self.shape), reversed(self.strides)):
            if n != 1 and s != expect:
                return False
            expect *= n
        return True


def _row_major(shape: tuple[int, ...]) -> tuple[int, ...]:
    strides, step = [], 1
    for n in reversed(shape):
        strides.append(step)
        step *= n
    return tuple(reversed(strides))


_STEP = re.compile(r"\[([^\]]*)\]|\.reshape\(([^)]*)\)|\.T\b|\.transpose\(\(([^)]*)\)\)")


class Resolver:
    """Layouts of a plan's views (memoised by text)."""

    def __init__(self, plan: Plan):
        self.plan = plan
        self.bind = {name: view for name, view in plan.bind_views}
        self._memo: dict[str, Layout] = {}

    def name(self, name: str) -> Layout:
        plan = self.plan
        name = plan.resolve(name)
        if name in plan.buffers:
            b = plan.buffers[name]
            return Layout(name, np.dtype(np.bool_) if b.boolean else plan.dtype, 0, b.shape, _row_major(b.shape))
        if name in plan.views:
            base, index = plan.views[name]
            return self.view(View(base + index))
        if name in self.bind:
            return self.view(self.bind[name])
        if name in plan.constants:
            return self._constant(name, plan.constants[name])
        raise Unresolvable(f"`{name}` is not an array of the plan")

    def _constant(self, name: str, value: Any) -> Layout:
        if isinstance(value, np.ndarray):
            if value.dtype.kind not in "fbu":
                raise Unresolvable("a complex constant")
            dtype = self.plan.dtype if value.dtype.kind == "f" else value.dtype
            return Layout(name, dtype, 0, value.shape, _row_major(value.shape))
        if hasattr(value, "inner_strides"):  # a convolution's strided window on a buffer
            base = self.view(View(value.base))
            offset = base.offset + sum(i * s for i, s in zip(value.start, base.strides[1:]))
            return Layout(base.base, base.dtype, offset, value.shape, (base.strides[0],) + tuple(value.inner_strides))
        raise Unresolvable(f"constant `{name}`")

    def view(self, view: View) -> Layout:
        text = view.text
        if text not in self._memo:
            self._memo[text] = self._parse(text)
        return self._memo[text]

    def _parse(self, text: str) -> Layout:
        name = View(text).name
        lay = self.name(name)
        for kind, arg in _steps(text[len(name):]):
            if kind == "index":
                lay = _index(lay, arg)
            elif kind == "reshape":
                lay = _reshape(lay, arg)
            elif kind == "transpose":
                lay = Layout(lay.base, lay.dtype, lay.offset, tuple(lay.shape[p] for p in arg), tuple(lay.strides[p] for p in arg))
            else:  # .T
                lay = Layout(lay.base, lay.dtype, lay.offset, lay.shape[::-1], lay.strides[::-1])
        return lay

    def maybe(self, view: View) -> Optional[Layout]:
        try:
            return self.view(view)
        except Unresolvable:
            return None


def _steps(text: str) -> list[tuple[str, Any]]:
    """The steps of a view's text after its name: ("index", text), ("reshape", shape), ("transpose", perm), ("T", None)."""
    found: list[tuple[str, Any]] = []
    pos = 0
    while pos < len(text):
        m = _STEP.match(text, pos)
        if m is None:
            raise Unresolvable(f"view steps `{text}`")
        pos = m.end()
        if m.group(1) is not None:
            found.append(("index", m.group(1)))
        elif m.group(2) is not None:
            found.append(("reshape", tuple(int(x) for x in m.group(2).split(",") if x.strip())))
        elif m.group(3) is not None:
            found.append(("transpose", tuple(int(x) for x in m.group(3).split(",") if x.strip())))
        else:
            found.append(("T", None))
    return found


def _key(index: str) -> tuple:
    """The NumPy index of an index text (``:, 1:3, None, ...``)."""
    key: list = []
    for x in (x.strip() for x in index.split(",")):
        if x == "None":
            key.append(None)
        elif x == "...":
            key.append(Ellipsis)
        elif ":" in x:
            key.append(slice(*(int(p) if p.strip() else None for p in (x.split(":") + [""])[:3])))
        else:
            key.append(int(x))
    return tuple(key)


def numpy_view(arr: np.ndarray, steps: str) -> np.ndarray:
    """The view ``steps`` (a view's text after its name) of an array, as NumPy makes it (no eval)."""
    for kind, arg in _steps(steps):
        if kind == "index":
            arr = arr[_key(arg)]
        elif kind == "reshape":
            arr = arr.reshape(arg)
        else:
            arr = arr.transpose(arg) if kind == "transpose" else arr.T
    return arr


def _index(lay: Layout, index: str) -> Layout:
    items = [x.strip() for x in index.split(",")]
    if "..." in items:
        i = items.index("...")
        used = sum(1 for x in items if x not in ("None", "..."))
        items[i : i + 1] = [":"] * (len(lay.shape) - used)
    shape, strides, offset, axis = [], [], lay.offset, 0
    for x in items:
        if x == "None":
            shape.append(1)
            strides.append(0)
            continue
        n, s = lay.shape[axis], lay.strides[axis]
        axis += 1
        if ":" in x:
            parts = (x.split(":") + [""])[:3]
            start, stop, step = (int(p) if p.strip() else None for p in parts)
            r = range(n)[slice(start, stop, step)]
            offset += (r.start if len(r) else 0) * s
            shape.append(len(r))
            strides.append(s * r.step)
        else:
            i = int(x)
            offset += (i + n if i < 0 else i) * s
    shape += lay.shape[axis:]
    strides += lay.strides[axis:]
    return Layout(lay.base, lay.dtype, offset, tuple(shape), tuple(strides))


def _reshape(lay: Layout, shape: tuple[int, ...]) -> Layout:
    """NumPy's reshape without a copy (grouping runs of axes that are contiguous among themselves)."""
    if int(np.prod(shape)) != int(np.prod(lay.shape)):
        raise Unresolvable("reshape to another size")
    old = [(n, s) for n, s in zip(lay.shape, lay.strides) if n != 1]
    new = [(k, n) for k, n in enumerate(shape) if n != 1]
    strides = [0] * len(shape)
    oi = ni = 0
    while ni < len(new) and oi < len(old):
        np_, op_ = new[ni][1], old[oi][0]
        nj, oj = ni + 1, oi + 1
        while np_ != op_:
            if np_ < op_:
                np_ *= new[nj][1]
                nj += 1
            else:
                op_ *= old[oj][0]
                oj += 1
        if any(old[k][1] != old[k + 1][1] * old[k + 1][0] for k in range(oi, oj - 1)):
            raise Unresolvable("a reshape that copies")
        step = old[oj - 1][1]
        for k in range(nj - 1, ni - 1, -1):
            strides[new[k][0]] = step
            step *= new[k][1]
        ni, oi = nj, oj
    return Layout(lay.base, lay.dtype, lay.offset, tuple(shape), tuple(strides))
