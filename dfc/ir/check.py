"""Is a ``Plan`` well formed? What a lowering or a pass must leave for a backend to render it.

``problems(plan)`` lists, in step order, every operand or condition naming something the plan does not bind (no
buffer, layout view, bind view, constant, alias, noise adder, nor a local a ``Statement`` writes), every zero
flag a guard reads before a ``SetFlag`` sets it, every ``Noise`` drawing from an adder the plan does not request,
and, for a plan a backend renders (``prepared``), every ``Starts`` left for a pass to pick and every ``Convolve``
left unexpanded. The tests hold the
lowering and every pass to it (tests/ir/test_check.py); a new pass is checked by adding it there.
"""

from __future__ import annotations

from dfc.ir.ops import AnyOf, BoolOp, Convolve, FlagRef, Guard, Line, Noise, Op, SetFlag, Starts, Statement, View, walk
from dfc.ir.plan import PHASES, Plan

_STEP = tuple(p for p in PHASES if p != "outputs")
"""The phases of ``step(first)``, in order (``outputs`` is a function of its own, run before a step)."""


class _Checker:
    def __init__(self, plan: Plan, prepared: bool):
        self.known = set(plan.names()) | {name for name, _ in plan.bind_views}
        self.adders = {r.name for r in plan.noise}
        for name in PHASES:  # the locals of the step a statement binds (an FFT's spectrum, a padded copy)
            self.known |= {v.name for op in walk(plan.phase(name)) if isinstance(op, Statement) for v in op.written}
        self.prepared = prepared
        self.found: list[str] = []
        self.flags: set[str] = set()

    def view(self, where: str, view: View, user: str) -> None:
        if view.name not in self.known:
            self.found.append(f"{where}: `{view.name}` (in {user} `{view}`) names nothing the plan binds (no buffer, view, bind view, "
                              "constant, alias or noise adder): a pass dropped it, or the lowering did not declare it (ctx.buffer, ctx.const)")

    def cond(self, where: str, cond: object) -> None:
        if isinstance(cond, FlagRef) and cond.name not in self.flags:
            self.found.append(f"{where}: the guard reads the zero flag `{cond.name}` before any SetFlag sets it "
                              "(a pass dropped the SetFlag, or the lowering guards on a flag of a later phase)")
        elif isinstance(cond, AnyOf):
            self.view(where, cond.src, "a guard's condition")
        elif isinstance(cond, BoolOp):
            for v in cond.values:
                self.cond(where, v)

    def op(self, where: str, op: Op) -> None:
        for v in (*op.reads, *op.writes):
            self.view(where, v, type(op).__name__)
        if isinstance(op, Noise) and op.adder not in self.adders:
            self.found.append(f"{where}: Noise draws from `{op.adder}`, which no NoiseRequest of the plan names (plan.noise)")
        if isinstance(op, SetFlag):
            self.flags.add(op.flag)
        if isinstance(op, Convolve) and self.prepared:
            self.found.append(f"{where}: a Convolve (`{op.name}`) is left in a prepared plan: the backend's passes must expand it (expand_convolutions)")

    def items(self, where: str, items: list) -> None:
        for i, it in enumerate(items):
            at = f"{where}[{i}]"
            if isinstance(it, Guard):
                self.cond(at, it.cond)
                self.items(f"{at}.body", it.body)
                self.items(f"{at}.orelse", it.orelse)
            elif isinstance(it, Line):
                for op in it.ops:
                    self.op(at, op)
            elif isinstance(it, Starts):
                if self.prepared:
                    self.found.append(f"{at}: a Starts is left in a prepared plan: the backend's passes must pick one form (join_starts or split_starts)")
                self.items(f"{at}.joined", it.joined)
                self.items(f"{at}.split", it.split)
            elif isinstance(it, Op):
                self.op(at, it)


def problems(plan: Plan, prepared: bool = True) -> list[str]:
    """What is wrong with a plan, each naming the phase and item index (``flow[3].body[0]``); empty when none.
    ``prepared``: the plan is to be rendered as it is (after a backend's passes), so no ``Starts`` may remain."""
    checker = _Checker(plan, prepared)
    checker.items("outputs", plan.outputs)
    for name in _STEP:
        checker.items(name, plan.phase(name))
    return checker.found


__all__ = ["problems"]
