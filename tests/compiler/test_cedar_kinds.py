"""The element kinds of Cedar's step library (docs/language.md): ``transfer_function`` (out = f(x), Cedar's
TransferFunction), ``flip`` (out[i] = x[n - 1 - i] along the flipped axes, Cedar's Flip) and ``box_input``
(amplitude on a box, reference elsewhere, Cedar's BoxInput), each on a case
computed by hand, the compiled NumPy step and the reference interpreter equal (1e-12, float64), the C step
bit-identical to the NumPy step, and both held to dfc.semantics.cedar."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from test_native import _assert_identical, _drive_both

import dfc
from dfc.graph.network import build_network
from dfc.lang.diagnostics import DiagnosticError
from dfc.reference import ReferenceInterpreter
from dfc.semantics.cedar.elementwise import flip, transfer_function
from dfc.semantics.cedar.sources import box_input

X = np.array([[0.0, 1.0, 2.0], [-1.0, 0.5, 3.0]])
SIGMOIDS = [
    {"kind": "abs", "beta": 2.0, "threshold": 0.5},
    {"kind": "exp", "beta": 4.0, "threshold": -0.5},
    {"kind": "heaviside", "threshold": 0.5},
    {"kind": "relu", "beta": 0.5, "threshold": 0.2},
    {"kind": "linear", "factor": 2.0, "offset": -1.0},
]


def _network(tmp_path, elements: dict, couplings: list):
    data = {"name": "t", "dt": "10 ms", "elements": {"port": {"kind": "input_port", "shape": [2, 3]}, **elements}, "couplings": couplings}
    path = tmp_path / "t.yaml"
    path.write_text(yaml.safe_dump(data))
    return build_network(dfc.load(path))


def _both(network, x: np.ndarray):
    compiled, reference = dfc.compile(network, native=False), ReferenceInterpreter(network)
    for s in (compiled, reference):
        s.set_input("port", x)
        s.step()
    return compiled, reference


def test_transfer_function_abs_by_hand(tmp_path):
    # f(x) = 0.5 (1 + b (x - t) / (1 + b |x - t|)), b = 2, t = 0.5
    net = _network(tmp_path, {"tf": {"kind": "transfer_function", "sigmoid": SIGMOIDS[0]}}, [{"from": "port", "to": "tf"}])
    compiled, reference = _both(net, X)
    by_hand = np.array([[0.25, 0.75, 0.875], [0.125, 0.5, 11 / 12]])
    assert np.abs(compiled.read("tf")[0] - by_hand).max() <= 1e-12
    assert np.abs(reference.read("tf")[0] - by_hand).max() <= 1e-12


@pytest.mark.parametrize("sigmoid", SIGMOIDS, ids=lambda s: s["kind"])
def test_transfer_function_equals_cedars_for_every_sigmoid(tmp_path, sigmoid):
    net = _network(tmp_path, {"tf": {"kind": "transfer_function", "sigmoid": sigmoid}}, [{"from": "port", "to": "tf"}])
    compiled, reference = _both(net, X)
    expected = transfer_function(X, net.nodes["tf"].spec.sigmoid)
    assert np.abs(compiled.read("tf")[0] - expected).max() <= 1e-12
    assert np.abs(reference.read("tf")[0] - expected).max() <= 1e-12


def test_a_zero_input_gives_f_of_zero_not_zero(tmp_path):
    # the zero guards of the other processing steps must not skip a transfer function: abs(0) = 0.5
    net = _network(tmp_path, {"tf": {"kind": "transfer_function"}}, [{"from": "port", "to": "tf"}])
    compiled, reference = _both(net, np.zeros((2, 3)))
    assert np.array_equal(compiled.read("tf")[0], np.full((2, 3), 0.5))
    assert np.array_equal(reference.read("tf")[0], np.full((2, 3), 0.5))


@pytest.mark.parametrize("flipped,by_hand", [
    ([True, False], [[-1.0, 0.5, 3.0], [0.0, 1.0, 2.0]]),
    ([False, True], [[2.0, 1.0, 0.0], [3.0, 0.5, -1.0]]),
    ([True], [[3.0, 0.5, -1.0], [2.0, 1.0, 0.0]]),
    ([False], X.tolist()),
])
def test_flip_by_hand(tmp_path, flipped, by_hand):
    net = _network(tmp_path, {"fl": {"kind": "flip", "flipped": flipped}}, [{"from": "port", "to": "fl"}])
    compiled, reference = _both(net, X)
    assert np.array_equal(compiled.read("fl")[0], np.array(by_hand))
    assert np.array_equal(reference.read("fl")[0], np.array(by_hand))
    assert np.array_equal(flip(X, flipped * (2 if len(flipped) == 1 else 1)), np.array(by_hand))


def test_flip_needs_one_flag_or_one_per_dimension(tmp_path):
    with pytest.raises(DiagnosticError, match="3 `flipped` value"):
        _network(tmp_path, {"fl": {"kind": "flip", "flipped": [True, False, True]}}, [{"from": "port", "to": "fl"}])


def test_box_input_by_hand(tmp_path):
    boxes = {
        "bx": {"kind": "box_input", "shape": [3, 5], "widths": [2, 10], "left_bounds": [1, 3], "amplitude": 2.0, "reference": -1.0},
        "b1": {"kind": "box_input", "shape": [4], "widths": 2, "left_bounds": 4, "amplitude": 2.0},  # left bound at the size: no box
        "b2": {"kind": "box_input", "shape": [6], "widths": 3},
    }
    compiled, reference = _both(_network(tmp_path, boxes, []), X)
    by_hand = {"bx": [[-1, -1, -1, -1, -1], [-1, -1, -1, 2, 2], [-1, -1, -1, 2, 2]], "b1": [0, 0, 0, 0], "b2": [1, 1, 1, 0, 0, 0]}
    for name, want in by_hand.items():
        assert np.array_equal(compiled.read(name)[0], np.array(want, float)), name
        assert np.array_equal(reference.read(name)[0], np.array(want, float)), name
    assert np.array_equal(box_input([3, 5], 2.0, -1.0, [2, 10], [1, 3]), np.array(by_hand["bx"], float))


CHAIN = {  # the three kinds between a port and a field, summed into its input and added straight into it
    "tf": {"kind": "transfer_function", "sigmoid": SIGMOIDS[1]},
    "fl": {"kind": "flip", "flipped": [True, True]},
    "fl2": {"kind": "flip", "flipped": [False, True]},
    "u": {"kind": "field", "shape": [2, 3], "tau": "100 ms", "resting_level": -1.0, "noise": 0.0},
    "bx": {"kind": "box_input", "shape": [2, 3], "widths": [1, 2], "left_bounds": [1, 0], "amplitude": 0.7},
}
CHAIN_COUPLINGS = [{"from": "bx", "to": "u"}, {"from": "bx", "to": "tf"}, {"from": "port", "to": "tf"}, {"from": "port", "to": "fl"}, {"from": "tf", "to": "fl2"}, {"from": "fl", "to": "u"}, {"from": "fl2", "to": "u"}]


def test_a_chain_of_both_kinds_equals_the_reference_over_many_steps(tmp_path):
    net = _network(tmp_path, CHAIN, CHAIN_COUPLINGS)
    compiled, reference = dfc.compile(net, native=False, batch=2, seeds=[1, 2]), ReferenceInterpreter(net, batch=2, seeds=[1, 2])
    rng = np.random.default_rng(0)
    for i in range(30):
        x = rng.uniform(-1, 2, (2, 2, 3)) if i % 3 else np.zeros((2, 2, 3))
        for s in (compiled, reference):
            s.set_input("port", x)
            s.step()
        for e in CHAIN:
            assert np.abs(compiled.read(e) - reference.read(e)).max() <= 1e-12, e


@pytest.mark.parametrize("batch", [1, 2])
def test_the_c_step_is_bit_identical_to_the_numpy_step(tmp_path, batch):
    net = _network(tmp_path, CHAIN, CHAIN_COUPLINGS)
    native, plain = _drive_both(net, steps=20, batch=batch, seeds=[3, 4][:batch])
    _assert_identical(native, plain)
    assert native.native.kernels > 0
