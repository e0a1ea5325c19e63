"""Rewrites Plan -> Plan that a backend chooses (``Backend.passes``, dfc/compiler/backend.py).

* ``join_starts``: a stack's input sums start in one statement over the stack (S = h), then each field's noise:
  the fewest calls, what a backend paying per call wants (NumPy);
* ``split_starts``: the same work field by field, each field's start followed by its noise, so that a backend
  fusing consecutive element-wise operations over the same cells runs each as one loop (the C kernels).

Both forms are emitted by the lowering as a ``Starts`` item and compute the same values in the same order per cell.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Callable

from dfc.ir.ops import Guard, Starts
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
