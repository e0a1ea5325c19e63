"""Slot fusion: a coupling step writing straight into its consumer's input sum.

The lowering computes each coupling step into its own output buffer and then adds that buffer into the sum of
the slot it feeds (``Add(S, X)``, the unit right after it). When the step's output is a coupling step's
(``internal``: nothing but its consumers reads it) and nothing else names it, ``fuse_slots`` makes the step add
into ``S`` itself: no buffer, no pass to copy it. How the step accumulates is its operation's own: a
``Convolve`` adds each term into the sum in turn (``accumulate``), a ``Copy`` becomes an add, a negation a
subtraction, anything else computes into a temporary that is then added (what ``out += f(x)`` is in NumPy).
"""

from __future__ import annotations

from dataclasses import fields, is_dataclass, replace
from typing import Optional

from dfc.ir.ops import Add, Buffer, Convolve, Copy, Fill, Guard, Line, Op, Role, Ufunc, View, walk
from dfc.ir.passes.core import NameIndex, drop_unnamed, names, units
from dfc.ir.plan import PHASES, Plan
from dfc.ir.views import Resolver


def rename(item: object, old: str, new: str) -> object:
    """The item with every view of buffer ``old`` made a view of ``new`` (the same index steps)."""
    if isinstance(item, View):
        return View(new + item.text[len(old):]) if item.name == old else item
    if isinstance(item, (list, tuple)):
        return type(item)(rename(v, old, new) for v in item)
    if is_dataclass(item) and not isinstance(item, type):
        changes = {f.name: rename(getattr(item, f.name), old, new) for f in fields(item) if f.init}
        return replace(item, **changes)
    return item


def _accumulating(body: list, x: str, s: View, tmp: View) -> list:
    """The items of ``body`` (which write x) made to add their result into s instead."""
    writers = [op for op in walk(body) if x in {v.name for v in op.writes}]
    readers = [op for op in walk(body) if x in {v.name for v in op.reads}]
    last = body[-1] if body else None
    if len(writers) == 1 and not readers and last is writers[0] and last.out.text == x:
        if isinstance(last, Convolve) and not last.accumulate:
            return body[:-1] + [replace(last, out=s, accumulate=True)]
        if isinstance(last, Copy) and last.where is None:
            return body[:-1] + [Add(s, last.src)]
        if isinstance(last, Ufunc) and last.op == "negative":
            return body[:-1] + [Ufunc("subtract", (s, last.args[0]), s)]
        if isinstance(last, Op):
            return body[:-1] + [Line([replace(last, out=tmp), Add(s, tmp)])]
    return [*rename(body, x, tmp.text), Add(s, tmp)]


def _contribution(item: object) -> Optional[tuple[View, str]]:
    """(S, x) when the item is the unit S += x of a whole buffer x."""
    if isinstance(item, Guard) and len(item.body) == 1 and not item.orelse:
        op = item.body[0]
        if isinstance(op, Ufunc) and op.accumulates and isinstance(op.args[1], View) and op.args[1].text == op.args[1].name:
            return op.out, op.args[1].text
    return None


def fuse_slots(plan: Plan) -> Plan:
    """Every coupling step whose only use is the add into its consumer's input sum, right after it, computes into
    that sum directly (its guard keeps the step's zero flag; nothing to zero when it is skipped)."""
    phases = {name: list(plan.phase(name)) for name in PHASES}
    buffers = dict(plan.buffers)
    resolver = Resolver(plan)
    index = NameIndex(plan)
    gone: set[str] = set()
    for name in PHASES:
        items = phases[name]
        found_units = units(items)
        drop: set[int] = set()
        for (c, i), (c2, j) in zip(found_units, found_units[1:]):
            found = _contribution(items[j])
            g = items[i]
            if found is None or i in drop or (c2 is not None and c2 != i + 1) or (c2 is None and j != i + 1):
                continue
            s, x = found
            xb, sl = plan.buffers.get(x), resolver.maybe(s)
            if xb is None or not xb.internal or sl is None or plan.buffers[sl.base].role is not Role.INPUT or s.text != s.name or xb.shape != sl.shape:
                continue
            if g.orelse != [Fill(View(x), 0.0)] or x not in names(g.body):
                continue
            if not index.only_in(x, name, (i, j)):
                continue
            tmp = View(f"fz_{x}")
            body = _accumulating(list(g.body), x, s, tmp)
            if tmp.text in names(body):
                buffers[tmp.text] = Buffer(xb.shape, Role.SCRATCH, "", False)
            items[i] = Guard(g.cond, body, [])
            drop |= {j} | ({c2} if c2 is not None else set())
            gone.add(x)
        phases[name] = [it for k, it in enumerate(items) if k not in drop]
    if not gone:
        return plan
    out = replace(plan, **phases)
    return replace(out, buffers=drop_unnamed(out, buffers, gone))


__all__ = ["fuse_slots", "rename"]
