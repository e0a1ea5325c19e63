"""The lowering (dfc/ir/lower): one registered function per kind, and the analyses' and passes' decisions visible in the plan."""

from __future__ import annotations

import textwrap

import numpy as np

import dfc
from dfc.ir.lower import lower
from dfc.ir.lower.registry import FLOW, PROCESSING, UPDATE
from dfc.ir.ops import Convolve, Copy, MatMul, Role, Ufunc, walk
from dfc.ir.plan import PHASES
from dfc.lang.schema import OUTPUTS


def test_every_kind_has_its_lowering():
    for kind in OUTPUTS:
        assert kind in FLOW or kind in PROCESSING or kind == "field" or kind in UPDATE, kind
    assert {"gain", "kernel", "projection"} <= set(PROCESSING)  # the ops of a coupling's steps
    assert set(UPDATE) == {"memory_trace", "slow_boost", "iterative_boost", "hebbian", "space_to_rate_code"}


def _network(tmp_path, elements: str, couplings: str):
    """A small architecture: dt 10 ms, the elements and couplings given as YAML lines."""
    path = tmp_path / "a.yaml"
    path.write_text("name: t\ndt: 10 ms\nelements:\n" + textwrap.indent(textwrap.dedent(elements).strip(), "  ") + "\ncouplings:\n" + textwrap.indent(textwrap.dedent(couplings).strip(), "  ") + "\n")
    return dfc.network(str(path))


def test_a_coupling_writes_into_its_fields_sum_and_a_gain_folds_into_its_kernel(tmp_path):
    net = _network(tmp_path, """
        a: {kind: field, shape: [20], tau: 100 ms, resting_level: -5}
        b: {kind: field, shape: [20], tau: 100 ms, resting_level: -5}
    """, "- {from: a, to: b, kernel: {kind: gauss, sigma: [2], amplitude: 1}, gain: 2.0}")
    from dfc.compiler.backend import NUMPY

    lowered = lower(net)
    assert [op.name for op in walk(lowered.flow) if isinstance(op, Convolve)] == ["cv_a_to_b_1"]  # lowered, not expanded
    plan = NUMPY.prepare(lowered)
    assert not [n for n in plan.buffers if n.startswith("i_")]  # fused: no input buffer of its own
    assert len(plan.convolutions) == 1 and "×2" in plan.convolutions[0].kernels  # kernel and gain: one convolution
    roles = {n: b.role for n, b in plan.buffers.items()}
    assert roles["U_g0"] is Role.STATE and roles["F_g0"] is Role.OUTPUT and roles["S_g0"] is Role.INPUT
    ops = [op for phase in PHASES for op in walk(plan.phase(phase))]
    written = {w.name for op in ops for w in op.writes}
    assert {"U_g0", "F_g0"} <= written
    assert any(isinstance(op, (MatMul, Ufunc, Copy)) and "s_b" in {v.name for v in op.writes} for op in ops)


def test_the_plan_needs_no_arrays_for_the_c_source(tmp_path):
    from dfc.compiler.backend import C
    from dfc.compiler.native import translate_plan

    net = _network(tmp_path, """
        a: {kind: field, shape: [30], tau: 100 ms, resting_level: -2, sigmoid: {kind: heaviside}}
        m: {kind: memory_trace, shape: [30], tau_build: 500 ms, tau_decay: 2000 ms}
    """, "- {from: a, to: m}")
    plan = C.prepare(lower(net, dtype=np.float32))
    native = translate_plan(plan, {}, "t", keep=set(plan.reads.values()))
    assert "int k0(void **P)" in native.c_source and "float *restrict" in native.c_source
    assert native.translator.replaced > 10
    assert "if (_e := _k0()):" in native.python_source


def test_a_term_used_twice_is_shared_and_a_silent_fields_couplings_are_guarded(tmp_path):
    from dfc.ir.ops import FlagRef, Guard, SetFlag

    net = _network(tmp_path, "\n".join(f"{x}: {{kind: field, shape: [40], tau: 100 ms, resting_level: -5{extra}}}" for x, extra in
                                        (("a", ", sigmoid: {kind: heaviside}"), ("b", ""), ("c", ""))),
                   "- {from: a, to: b, kernel: {kind: gauss, sigma: [3], amplitude: 1}}\n- {from: a, to: c, kernel: {kind: gauss, sigma: [3], amplitude: 2}}")
    from dfc.compiler.backend import NUMPY

    plan = NUMPY.prepare(lower(net))
    assert [c.method for c in plan.convolutions].count("shared") == 1  # computed once, scaled for the second use
    assert [n for n in plan.buffers if n.startswith("sh0_")]
    flags = [op.flag for op in walk(plan.flags) if isinstance(op, SetFlag)]
    assert flags == ["nz_a"]  # a Heaviside field's output may be exactly zero
    guards = [it for it in plan.flow if isinstance(it, Guard)]
    assert guards and all(g.cond == FlagRef("nz_a") for g in guards)  # both couplings skipped while a is silent


def test_the_slot_decisions_are_a_buffer_name_the_typed_alias_or_none(tmp_path):
    from dfc.ir.lower.analysis import plan_slots
    from dfc.ir.lower.context import ALIAS, Lowering, SlotAlias

    net = _network(tmp_path, """
        a: {kind: field, shape: [30], tau: 100 ms, resting_level: -2, sigmoid: {kind: heaviside}}
        m: {kind: memory_trace, shape: [30], tau_build: 500 ms, tau_decay: 2000 ms}
        b: {kind: field, shape: [30], tau: 100 ms, resting_level: -2}
    """, "- {from: a, to: m}\n- {from: m, to: b, gain: 2.0}")
    ctx = Lowering(net, 1, np.dtype(np.float64))
    plan_slots(ctx)
    assert ctx.slot_buffer[("m", "input")] is ALIAS and isinstance(ALIAS, SlotAlias)  # the trace reads f(a) itself
    assert ctx.slot_buffer[("b", "input")] == "s_b" and ctx.slot_buffer[("m", "gate")] is None
    assert all(v is None or v is ALIAS or isinstance(v, str) for v in ctx.slot_buffer.values())
