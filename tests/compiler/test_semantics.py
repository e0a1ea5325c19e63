"""Known answers: each element kind against its equation, stepped by the compiled step function."""

from __future__ import annotations

import textwrap

import numpy as np
import pytest
import scipy.ndimage

import dfc
from dfc.compiler.convolution import available_methods, make_convolution, symmetric
from dfc.ir.ops import Ufunc, View, walk
from dfc.lang.schema import ArrayKernel, BoxKernel, DogKernel, GaussKernel
from dfc.runtime.simulator import Simulator
from dfc.semantics.convolution import reference_convolve
from dfc.semantics.kernels import KernelError, kernel_terms


def build(tmp_path, text: str, **compile_args):
    path = tmp_path / "arch.yaml"
    path.write_text(textwrap.dedent(text))
    return dfc.compile(dfc.load(path), **compile_args)


def test_node_relaxes_to_resting_level_plus_input_on_the_euler_closed_form(tmp_path):
    c = build(tmp_path, """
        name: relax
        dt: 10 ms
        elements:
          n: {kind: field, tau: 100 ms, resting_level: -2, initial: 3}
          push: {kind: boost, amplitude: 0.5}
        couplings: [{from: push, to: n}]
    """)
    h_plus_s, u0, r = -1.5, 3.0, 1 - 10 / 100
    for k in range(1, 61):
        c.step()
        assert c.read("n", "activation")[0] == pytest.approx(h_plus_s + (u0 - h_plus_s) * r**k, abs=1e-12)


def test_sigmoids_match_their_formulas(tmp_path):
    c = build(tmp_path, """
        name: sigmoids
        dt: 10 ms
        elements:
          a: {kind: field, shape: [5], tau: 100 ms, resting_level: 0, sigmoid: {kind: abs, beta: 3, threshold: 0.2}}
          e: {kind: field, shape: [5], tau: 100 ms, resting_level: 0, sigmoid: {kind: exp, beta: 4, threshold: -0.1}}
          h: {kind: field, shape: [5], tau: 100 ms, resting_level: 0, sigmoid: {kind: heaviside, threshold: 0.0}}
          r: {kind: field, shape: [5], tau: 100 ms, resting_level: 0, sigmoid: {kind: relu, beta: 2, threshold: 0.5}}
          l: {kind: field, shape: [5], tau: 100 ms, resting_level: 0, sigmoid: {kind: linear, factor: -2, offset: 1}}
    """)
    u = np.array([-1.0, 0.0, 0.2, 0.5, 2.0])
    for name in "aehrl":
        c.read(name, "activation")[0] = u
    c.refresh_outputs()
    assert np.allclose(c.read("a")[0], 0.5 * (1 + 3 * (u - 0.2) / (1 + 3 * np.abs(u - 0.2))), atol=1e-14)
    assert np.allclose(c.read("e")[0], 1 / (1 + np.exp(-4 * (u + 0.1))), atol=1e-14)
    assert list(c.read("h")[0]) == [0, 0, 1, 1, 1]  # strict: f(0) = 0, as Cedar
    assert np.allclose(c.read("r")[0], 2 * np.maximum(0, u - 0.5), atol=1e-14)
    assert np.allclose(c.read("l")[0], -2 * u + 1, atol=1e-14)


def _peaks(f: np.ndarray, threshold: float = 0.5) -> list[int]:
    on = f > threshold
    starts = [i for i in range(1, len(f)) if on[i] and not on[i - 1]]
    return starts + ([0] if on[0] else [])


def test_detection_selection_and_working_memory_regimes():
    detect = Simulator(dfc.compile("examples/detection.yaml"))
    detect.run(duration="2 s")
    assert len(_peaks(detect.read("u")[0])) == 1 and 40 < detect.read("u", "activation")[0].argmax() < 60
    # the peak needs the stimulus: switched off, it decays (detection, not memory)
    off = dfc.compile(dfc.load("examples/detection.yaml", overrides=["stimulus_strength=0"]))
    off.load_state_dict(detect.stepper.state_dict())
    Simulator(off).run(duration="2 s")
    assert _peaks(off.read("u")[0]) == []

    select = Simulator(dfc.compile("examples/selection.yaml"))
    select.run(duration="3 s")
    peaks = _peaks(select.read("u")[0])
    assert len(peaks) == 1 and 20 < peaks[0] < 40  # one peak, at the stronger stimulus

    wm = dfc.compile("examples/working_memory.yaml")
    sim = Simulator(wm)
    cue = 6 * np.exp(-((np.arange(100) - 40) ** 2) / 32)
    sim.set_input("cue", lambda t: cue if 200 <= t < 1200 else 0 * cue)
    sim.run(duration="1 s")
    assert len(_peaks(wm.read("memory")[0])) == 1
    sim.run(duration="5 s")  # 4.8 s after the cue ended
    f = wm.read("memory")[0]
    assert len(_peaks(f)) == 1 and 35 <= int(np.argmax(f)) <= 45


def test_memory_trace_follows_the_gated_equation_step_by_step(tmp_path):
    c = build(tmp_path, """
        name: trace
        dt: 20 ms
        elements:
          s: {kind: input_port, shape: [4]}
          g: {kind: input_port}
          v:
            kind: memory_trace
            shape: [4]
            tau_build: 400 ms
            tau_decay: 1 s
            sigmoid: {kind: abs, beta: 5, threshold: 0.3}
            gate_threshold: 0.1
        couplings:
          - {from: s, to: v}
          - {from: g, to: v, slot: gate}
    """)
    v = np.zeros(4)
    rng = np.random.default_rng(0)
    for k in range(80):
        s = rng.uniform(-0.5, 1.5, 4)
        a = [0.0, 0.05, 0.5, 1.0][k % 4]
        c.set_input("s", s)
        c.set_input("g", a)
        c.step()
        fs = 0.5 * (1 + 5 * (s - 0.3) / (1 + 5 * np.abs(s - 0.3)))
        if a > 0.1:  # frozen at or below the gate threshold
            v = v + 20 * a * ((s - v) * fs / 400 - v * (1 - fs) / 1000)
        assert np.allclose(c.read("v")[0], v, atol=1e-13)


def test_slow_boost_follows_the_paper_equation(tmp_path):
    c = build(tmp_path, """
        name: slow_boost
        dt: 20 ms
        elements:
          active: {kind: input_port}
          threshold: {kind: input_port}
          b: {kind: slow_boost, tau_build: 2 s, tau_decay: 500 ms}
        couplings:
          - {from: active, to: b, slot: active}
          - {from: threshold, to: b, slot: threshold}
    """)
    v = 0.0
    schedule = [(1.0, 0.0)] * 100 + [(0.0, 0.0)] * 20 + [(0.0, 1.0)] * 50 + [(0.3, 1.0)] * 10
    held = None
    for i, (a, t) in enumerate(schedule):
        c.set_input("active", a)
        c.set_input("threshold", t)
        c.step()
        v = v + 20 * (a * (a - v) * a / 2000 + t * (-v * (1 - a)) / 500)
        assert c.read("b")[0] == pytest.approx(v, abs=1e-13)
        if i == 100:
            held = v
        if 100 <= i < 120:
            assert c.read("b")[0] == pytest.approx(held, abs=1e-15)  # both off: holds
    assert c.read("b")[0] < held / 5  # threshold only: decays


def test_iterative_boost_ramps_holds_and_resets(tmp_path):
    c = build(tmp_path, """
        name: ramp
        dt: 20 ms
        elements:
          ready: {kind: input_port}
          stop: {kind: input_port}
          b: {kind: iterative_boost, rate: 0.35 /s, limit: 0.1}
        couplings:
          - {from: ready, to: b, slot: ready}
          - {from: stop, to: b, slot: stop}
    """)
    values = []
    for ready, stop in [(1, 0)] * 10 + [(1, 1)] * 3 + [(1, 0)] * 10 + [(0, 0)]:
        c.set_input("ready", ready)
        c.set_input("stop", stop)
        c.step()
        values.append(float(c.read("b")[0]))
    assert values[:10] == pytest.approx([0.007 * k for k in range(1, 11)])
    assert values[10:13] == pytest.approx([0.07] * 3)  # held while stopped
    assert max(values) == pytest.approx(0.1)  # capped at the limit
    assert values[-1] == 0.0  # not ready: reset


def test_global_inhibition_multiplies_the_sum_of_the_output_over_all_cells(tmp_path):
    c = build(tmp_path, """
        name: global
        dt: 20 ms
        elements:
          u: {kind: field, shape: [10, 10], tau: 100 ms, resting_level: 0, initial: 1, global_inhibition: -0.01, sigmoid: {kind: heaviside}}
    """)
    c.step()
    # f = 1 everywhere: input = -0.01 * 100 = -1 for every cell; u = 1 + 0.2 (-1 + 0 - 1)
    assert np.allclose(c.read("u", "input")[0], -1.0)
    assert np.allclose(c.read("u", "activation")[0], 1 + 0.2 * (-1 - 1))


def test_a_node_keeps_the_centre_value_of_its_lateral_kernel(tmp_path):
    c = build(tmp_path, """
        name: node_kernel
        dt: 20 ms
        elements:
          n: {kind: field, tau: 100 ms, resting_level: 0, initial: 5, sigmoid: {kind: linear}, lateral: {kind: gauss, sigma: 3}}
          b: {kind: field, tau: 100 ms, resting_level: 0, initial: 5, sigmoid: {kind: linear}, lateral: {kind: box, width: 1, amplitude: 2}}
    """)
    c.step()
    g = np.exp(-((np.arange(15) - 7) ** 2) / 18)
    centre = 1 / g.sum()  # Cedar: 0.13460
    assert centre == pytest.approx(0.13460, abs=1e-5)
    assert c.read("n", "input")[0] == pytest.approx(5 * centre)
    assert c.read("b", "input")[0] == pytest.approx(10.0)


KERNELS = [
    GaussKernel(kind="gauss", sigma=[3], amplitude=2),
    GaussKernel(kind="gauss", sigma=[2.5, 1.5], amplitude=-1, shift=[0.5, -1]),
    DogKernel(kind="dog", excitatory={"amplitude": 3.5, "sigma": 2}, inhibitory={"amplitude": -4, "sigma": 9}),
    BoxKernel(kind="box", width=[4], amplitude=1.5),
    GaussKernel(kind="gauss", sigma=[10], discretization="cosivina"),
    ArrayKernel(kind="array", values=[[0.0, 1.0, 0.5], [2.0, -1.0, 0.0], [0.25, 0.0, 3.0]]),
]
BORDERS = ["zero", "cyclic", "reflect", "replicate"]


@pytest.mark.parametrize("shape", [(37,), (100,), (12, 9), (30, 20), (6, 5, 4)])
@pytest.mark.parametrize("kernel", KERNELS, ids=lambda k: k.kind)
@pytest.mark.parametrize("border", BORDERS)
def test_every_convolution_method_gives_the_same_result(shape, kernel, border):
    dims = {"gauss": len(kernel.sigma) if kernel.kind == "gauss" else 1, "array": np.ndim(getattr(kernel, "values", 0))}.get(kernel.kind, 1)
    if dims not in (1, len(shape)) or (kernel.kind == "array" and dims != len(shape)):
        with pytest.raises(KernelError):
            kernel_terms(kernel, shape, border)
        return
    terms = kernel_terms(kernel, shape, border)
    x = np.random.default_rng(1).standard_normal((2,) + shape)
    expected = reference_convolve(x, terms, border)
    methods = available_methods(terms, shape, border, native=True)
    assert "fft" in methods and ("banded" not in methods or "taps" in methods)  # taps: also cyclic (kernel <= axis)
    for method in methods:
        got = make_convolution(method, "c", terms, shape, border, 2, np.float64).apply(x)
        assert np.abs(got - expected).max() <= 1e-12, method


def test_symmetric_taps_are_summed_in_pairs():
    """A Gauss's taps mirror each other: the taps method multiplies once per pair (and the centre), a shifted
    Gauss's taps do not mirror and are multiplied one by one; both equal the reference. (Pass 0 runs in three
    pieces of rows, above, inside and below the field's interior: its products count three times.)"""
    x = np.random.default_rng(3).standard_normal((1, 30, 20))
    for kernel, products in ((GaussKernel(kind="gauss", sigma=[3]), 2 * 8), (BoxKernel(kind="box", width=[4]), 2 * 2),
                             (GaussKernel(kind="gauss", sigma=[2.5], shift=[0.5]), None)):
        terms = kernel_terms(kernel, (30, 20), "zero")
        conv = make_convolution("taps", "c", terms, (30, 20), "zero", 1, np.float64)
        lines = conv.method.emit(View("x"), View("out"), accumulate=False).lines
        taps = terms[0].taps
        assert symmetric(list(taps[0])) == (products is not None)
        expected = 2 * products if products is not None else 3 * len(taps[0]) + len(taps[1])  # pass 0: 3 pieces
        assert sum(isinstance(op, Ufunc) and op.op == "multiply" for op in walk(lines)) == expected, kernel
        assert np.abs(conv.apply(x) - reference_convolve(x, terms, "zero")).max() <= 1e-12


@pytest.mark.parametrize("rows", [1, 5, 12, 13, 30])
@pytest.mark.parametrize("kernel", [GaussKernel(kind="gauss", sigma=[2.0]), GaussKernel(kind="gauss", sigma=[2.5], shift=[1.5]),
                                    BoxKernel(kind="box", width=[4])])
def test_taps_pass_0_copies_only_the_margin_rows(rows, kernel):
    """Zero border, 2-D: pass 0 reads the field itself where every tap is inside it and copies only the K0 - 1
    rows at each end into pads (a kernel as long as the field: one padded copy, as before); the result
    equals the reference either way."""
    shape = (rows, 7)
    terms = kernel_terms(kernel, shape, "zero")
    conv = make_convolution("taps", "c", terms, shape, "zero", 2, np.float64)
    code = conv.method.emit(View("x"), View("out"), accumulate=False)
    K0 = len(terms[0].taps[0])
    pads = {name.split("_")[0] for name in code.scratch if name.startswith("bp")}
    h0 = terms[0].lows[0] + K0 - 1  # rows of the output above the interior
    split = ({"bpt0"} if h0 > 0 else set()) | ({"bpb0"} if K0 - 1 - h0 > 0 else set())
    assert pads == {"bp1"} | ({"bp0"} if K0 - 1 >= rows else split), (K0, terms[0].lows)
    x = np.random.default_rng(rows).standard_normal((2,) + shape)
    assert np.abs(conv.apply(x) - reference_convolve(x, terms, "zero")).max() <= 1e-12


@pytest.mark.parametrize("border,mode", [("zero", "constant"), ("cyclic", "wrap"), ("reflect", "reflect"), ("replicate", "nearest")])
def test_border_modes_match_scipy(border, mode):
    x = np.random.default_rng(2).standard_normal((1, 40, 30))
    for kernel in (GaussKernel(kind="gauss", sigma=[3]), GaussKernel(kind="gauss", sigma=[9]), BoxKernel(kind="box", width=[5, 3])):
        terms = kernel_terms(kernel, (40, 30), border)
        k = terms[0].array()
        expected = scipy.ndimage.convolve(x[0], k, mode=mode, cval=0.0)
        assert np.abs(reference_convolve(x, terms, border)[0] - expected).max() < 1e-13


def test_cedar_gauss_discretisation():
    taps = kernel_terms(GaussKernel(kind="gauss", sigma=[3]), (100,))[0].taps[0]
    assert len(taps) == 15 and taps.sum() == pytest.approx(1.0)
    sizes = {sigma: len(kernel_terms(GaussKernel(kind="gauss", sigma=[sigma]), (100,))[0].taps[0]) for sigma in (2, 2.5, 1.5, 4, 5, 9, 1)}
    assert sizes == {2: 11, 2.5: 13, 1.5: 9, 4: 21, 5: 25, 9: 45, 1: 5}  # cedar-semantics.md §2.3


def test_noise_is_reproducible_from_the_seed_and_absent_at_strength_zero(tmp_path):
    text = """
        name: noisy
        dt: 20 ms
        elements:
          u: {kind: field, shape: [50], tau: 100 ms, resting_level: -5, noise: 0.5}
          quiet: {kind: field, shape: [50], tau: 100 ms, resting_level: -5, noise: 0}
    """
    a, b, other = (build(tmp_path, text, seed=s) for s in (7, 7, 8))
    for c in (a, b, other):
        c.run(20)
    assert np.array_equal(a.read("u", "activation"), b.read("u", "activation"))
    assert not np.array_equal(a.read("u", "activation"), other.read("u", "activation"))
    assert np.all(a.read("quiet", "activation") == -5.0)
    assert set(a.noise.streams) == {"u"}  # a field without noise draws no random numbers
    # Cedar's scaling: per-step standard deviation q sqrt(dt/1 ms) / (tau/1 ms) around the resting level
    c = build(tmp_path, text.replace("noise: 0.5", "noise: 1.0"), seed=3, batch=400)
    c.run(1)
    assert np.std(c.read("u", "activation") + 5.0) == pytest.approx(np.sqrt(20) / 100, rel=0.02)


def test_noise_streams_do_not_depend_on_other_elements(tmp_path):
    one = build(tmp_path, """
        name: a
        dt: 20 ms
        elements:
          u: {kind: field, shape: [20], tau: 100 ms, resting_level: -5, noise: 0.3}
    """, seed=5)
    two = build(tmp_path, """
        name: b
        dt: 20 ms
        elements:
          another: {kind: field, shape: [30], tau: 100 ms, resting_level: -5, noise: 0.3}
          u: {kind: field, shape: [20], tau: 100 ms, resting_level: -5, noise: 0.3}
    """, seed=5)
    one.run(15)
    two.run(15)
    assert np.array_equal(one.read("u", "activation"), two.read("u", "activation"))


def test_projections_compress_expand_and_transpose(tmp_path):
    c = build(tmp_path, """
        name: projections
        dt: 20 ms
        elements:
          x: {kind: input_port, shape: [3, 4]}
          rows: {kind: projection, mapping: [0, drop], compression: sum}
          cols: {kind: projection, mapping: [drop, 0], compression: max}
          all: {kind: projection, mapping: [drop, drop], compression: mean}
          low: {kind: projection, mapping: [drop, drop], compression: min}
          t: {kind: projection, mapping: [1, 0]}
          back: {kind: projection, mapping: [1], shape: [5, 4]}
          o1: {kind: output_port, shape: [3]}
          o2: {kind: output_port, shape: [4]}
          o3: {kind: output_port}
          o4: {kind: output_port}
          o5: {kind: output_port, shape: [4, 3]}
          o6: {kind: output_port, shape: [5, 4]}
        couplings:
          - {from: x, to: rows}
          - {from: x, to: cols}
          - {from: x, to: all}
          - {from: x, to: low}
          - {from: x, to: t}
          - {from: cols, to: back}
          - {from: rows, to: o1}
          - {from: cols, to: o2}
          - {from: all, to: o3}
          - {from: low, to: o4}
          - {from: t, to: o5}
          - {from: back, to: o6}
    """)
    x = np.arange(12.0).reshape(3, 4) - 5
    c.set_input("x", x)
    c.step()
    assert np.allclose(c.read("o1")[0], x.sum(axis=1))
    assert np.allclose(c.read("o2")[0], x.max(axis=0))
    assert c.read("o3")[0] == pytest.approx(x.mean())
    assert c.read("o4")[0] == pytest.approx(x.min())
    assert np.allclose(c.read("o5")[0], x.T)
    assert np.allclose(c.read("o6")[0], np.broadcast_to(x.max(axis=0), (5, 4)))


def test_starts_silent_outputs_zero_on_the_first_step_only(tmp_path):
    c = build(tmp_path, """
        name: silent
        dt: 20 ms
        elements:
          b: {kind: boost, amplitude: 2}
          g: {kind: gain, factor: 3, starts_silent: true}
          n: {kind: field, tau: 100 ms, resting_level: 0, sigmoid: {kind: linear}}
        couplings:
          - {from: b, to: g}
          - {from: g, to: n}
    """)
    c.step()
    assert c.read("g")[0] == 0.0 and c.read("n", "activation")[0] == 0.0
    c.step()
    assert c.read("g")[0] == 6.0 and c.read("n", "activation")[0] == pytest.approx(0.2 * 6)


def test_after_a_step_activation_and_output_describe_the_same_state(tmp_path):
    c = build(tmp_path, """
        name: agree
        dt: 10 ms
        elements:
          u: {kind: field, shape: [4], tau: 50 ms, resting_level: -1, sigmoid: {kind: exp, beta: 2}}
          g: {kind: gain, factor: 2}
          s: {kind: gauss_input, shape: [4], center: [1], sigma: [1], amplitude: 3}
        couplings: [{from: s, to: u}, {from: u, to: g}]
    """)
    for _ in range(3):
        before = c.read("u").copy()
        c.step()
        u = c.read("u", "activation")[0]
        assert np.allclose(c.read("u")[0], 1 / (1 + np.exp(-2 * u)), atol=1e-14)
        assert np.allclose(c.read("g")[0], 2 * before[0], atol=1e-14)  # a step's flow: from the state before it


def test_a_coupling_without_steps_can_start_silent(tmp_path):
    c = build(tmp_path, """
        name: silent_coupling
        dt: 20 ms
        elements:
          b: {kind: boost, amplitude: 2}
          n: {kind: field, tau: 100 ms, resting_level: 0, sigmoid: {kind: linear}}
        couplings:
          - {from: b, to: n, starts_silent: true}
    """)
    c.step()
    assert c.read("n", "activation")[0] == 0.0
    c.step()
    assert c.read("n", "activation")[0] == pytest.approx(0.2 * 2)


def test_a_projection_takes_its_output_shape_from_the_target_through_later_steps(tmp_path):
    c = build(tmp_path, """
        name: ridge
        dt: 20 ms
        elements:
          cue: {kind: gauss_input, shape: [10], center: [3], sigma: [1], amplitude: 1}
          u: {kind: field, shape: [10, 6], tau: 100 ms, resting_level: 0, sigmoid: {kind: linear}}
        couplings:
          - {from: cue, to: u, projection: {mapping: [0]}, gain: 2}
    """)
    c.step()
    u = c.read("u", "activation")[0]
    assert u.shape == (10, 6)
    assert np.allclose(u, 0.2 * 2 * c.read("cue")[0][:, None])


def test_hebbian_weights_follow_the_reward_gated_rule(tmp_path):
    c = build(tmp_path, """
        name: hebb
        dt: 20 ms
        elements:
          pre: {kind: input_port, shape: [3]}
          post: {kind: input_port, shape: [2, 2]}
          reward: {kind: input_port}
          w: {kind: hebbian, pre_shape: [3], post_shape: [2, 2], learning_rate: 5 /s}
          back: {kind: output_port, shape: [2, 2]}
          recall: {kind: output_port, shape: [3]}
        couplings:
          - {from: pre, to: w, slot: pre}
          - {from: post, to: w, slot: post}
          - {from: reward, to: w, slot: gate}
          - {from: w, to: recall}
          - {from: w, to: back, output: to_post}
    """)
    W = np.zeros((3, 2, 2))
    rng = np.random.default_rng(3)
    for k in range(40):
        pre, post, r = rng.uniform(0, 1, 3), rng.uniform(0, 1, (2, 2)), float(k % 3 != 0)
        c.set_input("pre", pre)
        c.set_input("post", post)
        c.set_input("reward", r)
        c.step()
        assert np.allclose(c.read("recall")[0], np.einsum("ixy,xy->i", W, post), atol=1e-13)  # before the update
        assert np.allclose(c.read("back")[0], np.einsum("i,ixy->xy", pre, W), atol=1e-13)
        W = W + 20 * (-0.005 * r * pre[:, None, None] * (W - post[None]))
        assert np.allclose(c.read("w", "weights")[0], W, atol=1e-13)


SPARSE_HEBBIAN = """
    name: hebb_rows
    dt: 20 ms
    elements:
      pre: {kind: input_port, shape: [6]}
      post: {kind: input_port, shape: [5]}
      w: {kind: hebbian, pre_shape: [6], post_shape: [5], learning_rate: 5 /s}
      recall: {kind: output_port, shape: [6]}
    couplings:
      - {from: pre, to: w, slot: pre}
      - {from: post, to: w, slot: post}
      - {from: w, to: recall}
"""


def _one_hot_drive(steppers, rows_of, steps=30):
    """Learn one row at a time (pre one-hot, as the paper's DMP neurons are): rows_of[b](k) is instance b's row."""
    rng = np.random.default_rng(4)
    for k in range(steps):
        post = rng.uniform(0.1, 1.0, 5)
        for c in steppers:
            pre = np.zeros((c.batch, 6))
            for b in range(c.batch):
                pre[b, rows_of[b](k)] = 1.0
            c.set_input("pre", pre)
            c.set_input("post", post)
            c.step()


def test_a_hebbian_readout_multiplies_only_rows_that_learnt_and_is_exact(tmp_path):
    c = build(tmp_path, SPARSE_HEBBIAN)
    W = np.zeros((6, 5))
    rng = np.random.default_rng(4)
    for k in range(30):
        post, row = rng.uniform(0.1, 1.0, 5), (1 if k < 15 else 3)
        pre = np.zeros(6)
        pre[row] = 1.0
        c.set_input("pre", pre)
        c.set_input("post", post)
        c.step()
        assert np.allclose(c.read("recall")[0], W @ post, atol=1e-13)
        W = W + 20 * (-0.005 * pre[:, None] * (W - post[None]))
        assert c.ns["hr_w"][0] == row + 1  # the bound covers the rows changed so far
    # weights written directly before the first step: that step counts the rows
    fresh = build(tmp_path, SPARSE_HEBBIAN)
    fresh.read("w", "weights")[0, 4] = 1.0
    fresh.set_input("post", np.full(5, 0.5))
    fresh.step()
    assert fresh.read("recall")[0][4] == pytest.approx(2.5)
    # weights written directly later: refresh_outputs() recounts the rows
    c.read("w", "weights")[0, 5] = 1.0
    c.refresh_outputs()
    c.set_input("pre", np.zeros(6))
    c.step()
    assert c.read("recall")[0][5] == pytest.approx(float(c.read("post")[0].sum()))


def test_a_hebbian_batch_equals_its_instances_alone_and_resumes(tmp_path):
    path = tmp_path / "arch.yaml"
    path.write_text(textwrap.dedent(SPARSE_HEBBIAN))
    rows = [lambda k: 0 if k < 10 else 2, lambda k: 4]
    batch = dfc.compile(str(path), batch=2)
    singles = [dfc.compile(str(path)) for _ in rows]
    _one_hot_drive([batch], rows)
    for b, single in enumerate(singles):
        _one_hot_drive([single], [rows[b]])
        assert np.array_equal(batch.read("recall")[b], single.read("recall")[0])
        assert np.array_equal(batch.read("w", "weights")[b], single.read("w", "weights")[0])
    state = singles[0].state_dict()
    resumed = dfc.compile(str(path))
    resumed.load_state_dict(state)
    for c in (singles[0], resumed):
        _one_hot_drive([c], [lambda k: 5], steps=5)
    assert np.array_equal(singles[0].read("recall"), resumed.read("recall"))


def test_resize_interpolates_cell_centres(tmp_path):
    c = build(tmp_path, """
        name: resize
        dt: 20 ms
        elements:
          x: {kind: input_port, shape: [4]}
          r: {kind: resize, shape: [8]}
          n: {kind: resize, shape: [2], method: nearest}
        couplings: [{from: x, to: r}, {from: x, to: n}]
    """)
    c.set_input("x", [0.0, 1.0, 2.0, 3.0])
    c.step()
    assert np.allclose(c.read("r")[0], [0, 0.25, 0.75, 1.25, 1.75, 2.25, 2.75, 3.0])
    assert np.allclose(c.read("n")[0], [1.0, 3.0])


def test_regressions_found_by_the_cosivina_importer(tmp_path):
    """A silent sum element, a product fed by a coupling with a step, a correlated-noise field."""
    text = """
        name: regressions
        dt: 20 ms
        elements:
          b: {kind: boost, amplitude: 1}
          s: {kind: sum, starts_silent: true}
          u: {kind: field, tau: 200 ms, resting_level: 0, sigmoid: {kind: linear}}
          a3: {kind: boost, amplitude: 2, shape: [3]}
          b3: {kind: boost, amplitude: 3, shape: [3]}
          p: {kind: product}
          w: {kind: field, shape: [3], tau: 200 ms, resting_level: 0, sigmoid: {kind: linear}}
          nz: {kind: field, shape: [30], tau: 100 ms, resting_level: -1, noise: {strength: 0.5, kernel: {kind: gauss, sigma: 2}}}
        couplings:
          - {from: b, to: s}
          - {from: s, to: u}
          - {from: a3, to: p, gain: 1}
          - {from: b3, to: p}
          - {from: p, to: w}
    """
    path = tmp_path / "r.yaml"
    path.write_text(textwrap.dedent(text))
    network = dfc.network(str(path))
    compiled = dfc.compile(network, seed=3)
    reference = dfc.ReferenceInterpreter(network, seed=3)
    compiled.step()
    reference.step()
    assert compiled.read("u", "activation")[0] == 0.0 == reference.read("u", "activation")[0]  # silent first step
    for _ in range(5):
        compiled.step()
        reference.step()
    assert compiled.read("p")[0] == pytest.approx([6.0, 6.0, 6.0])
    for name in ("u", "w", "nz"):
        assert np.abs(compiled.read(name, "activation") - reference.read(name, "activation")).max() < 1e-12, name
    assert np.std(compiled.read("nz", "activation")) > 0
