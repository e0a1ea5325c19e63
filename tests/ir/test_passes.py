"""The passes a backend chooses (dfc/ir/passes.py), on small plans, and the operations' declared effects."""

from __future__ import annotations

import numpy as np

from dfc.compiler.numpy_backend import render_items
from dfc.ir.ops import FALSE, Add, AnyOf, BoolOp, Buffer, Comment, Copy, Fill, FlagRef, Guard, Line, Noise, Role, Starts, Ufunc, View, any_of, walk
from dfc.ir.passes import join_starts, split_starts
from dfc.ir.plan import Plan

S, s0, s1 = View("S_g0"), View("s_a"), View("s_b")


def _plan(flow: list, constants: dict) -> Plan:
    return Plan("t", "t.yaml", 1.0, 1, np.dtype(np.float64), {"S_g0": Buffer((1, 2, 5), Role.INPUT)}, {}, [], constants, {}, [], {}, {}, flow=flow)


def _starts() -> Starts:
    noise = [[Noise("noise_a", s0)], [Noise("noise_b", s1)]]
    return Starts([Copy(S, View("P_g0_0_h")), *noise[0], *noise[1]], [Copy(s0, -1.0), *noise[0], Copy(s1, -2.0), *noise[1]], ("P_g0_0_h",))


def test_join_keeps_one_start_over_the_stack_and_split_one_per_field():
    plan = _plan([Comment("h"), _starts(), Guard(FlagRef("nz"), [_starts()])], {"P_g0_0_h": np.ones((1, 2, 1)), "ones": np.ones(3)})
    joined, split = join_starts(plan), split_starts(plan)
    assert [type(op).__name__ for op in walk(joined.flow)] == ["Copy", "Noise", "Noise"] * 2
    assert [op.out for op in walk(split.flow)] == [s0, s0, s1, s1] * 2  # each field's start, then its noise
    assert "P_g0_0_h" in joined.constants and "P_g0_0_h" not in split.constants and "ones" in split.constants
    assert not any(isinstance(it, Starts) for it in joined.flow + split.flow + joined.flow[-1].body + split.flow[-1].body)
    assert plan.flow[1].joined and isinstance(plan.flow[1], Starts)  # the input plan is left as it was


def test_operations_declare_what_they_read_write_and_accumulate():
    add = Add(S, s0)
    assert add.accumulates and add.reads == (S, s0) and add.writes == (S,)
    mul = Ufunc("multiply", (s0, 2.0), S)
    assert not mul.accumulates and mul.reads == (s0,)
    assert Noise("n", s0).accumulates and Noise("n", s0).reads == (s0,)
    assert Copy(S, 0.5, View("m")).reads == (View("m"),) and Fill(S, 0.0).reads == ()
    assert walk([Line([add, mul]), Guard(FALSE, [Fill(S, 0.0)], [Copy(S, s0)])]) == [add, mul, Fill(S, 0.0), Copy(S, s0)]


def test_flags_of_a_sum_and_their_numpy_text():
    assert any_of([FlagRef("a"), None]) is None  # one term may be nonzero with no flag: no guard
    assert any_of([]) == FALSE
    cond = any_of([FlagRef("a"), AnyOf(s0)])
    nested = BoolOp("and", (AnyOf(S), BoolOp("or", (AnyOf(s0), FlagRef("b")), wrap_each=False, wrap=True)), wrap_each=False)
    lines = render_items([Guard(cond, [Line([Fill(S, 0.0), Add(S, s0)], "c")]), Guard(nested, [], [Fill(S, 1.0)])])
    assert lines == ["if (a) or (s_a.any()):", "    S_g0.fill(0.0); np.add(S_g0, s_a, out=S_g0)  # c",
                     "if S_g0.any() and (s_a.any() or b):", "    pass", "else:", "    S_g0.fill(1.0)"]
