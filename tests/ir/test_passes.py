"""The passes a backend chooses (dfc/ir/passes/), on small plans, and the operations' declared effects (the
convolution and fusion passes: test_conv_passes.py)."""

from __future__ import annotations

from dataclasses import replace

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


# ---------------------------------------------------------------------------------------------- zero flags
def _flow(plan_flow: list) -> Plan:
    return _plan(plan_flow, {})


def test_known_guards_fold_to_the_block_that_runs_and_unknown_ones_stay():
    from dfc.ir.ops import TRUE, First
    from dfc.ir.passes import fold_known_flags

    work, zero = [Add(S, s0)], [Fill(S, 0.0)]
    plan = _flow([Comment("c"), Guard(TRUE, work, zero), Guard(FALSE, work, zero), Guard(FlagRef("nz"), work, zero),
                  Guard(First(), [Fill(s1, 0.0)], [Guard(TRUE, [Copy(s1, s0)], [Fill(s1, 0.0)])])])
    folded = fold_known_flags(plan).flow
    assert folded[:4] == [Comment("c"), Add(S, s0), Fill(S, 0.0), Guard(FlagRef("nz"), work, zero)]
    assert folded[4] == Guard(First(), [Fill(s1, 0.0)], [Copy(s1, s0)])  # into nested blocks
    assert isinstance(plan.flow[1], Guard)  # the input plan is left as it was


def test_known_parts_of_an_and_or_are_dropped_and_a_plan_without_known_guards_is_unchanged():
    from dfc.ir.ops import TRUE
    from dfc.ir.passes import fold_known_flags, simplify

    a, b = FlagRef("a"), AnyOf(s0)
    assert simplify(BoolOp("or", (a, TRUE))) == TRUE and simplify(BoolOp("and", (a, FALSE))) == FALSE
    assert simplify(BoolOp("or", (FALSE, a))) == a and simplify(BoolOp("and", (TRUE, a, b))) == BoolOp("and", (a, b), wrap=True)
    assert simplify(BoolOp("or", (FALSE, FALSE))) == FALSE and simplify(BoolOp("and", ())) == TRUE
    nested = BoolOp("and", (b, BoolOp("or", (a, b), wrap_each=False, wrap=True)), wrap_each=False)
    assert simplify(nested) is nested  # nothing known: as written (the NumPy text keeps its parentheses)
    items = [Comment("x"), Guard(nested, [Add(S, s0)]), Line([Fill(S, 0.0)], "y")]
    assert fold_known_flags(_flow(items)).flow == items
    assert fold_known_flags(_flow([Guard(BoolOp("or", (FALSE, a)), [Add(S, s0)])])).flow == [Guard(a, [Add(S, s0)])]


def test_a_flag_no_guard_reads_is_dropped_and_one_read_anywhere_is_kept():
    from dfc.ir.ops import SetFlag
    from dfc.ir.passes import drop_unused_flags

    flags = [Line([SetFlag("nz_a", s0)], "a"), Line([SetFlag("nz_b", s1)], "b"), SetFlag("nz_c", S), Line([SetFlag("nz_d", S), Fill(S, 0.0)], "d")]
    plan = replace(_flow([Guard(BoolOp("and", (AnyOf(S), BoolOp("or", (FlagRef("nz_b"), AnyOf(s0))))), [Add(S, s1)])]), flags=flags)
    plan.updates = [Guard(AnyOf(S), [Guard(FlagRef("nz_c"), [Fill(S, 1.0)])])]
    kept = drop_unused_flags(plan)
    assert kept.flags == [Line([SetFlag("nz_b", s1)], "b"), SetFlag("nz_c", S), Line([Fill(S, 0.0)], "d")]
    assert kept.flow == plan.flow and kept.updates == plan.updates
    assert drop_unused_flags(kept).flags == kept.flags  # nothing left to drop: unchanged


def test_the_lowering_guards_with_known_flags_and_the_backends_fold_them(tmp_path):
    from dfc.compiler.backend import C, NUMPY
    from dfc.ir.lower import lower
    from dfc.ir.ops import TRUE, SetFlag
    from dfc.ir.passes import drop_unused_flags, fold_known_flags

    path = tmp_path / "a.yaml"
    path.write_text("name: t\ndt: 10 ms\nelements:\n"
                    "  a: {kind: field, shape: [8], tau: 100 ms, resting_level: -5, sigmoid: {kind: heaviside}}\n"
                    "  b: {kind: field, shape: [8], tau: 100 ms, resting_level: -5}\n"
                    "  lone: {kind: field, shape: [8], tau: 100 ms, resting_level: -5, sigmoid: {kind: heaviside}}\n"
                    "  c: {kind: field, shape: [8], tau: 100 ms, resting_level: -5}\n"
                    "  off: {kind: gauss_input, shape: [8], center: 3, sigma: 1, amplitude: 0}\n"
                    "couplings:\n  - {from: a, to: b, gain: 2.0}\n  - {from: b, to: c, gain: 3.0}\n  - {from: off, to: c, gain: 4.0}\n")
    import dfc

    plan = lower(dfc.network(str(path)))
    conds = {g.cond for g in _all_guards(plan.flow)}
    assert {TRUE, FALSE, FlagRef("nz_a")} <= conds  # b -> c: always; off -> c: never; a -> b: on a's flag
    assert {op.flag for op in walk(plan.flags) if isinstance(op, SetFlag)} == {"nz_a", "nz_lone"}
    for backend in (NUMPY, C):
        assert fold_known_flags in backend.passes() and drop_unused_flags in backend.passes()
        prepared = backend.prepare(plan)
        assert {g.cond for g in _all_guards(prepared.flow)} == {FlagRef("nz_a")}
        assert [op.flag for op in walk(prepared.flags) if isinstance(op, SetFlag)] == ["nz_a"]  # nobody reads lone's
        assert not [op for op in walk(prepared.flow) if "o_off" in {v.name for v in op.reads}]  # off is zero: no work


def _all_guards(items: list) -> list:
    found = []
    for it in items:
        if isinstance(it, Guard):
            found += [it, *_all_guards(it.body), *_all_guards(it.orelse)]
    return found


# ---------------------------------------------------------------------------------------------- dead buffers
def test_scratch_buffers_and_constants_nothing_names_are_dropped_and_the_rest_kept():
    from dfc.ir.convolution import Strided
    from dfc.ir.ops import Expr, Statement
    from dfc.ir.passes import drop_unused_buffers

    buffers = {name: Buffer((1, 5), role) for name, role in [
        ("S_g0", Role.INPUT), ("t_used", Role.SCRATCH), ("t_dead", Role.SCRATCH), ("v_x", Role.STATE),
        ("pad_base", Role.SCRATCH), ("t_bound", Role.SCRATCH), ("t_stmt", Role.SCRATCH), ("t_expr", Role.SCRATCH)]}
    constants = {"M": np.ones((5, 5)), "M_dead": np.ones((5, 5)), "W": Strided("pad_base", (1, 5, 3), (1, 1)), "W_dead": Strided("t_dead", (1, 5, 3), (1, 1))}
    flow = [Guard(AnyOf(View("t_used")), [Ufunc("multiply", (View("t_used"), View("M")), S), Copy(S, View("W")[":, :, 0"])]),
            Statement("spec = np.fft.rfft(t_stmt)", (View("t_stmt"),), ()), Copy(S, Expr("np.real(spec)", (View("t_expr"),)))]
    plan = Plan("t", "t.yaml", 1.0, 1, np.dtype(np.float64), buffers, {}, [("Sb", View("t_bound.reshape(1, 5)"))], constants, {}, [], {}, {}, flow=flow)
    kept = drop_unused_buffers(plan)
    assert set(kept.buffers) == set(buffers) - {"t_dead"}  # a state is kept though unused; a window keeps its base
    assert set(kept.constants) == {"M", "W"}
    assert kept.flow == plan.flow and set(plan.buffers) == set(buffers)  # the input plan is left as it was
    assert drop_unused_buffers(kept) is kept  # nothing to drop: the same plan


def test_the_work_on_a_known_zero_input_leaves_no_buffers_after_the_passes(tmp_path):
    import dfc
    from dfc.ir.lower import lower
    from dfc.ir.passes import drop_unused_buffers, fold_known_flags, fuse_slots

    path = tmp_path / "a.yaml"
    path.write_text("name: t\ndt: 10 ms\nelements:\n  c: {kind: field, shape: [8], tau: 100 ms, resting_level: -5}\n"
                    "  off: {kind: gauss_input, shape: [8], center: 3, sigma: 1, amplitude: 0}\n"
                    "couplings:\n  - {from: off, to: c, gain: 4.0}\n")
    plan = fuse_slots(lower(dfc.network(str(path))))
    scratch = {n for n, b in plan.buffers.items() if b.role is Role.SCRATCH}
    pruned = drop_unused_buffers(fold_known_flags(plan))
    gone = scratch - set(pruned.buffers)
    assert gone and all(n.startswith("fz_") for n in gone)  # the temporary of off's gain (fused), which never runs
    assert drop_unused_buffers(plan).buffers == plan.buffers  # before folding, the guarded work still names it


def test_every_pass_leaves_its_input_alone_and_a_second_run_changes_nothing():
    from pathlib import Path

    import dfc
    from dfc.ir.lower import lower
    from dfc.ir.passes import drop_unused_buffers, drop_unused_flags, expand_convolutions, fold_gains, fold_known_flags, fuse_slots, share_terms
    from dfc.ir.plan import PHASES

    source = Path(__file__).resolve().parents[1] / "compiler" / "golden" / "sources" / "examples" / "paper" / "learning_progress.yaml"
    net = dfc.network(str(source))

    def shape(plan: Plan) -> tuple:
        return tuple(plan.phase(p) for p in PHASES), tuple(plan.buffers), tuple(plan.constants)

    for rewrite in (fold_gains, fuse_slots, share_terms, expand_convolutions(), expand_convolutions(True), fold_known_flags, drop_unused_flags, join_starts, split_starts, drop_unused_buffers):
        plan = lower(net)
        once = rewrite(plan)
        assert shape(plan) == shape(lower(net)), rewrite.__name__  # the input plan is not modified
        assert shape(rewrite(once)) == shape(once), rewrite.__name__
    prepared = drop_unused_buffers(join_starts(drop_unused_flags(fold_known_flags(lower(net)))))
    assert len(prepared.buffers) < len(lower(net).buffers) or len(prepared.constants) < len(lower(net).constants)


def _value(cond, env: dict) -> bool:
    from dfc.ir.ops import Const

    if isinstance(cond, Const):
        return cond.value
    if isinstance(cond, FlagRef):
        return env[cond.name]
    parts = [_value(v, env) for v in cond.values]
    return any(parts) if cond.op == "or" else all(parts)


def test_a_simplified_condition_means_the_same_and_its_text_keeps_the_precedence():
    import itertools

    from dfc.compiler.numpy_backend import cond_source
    from dfc.ir.ops import TRUE
    from dfc.ir.passes import simplify

    a, b, c = FlagRef("a"), FlagRef("b"), FlagRef("c")
    inner = BoolOp("or", (FALSE, BoolOp("or", (b, c), wrap_each=False)), wrap_each=False, wrap=True)
    outer = BoolOp("and", (a, inner), wrap_each=False)
    assert cond_source(simplify(outer)) == "(a and (b or c))"  # not "a and b or c"
    conds = [outer, BoolOp("or", (BoolOp("and", (a, TRUE, b), wrap_each=False), c), wrap_each=False),
             BoolOp("and", (BoolOp("or", (a, FALSE, b), wrap_each=False), BoolOp("and", (c, TRUE)))), BoolOp("or", (a, b, TRUE))]
    for cond, bits in itertools.product(conds, itertools.product((False, True), repeat=3)):
        env = dict(zip("abc", bits))
        assert _value(simplify(cond), env) == _value(cond, env), (cond, env)
