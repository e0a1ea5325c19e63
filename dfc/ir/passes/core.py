"""Rewrites Plan -> Plan that a backend chooses (``Backend.passes``, dfc/compiler/backend.py).

The lowering emits every guard it can state: each piece of work on an input that may be exactly zero sits in a
``Guard`` on that input's zero flag, ``TRUE`` when nothing is known and ``FALSE`` when the input is known to be
exactly zero when the plan is built (an unconnected slot, a gauss input of amplitude 0). The passes:

* ``fold_known_flags``: guards whose condition is known (``TRUE``, ``FALSE``, and/or of them) are replaced by the
  block that runs; constants inside an and/or are dropped (zero flags: what the plan knows needs no test);
* ``drop_unused_flags``: a ``SetFlag`` that no guard reads is dropped (its ``any()`` is a pass over the output);
* ``drop_unused_buffers``: scratch buffers and constants nothing names any more are dropped (what the folded
  guards' skipped work would have used; in no backend's list yet: it changes the golden NumPy source);
* ``join_starts``: a stack's input sums start in one statement over the stack (S = h), then each field's noise:
  the fewest calls, what a backend paying per call wants (NumPy);
* ``split_starts``: the same work field by field, each field's start followed by its noise, so that a backend
  fusing consecutive element-wise operations over the same cells runs each as one loop (the C kernels).

Both forms of a start are emitted by the lowering as a ``Starts`` item and compute the same values in the same
order per cell. No pass changes what a step computes: skipping a guard's test, or a flag nobody reads, never
changes a value (tests/ir/test_passes.py holds each on small plans, tests/compiler/test_golden.py end to end).
"""

from __future__ import annotations

import re
from dataclasses import fields, is_dataclass, replace
from typing import Callable, Optional

from dfc.ir.convolution import Strided
from dfc.ir.ops import FALSE, TRUE, BoolOp, Comment, Cond, Const, Expr, FlagRef, Guard, Line, Role, SetFlag, Starts, View
from dfc.ir.plan import PHASES, Plan

Pass = Callable[[Plan], Plan]


def map_items(items: list, fn: Callable[[object], list]) -> list:
    """Items with ``fn(item)`` (a list of items) in place of each item, into guarded blocks too."""
    out: list = []
    for it in items:
        if isinstance(it, Guard):
            out.append(Guard(it.cond, map_items(it.body, fn), map_items(it.orelse, fn)))
        else:
            out.extend(fn(it))
    return out


def _map_phases(plan: Plan, fn: Callable[[list], list], **changes) -> Plan:
    return replace(plan, **{name: fn(plan.phase(name)) for name in PHASES}, **changes)


# ---------------------------------------------------------------------------------------------- zero flags
def simplify(cond: Cond) -> Cond:
    """A condition with its known parts folded: ``TRUE``/``FALSE`` when it is known, else without constants."""
    if not isinstance(cond, BoolOp):
        return cond
    values = [simplify(v) for v in cond.values]
    absorbing, neutral = (TRUE, FALSE) if cond.op == "or" else (FALSE, TRUE)
    if absorbing in values:
        return absorbing
    kept = [v for v in values if v != neutral]
    if not kept:
        return neutral
    if len(kept) == len(values) and all(a is b for a, b in zip(kept, cond.values)):
        return cond  # nothing known: the condition as the lowering wrote it
    # a rewritten and/or is parenthesised as a whole: it may stand where the parent wrote its children bare
    result = kept[0] if len(kept) == 1 else replace(cond, values=tuple(kept))
    return replace(result, wrap=True) if isinstance(result, BoolOp) else result


def _fold(items: list) -> list:
    out: list = []
    for it in items:
        if isinstance(it, Guard):
            cond = simplify(it.cond)
            if isinstance(cond, Const):
                out.extend(_fold(it.body if cond.value else it.orelse))
            else:
                out.append(Guard(cond, _fold(it.body), _fold(it.orelse)))
        elif isinstance(it, Starts):
            out.append(replace(it, joined=_fold(it.joined), split=_fold(it.split)))
        else:
            out.append(it)
    return out


def fold_known_flags(plan: Plan) -> Plan:
    """Every guard whose condition the plan knows replaced by the block that runs (``TRUE``: its body;
    ``FALSE``: its ``orelse``); and/or conditions without their known parts."""
    return _map_phases(plan, _fold)


def _flags_read(cond: Optional[Cond], found: set[str]) -> None:
    if isinstance(cond, FlagRef):
        found.add(cond.name)
    elif isinstance(cond, BoolOp):
        for v in cond.values:
            _flags_read(v, found)


def _guards(items: list) -> list[Guard]:
    found: list[Guard] = []
    for it in items:
        if isinstance(it, Guard):
            found.extend([it, *_guards(it.body), *_guards(it.orelse)])
        elif isinstance(it, Starts):
            found.extend(_guards(it.joined) + _guards(it.split))
    return found


def drop_unused_flags(plan: Plan) -> Plan:
    """Every ``SetFlag`` whose flag no guard of the plan reads removed (a ``Line`` left empty with it)."""
    read: set[str] = set()
    for name in PHASES:
        for g in _guards(plan.phase(name)):
            _flags_read(g.cond, read)

    def keep(it: object) -> list:
        if isinstance(it, SetFlag):
            return [it] if it.flag in read else []
        if isinstance(it, Line):
            ops = [op for op in it.ops if not isinstance(op, SetFlag) or op.flag in read]
            return [] if not ops else [it] if len(ops) == len(it.ops) else [Line(ops, it.comment)]
        return [it]

    return _map_phases(plan, lambda items: map_items(items, keep))


# ---------------------------------------------------------------------------------------------- dead buffers
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def _names_in(value: object, found: set[str]) -> None:
    """Every identifier in an item, operation, condition or operand (its views' and statements' text), whatever
    the class: an operation added to ops.py is covered without a rule of its own."""
    if isinstance(value, str):
        found.update(_NAME.findall(value))
    elif isinstance(value, (View, Expr)):
        found.update(_NAME.findall(value.text))
        if isinstance(value, Expr):
            _names_in(value.reads, found)
    elif isinstance(value, (list, tuple)):
        for v in value:
            _names_in(v, found)
    elif is_dataclass(value) and not isinstance(value, type):
        for f in fields(value):
            _names_in(getattr(value, f.name), found)


# ---------------------------------------------------------------------------------------------- units and names
def names(value: object) -> set[str]:
    """Every identifier an item (or list of items) names."""
    found: set[str] = set()
    _names_in(value, found)
    return found


class NameIndex:
    """Which items of a plan name each identifier, computed once (a pass asking "does anything else name x?" for
    every candidate would walk the whole plan each time)."""

    def __init__(self, plan: Plan):
        # a name an item uses through an alias, a bind view or a layout view uses what it stands for too
        via = {name: {plan.resolve(name)} for name in plan.aliases}
        for name, view in plan.bind_views:
            via.setdefault(name, set()).add(view.name)
        for name, (base, _) in plan.views.items():
            via.setdefault(name, set()).add(base)
        self.items = {p: [self._expand(names(it), via) for it in plan.phase(p)] for p in PHASES}
        self.count: dict[str, int] = {}
        for sets in self.items.values():
            for found in sets:
                for n in found:
                    self.count[n] = self.count.get(n, 0) + 1
        # what an alias or a bind view stands for is named outside the phases too (the step binds it)
        for targets in via.values():
            for n in targets:
                self.count[n] = self.count.get(n, 0) + 1

    @staticmethod
    def _expand(found: set[str], via: dict[str, set[str]]) -> set[str]:
        out = set(found)
        for n in found:
            out |= via.get(n, set())
        return out

    def only_in(self, name: str, phase: str, indices: tuple[int, ...]) -> bool:
        """True when no item but those at ``indices`` of ``phase`` names ``name``."""
        return self.count.get(name, 0) == sum(1 for i in indices if name in self.items[phase][i])


def units(items: list) -> list[tuple[Optional[int], int]]:
    """The top-level guarded units of a phase: (index of the Comment before it or None, index of the Guard)."""
    return [(i - 1 if i and isinstance(items[i - 1], Comment) else None, i) for i, it in enumerate(items) if isinstance(it, Guard)]


def drop_unnamed(plan: Plan, buffers: dict, candidates: set[str]) -> dict:
    """``buffers`` without those of ``candidates`` that nothing of the plan names any more (a forwarded output)."""
    used = names([plan.phase(p) for p in PHASES])
    return {n: b for n, b in buffers.items() if n not in candidates or n in used}


def drop_unused_buffers(plan: Plan) -> Plan:
    """Scratch buffers and constants that nothing of the plan names removed (e.g. the temporaries and
    convolution matrices of work on an input known to be zero, after ``fold_known_flags``). Whatever a view,
    bind view, alias, read location, initial value, row bound or used constant's window names is kept."""
    used: set[str] = set()
    for name in PHASES:
        _names_in(plan.phase(name), used)
    _names_in([view for _, view in plan.bind_views], used)
    _names_in([base for base, _ in plan.views.values()], used)
    _names_in([list(plan.aliases.items()), list(plan.reads.values()), list(plan.initial), list(plan.row_bounds.values())], used)
    for name, value in plan.constants.items():
        if name in used and isinstance(value, Strided):
            used.add(value.base)
    buffers = {n: b for n, b in plan.buffers.items() if b.role is not Role.SCRATCH or n in used}
    constants = {n: v for n, v in plan.constants.items() if n in used}
    if len(buffers) == len(plan.buffers) and len(constants) == len(plan.constants):
        return plan
    return replace(plan, buffers=buffers, constants=constants)


# ---------------------------------------------------------------------------------------------- starts
def _pick(plan: Plan, split: bool) -> Plan:
    unused: set[str] = set()

    def choose(it: object) -> list:
        if not isinstance(it, Starts):
            return [it]
        if split:
            unused.update(it.joined_constants)
            return it.split
        return it.joined

    phases = {name: map_items(plan.phase(name), choose) for name in PHASES}
    constants = {k: v for k, v in plan.constants.items() if k not in unused}
    return replace(plan, constants=constants, **phases)


def join_starts(plan: Plan) -> Plan:
    return _pick(plan, split=False)


def split_starts(plan: Plan) -> Plan:
    return _pick(plan, split=True)
