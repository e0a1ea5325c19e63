"""The passes on convolutions and input sums (dfc/ir/passes/convolutions.py, fusion.py) on small hand-built plans:
each rewrite, a plan where it does not apply, idempotence, and the numbers of the rewritten step against the
plan before it (run as NumPy through the NumPy backend's rendering)."""

from __future__ import annotations

import numpy as np
import pytest

from dfc.compiler.numpy_backend import render
from dfc.ir.check import problems
from dfc.ir.ops import Add, Buffer, Comment, Convolve, Copy, Fill, FlagRef, Guard, Line, Role, SetFlag, Ufunc, View, walk
from dfc.ir.passes import expand_convolutions, fold_gains, fold_known_flags, fuse_slots, share_terms
from dfc.ir.plan import Plan
from dfc.semantics.kernels import Term

N = 12
f, x, y, s, t = View("f_a"), View("o_k"), View("o_g"), View("s_b"), View("s_c")


def _gauss(amplitude: float, sigma: float = 1.5) -> Term:
    d = np.arange(-3, 4)
    taps = np.exp(-0.5 * (d / sigma) ** 2)
    return Term(amplitude, (taps / taps.sum(),), (-3,))


def _plan(flow: list, internal: tuple[str, ...] = ("o_k", "o_g")) -> Plan:
    buffers = {"f_a": Buffer((1, N), Role.OUTPUT), "s_b": Buffer((1, N), Role.INPUT), "s_c": Buffer((1, N), Role.INPUT)}
    for name in internal:
        buffers[name] = Buffer((1, N), Role.OUTPUT, internal=True)
    flags = [Line([SetFlag("nz_a", f)])]
    return Plan("t", "t.yaml", 1.0, 1, np.dtype(np.float64), buffers, {}, [], {}, {}, [], {}, {}, flags=flags, flow=flow)


def _conv(out: View, terms: tuple, acc: bool = False, name: str = "cv_k", shareable: bool = True) -> Convolve:
    return Convolve(out, f, terms, (N,), "zero", acc, name, "k", "gauss", shareable)


def _unit(label: str, body: list, orelse: list) -> list:
    return [Comment(label), Guard(FlagRef("nz_a"), body, orelse)]


def _kernel_then_gain(gain_op) -> list:
    return _unit("k", [_conv(x, (_gauss(1.0),))], [Fill(x, 0.0)]) + _unit("g", [gain_op], [Fill(y, 0.0)]) + _unit("g -> b", [Add(s, y)], [])


def _run(plan: Plan) -> dict[str, np.ndarray]:
    """One step of a plan as NumPy (expanded, flags folded), from fixed values of f_a and the sums."""
    plan = fold_known_flags(expand_convolutions()(plan))
    assert problems(plan) == []
    space = {name: np.zeros(b.shape, bool if b.boolean else np.float64) for name, b in plan.buffers.items()}
    space.update(plan.constants)
    space["f_a"][:] = np.sin(np.arange(N)) + 1.5
    space["s_b"][:], space["s_c"][:] = 0.25, -0.5
    for name, value in plan.constants.items():
        if hasattr(value, "build"):
            space[name] = value.build(space)
    module: dict = {}
    exec(compile(render(plan), "<plan>", "exec"), module)  # noqa: S102 - the step rendered from the plan under test
    step, _ = module["bind"](space)
    step(False)
    return {"s_b": space["s_b"].copy(), "s_c": space["s_c"].copy()}


@pytest.mark.parametrize("gain_op, factor", [(Ufunc("multiply", (x, 2.5), y), 2.5), (Ufunc("negative", (x,), y), -1.0), (Copy(y, x), 1.0)])
def test_a_gain_after_a_kernel_folds_into_its_amplitudes(gain_op, factor):
    plan = _plan(_kernel_then_gain(gain_op))
    folded = fold_gains(plan)
    convs = [op for op in walk(folded.flow) if isinstance(op, Convolve)]
    assert len(convs) == 1 and convs[0].out == y and convs[0].terms[0].amplitude == factor and convs[0].label == f"gauss ×{factor:g}"
    assert [it.text for it in folded.flow if isinstance(it, Comment)] == ["g", "g -> b"]  # the kernel's unit is gone
    assert "o_k" not in folded.buffers and "o_k" in plan.buffers  # its buffer too; the input plan is left alone
    assert fold_gains(folded).flow == folded.flow  # idempotent
    np.testing.assert_allclose(_run(folded)["s_b"], _run(plan)["s_b"], rtol=1e-15, atol=1e-15)


def test_no_fold_when_the_kernels_output_is_read_elsewhere_or_an_elements():
    read_twice = _plan(_kernel_then_gain(Ufunc("multiply", (x, 2.0), y)) + _unit("k -> c", [Add(t, x)], []))
    assert fold_gains(read_twice) is read_twice
    element = _plan(_kernel_then_gain(Ufunc("multiply", (x, 2.0), y)), internal=("o_g",))
    element.buffers["o_k"] = Buffer((1, N), Role.OUTPUT)  # an element's output (probes read it): not internal
    assert fold_gains(element) is element


def test_a_coupling_step_adds_into_its_consumers_sum():
    plan = _plan(_unit("k", [_conv(y, (_gauss(1.0), _gauss(0.5, 3.0)))], [Fill(y, 0.0)]) + _unit("k -> b", [Add(s, y)], [])
                 + _unit("n", [Ufunc("negative", (f,), x)], [Fill(x, 0.0)]) + _unit("n -> c", [Add(t, x)], []))
    fused = fuse_slots(plan)
    assert [it.text for it in fused.flow if isinstance(it, Comment)] == ["k", "n"]
    conv = fused.flow[1].body[0]
    assert isinstance(conv, Convolve) and conv.out == s and conv.accumulate  # each term adds into the sum in turn
    assert fused.flow[3].body == [Ufunc("subtract", (t, f), t)] and fused.flow[3].orelse == []  # nothing to zero
    assert "o_g" not in fused.buffers and "o_k" not in fused.buffers
    assert fuse_slots(fused).flow == fused.flow
    before, after = _run(plan), _run(fused)
    np.testing.assert_array_equal(after["s_c"], before["s_c"])
    np.testing.assert_allclose(after["s_b"], before["s_b"], rtol=1e-15, atol=1e-15)  # (s + t0) + t1 vs s + (t0 + t1)


def test_a_step_with_a_second_reader_or_an_elements_output_is_not_fused():
    plan = _plan(_unit("k", [Ufunc("multiply", (f, 2.0), y)], [Fill(y, 0.0)]) + _unit("k -> b", [Add(s, y)], []) + _unit("k -> c", [Add(t, y)], []))
    assert fuse_slots(plan) is plan
    element = _plan(_unit("k", [Ufunc("multiply", (f, 2.0), y)], [Fill(y, 0.0)]) + _unit("k -> b", [Add(s, y)], []), internal=())
    element.buffers["o_g"] = Buffer((1, N), Role.OUTPUT)
    assert fuse_slots(element) is element


def test_a_term_used_twice_on_one_source_is_computed_once_and_scaled():
    plan = _plan(_unit("a -> b", [_conv(s, (_gauss(1.0),), acc=True, name="cv_b")], []) + _unit("a -> c", [_conv(t, (_gauss(3.0),), acc=True, name="cv_c")], []))
    shared = share_terms(plan)
    convs = [op for op in walk(shared.flow) if isinstance(op, Convolve)]
    assert len(convs) == 1 and convs[0].out == View("sh0_cv_b") and not convs[0].accumulate
    assert [c.method for c in shared.convolutions] == ["shared"]
    assert any(isinstance(op, Ufunc) and op.op == "multiply" and op.args[1] == 3.0 for op in walk(shared.flow))
    assert share_terms(shared).flow == shared.flow
    before, after = _run(plan), _run(shared)
    np.testing.assert_array_equal(after["s_b"], before["s_b"])
    np.testing.assert_allclose(after["s_c"], before["s_c"], rtol=1e-15, atol=1e-15)


def test_terms_on_a_source_that_changes_or_of_tiny_ratio_are_not_shared():
    not_stable = _plan(_unit("b", [_conv(s, (_gauss(1.0),), acc=True, shareable=False)], []) + _unit("c", [_conv(t, (_gauss(3.0),), acc=True, shareable=False)], []))
    assert share_terms(not_stable) is not_stable
    tiny = share_terms(_plan(_unit("b", [_conv(s, (_gauss(1.0),), acc=True, name="cv_b")], []) + _unit("c", [_conv(t, (_gauss(1e-9),), acc=True, name="cv_c")], [])))
    assert len([op for op in walk(tiny.flow) if isinstance(op, Convolve)]) == 2  # the second convolves on its own


def test_expansion_chooses_a_method_lists_it_and_leaves_no_convolve():
    plan = _plan(_unit("k", [_conv(s, (_gauss(1.0),), acc=True)], []))
    for forced, taps in ((None, False), ("matrix", False), ("fft", False), ("taps", True)):
        expanded = expand_convolutions(taps, forced)(plan)
        assert not [op for op in walk(expanded.flow) if isinstance(op, Convolve)]
        assert len(expanded.convolutions) == 1 and (forced is None or expanded.convolutions[0].method == forced)
        assert problems(fold_known_flags(expanded)) == []
    assert not [op for op in walk(plan.flow) if not isinstance(op, (Convolve, SetFlag))]  # the input plan unchanged
    results = [_run(expand_convolutions(False, m)(plan))["s_b"] for m in ("matrix", "fft")]
    np.testing.assert_allclose(results[0], results[1], rtol=1e-12, atol=1e-12)


def test_a_prepared_plan_with_a_convolve_left_is_not_well_formed():
    plan = fold_known_flags(_plan(_unit("k", [_conv(s, (_gauss(1.0),), acc=True)], [])))
    assert any("a Convolve (`cv_k`) is left" in p for p in problems(plan))
    assert problems(plan, prepared=False) == []


def test_a_reduction_used_by_two_steps_is_computed_once_and_fusion_then_adds_it():
    from dfc.ir.ops import Reduce
    from dfc.ir.passes import share_reductions

    def plan_of(src: View) -> Plan:
        flow = (_unit("p", [Reduce("maximum", src, (1,), y)], [Fill(y, 0.0)]) + _unit("p -> b", [Add(s, y)], [])
                + _unit("q", [Reduce("maximum", src, (1,), x)], [Fill(x, 0.0)]) + _unit("q -> c", [Add(t, x)], []))
        plan = _plan(flow)
        for name in ("o_k", "o_g"):
            plan.buffers[name] = Buffer((1,), Role.OUTPUT, internal=True)
        plan.buffers["s_b"] = plan.buffers["s_c"] = Buffer((1,), Role.INPUT)
        return plan

    plan = plan_of(f)
    shared = share_reductions(plan)
    reduces = [op for op in walk(shared.flow) if isinstance(op, Reduce)]
    assert len(reduces) == 1 and reduces[0].out.text.startswith("shr0_")
    assert share_reductions(shared).flow == shared.flow and len([op for op in walk(plan.flow) if isinstance(op, Reduce)]) == 2
    fused = fuse_slots(shared)
    assert [type(op).__name__ for op in walk(fused.flow) if not isinstance(op, SetFlag)] == ["Reduce", "Ufunc", "Ufunc"]  # S += shared, twice
    changing = plan_of(s)  # a sum that phase 2 writes: each reads it when it runs
    assert share_reductions(changing) is changing


def test_a_step_read_through_an_alias_or_a_bind_view_is_not_fused():
    from dataclasses import replace

    flow = _unit("k", [Ufunc("multiply", (f, 2.0), y)], [Fill(y, 0.0)]) + _unit("k -> b", [Add(s, y)], [])
    assert "o_g" not in fuse_slots(_plan(flow)).buffers  # alone, it is fused
    aliased = replace(_plan(flow + _unit("p -> c", [Add(t, View("o_port"))], [])), aliases={"o_port": "o_g"})
    assert fuse_slots(aliased) is aliased
    bound = replace(_plan(flow), bind_views=[("g_k", View("o_g.reshape(1, 3, 4)"))])
    assert fuse_slots(bound) is bound
