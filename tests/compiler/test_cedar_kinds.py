"""The element kinds of Cedar's step library (docs/language.md): ``transfer_function`` (out = f(x), Cedar's
TransferFunction), ``flip`` (out[i] = x[n - 1 - i] along the flipped axes, Cedar's Flip), ``box_input``
(amplitude on a box, reference elsewhere, Cedar's BoxInput), ``matrix_slice`` (a sub-block, Cedar's MatrixSlice
with both anchors), ``threshold``, ``normalization``, ``remove_mean`` and ``const_vector`` (Cedar's Threshold,
Normalization, RemoveMean, ConstVector) ``spatial_template`` (Cedar's SpatialTemplate) and ``space_to_rate_code`` (Cedar's SpaceToRateCode: its
sub-steps, the jump to the fixed point, no peak) ``scalars_to_vector`` (Cedar's ScalarsToVector) ``rate_to_space_code`` (Cedar's RateMatrixToSpaceCode) and ``scalar_division`` (Cedar's ScalarDivision), ``resize``'s cv::resize methods (held to cv2.resize itself) and Cedar's N-D linear mapping, ``kernel_convolution``
(Cedar's Convolution by its `kernel` input), the older ``spatial_template`` variant, ``norm``, ``sine`` and ``switch``
(Cedar's Norm, SinusDynamics and Switch), each on a case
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
from dfc.semantics.cedar.convolution_input import convolve_with_kernel
from dfc.semantics.cedar.elementwise import flip, normalization, remove_mean, threshold, transfer_function
from dfc.semantics.cedar.rate_code import ramp as cedar_ramp
from dfc.semantics.cedar.rate_code import rate_matrix_to_space_code, space_to_rate_step
from dfc.semantics.cedar.resize import nd_linear as cedar_nd_linear
from dfc.semantics.cedar.slicing import matrix_slice, scalars_to_vector
from dfc.semantics.cedar.sources import box_input, spatial_template
from dfc.semantics.cedar.utilities import norm as cedar_norm
from dfc.semantics.cedar.utilities import switch as cedar_switch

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


def test_matrix_slice_by_hand(tmp_path):
    slices = {
        "ab": {"kind": "matrix_slice", "lower": [1, 0], "upper": [2, 2]},  # absolute: [1, 2) x [0, 2)
        "sw": {"kind": "matrix_slice", "lower": [0, 2], "upper": [2, 0]},  # swapped: [0, 2) x [0, 2)
        "eq": {"kind": "matrix_slice", "lower": [1, 3], "upper": [1, 3]},  # empty ranges grow by one: [1, 2) x [2, 3)
        "ce": {"kind": "matrix_slice", "lower": [0, 0], "upper": [2, 1], "anchor": "center"},  # rows 1 - 1 .. 1 + 1, cols 1 - 1 .. 1 + 0
        "cl": {"kind": "matrix_slice", "lower": [0, 1], "upper": [9, 9]},  # clamped to the size
        "sq": {"kind": "matrix_slice", "lower": [1, 0], "upper": [2, 3], "squeeze": True},  # row 1 as a vector
        "pt": {"kind": "matrix_slice", "lower": [1, 2], "upper": [2, 3], "squeeze": True},  # one cell: 0-D
    }
    net = _network(tmp_path, slices, [{"from": "port", "to": name} for name in slices])
    compiled, reference = _both(net, X)
    by_hand = {"ab": [[-1.0, 0.5]], "sw": [[0.0, 1.0], [-1.0, 0.5]], "eq": [[3.0]], "ce": [[0.0], [-1.0]], "cl": [[1.0, 2.0], [0.5, 3.0]], "sq": [-1.0, 0.5, 3.0], "pt": 3.0}
    for name, want in by_hand.items():
        want = np.array(want)
        assert net.nodes[name].shape == want.shape, name
        assert np.array_equal(compiled.read(name)[0], want) and np.array_equal(reference.read(name)[0], want), name
        cut = matrix_slice(X, slices[name]["lower"], slices[name]["upper"], slices[name].get("anchor", "absolute").capitalize())
        assert np.array_equal(cut.reshape(want.shape), want), name


def test_matrix_slice_needs_one_range_per_dimension_and_some_cells(tmp_path):
    with pytest.raises(DiagnosticError, match="1 `lower`/`upper` value"):
        _network(tmp_path, {"sl": {"kind": "matrix_slice", "lower": [0], "upper": [1]}}, [{"from": "port", "to": "sl"}])
    with pytest.raises(DiagnosticError, match="cuts no cells"):
        _network(tmp_path, {"sl": {"kind": "matrix_slice", "lower": [5, 0], "upper": [7, 1]}}, [{"from": "port", "to": "sl"}])
    with pytest.raises(DiagnosticError, match="takes one"):
        _network(tmp_path, {"sl": {"kind": "matrix_slice", "lower": [0, 0], "upper": [1, 1]}}, [{"from": "port", "to": "sl"}, {"from": "port", "to": "sl", "gain": 2}])


def test_threshold_normalization_remove_mean_and_const_vector_by_hand(tmp_path):
    steps = {
        "both": {"kind": "threshold", "lower": 0.5, "upper": 2.0},
        "low": {"kind": "threshold", "lower": 0.5},
        "high": {"kind": "threshold", "lower": None, "upper": 0.5},
        "none": {"kind": "threshold", "lower": None},
        "l2": {"kind": "normalization"},
        "l1": {"kind": "normalization", "norm": "l1"},
        "inf": {"kind": "normalization", "norm": "inf"},
        "rows": {"kind": "normalization", "norm": "l1", "along": 1},
        "rm": {"kind": "remove_mean"},
        "cv": {"kind": "const_vector", "values": [1.0, -2.0, 0.5]},
    }
    net = _network(tmp_path, steps, [{"from": "port", "to": name} for name in steps if name != "cv"])
    compiled, reference = _both(net, X)
    by_hand = {
        "both": [[0, 1, 1], [0, 0, 0]], "low": [[0, 1, 1], [0, 0, 1]], "high": [[1, 0, 0], [1, 1, 0]], "none": X,
        "l2": X / np.sqrt(15.25), "l1": X / 7.5, "inf": X / 3.0, "rows": X / np.array([[3.0], [4.5]]), "rm": X - 5.5 / 6, "cv": [1.0, -2.0, 0.5],
    }
    for name, want in by_hand.items():
        assert np.abs(compiled.read(name)[0] - np.array(want, float)).max() <= 1e-15, name
        assert np.abs(reference.read(name)[0] - np.array(want, float)).max() <= 1e-15, name
    assert np.array_equal(threshold(X, 0.5, 2.0), np.array(by_hand["both"], float)) and np.abs(normalization(X, "L1Norm") - X / 7.5).max() <= 1e-15
    assert np.abs(remove_mean(X) - by_hand["rm"]).max() <= 1e-15
    compiled.set_input("port", np.zeros((2, 3)))  # a zero norm counts as 1
    compiled.step()
    assert np.array_equal(compiled.read("l2")[0], np.zeros((2, 3))) and np.array_equal(compiled.read("high")[0], np.ones((2, 3)))


def test_normalization_along_one_dimension_of_a_3d_input_is_cedars(tmp_path):
    x = np.random.default_rng(5).normal(size=(2, 3, 4))
    data = {"name": "t", "dt": "10 ms", "elements": {"port": {"kind": "input_port", "shape": [2, 3, 4]}, "n": {"kind": "normalization", "along": 2}}, "couplings": [{"from": "port", "to": "n"}]}
    (tmp_path / "t.yaml").write_text(yaml.safe_dump(data))
    net = build_network(dfc.load(tmp_path / "t.yaml"))
    compiled, reference = _both(net, x)
    want = normalization(x, "L2Norm", [False, False, True])
    assert np.abs(compiled.read("n")[0] - want).max() <= 1e-12 and np.abs(reference.read("n")[0] - want).max() <= 1e-12
    with pytest.raises(DiagnosticError, match="along dimension 2, but its input has shape \\[2, 3\\]"):
        _network(tmp_path, {"n": {"kind": "normalization", "along": 2}}, [{"from": "port", "to": "n"}])


def test_spatial_template_by_hand(tmp_path):
    # a 3 x 3 template pointing along the rows (mu_theta 0): cell (2, 1) is x = 1, y = 0, theta 0, r = ln 1 = 0
    net = _network(tmp_path, {"st": {"kind": "spatial_template", "shape": [3, 3], "mu_theta": 0.0, "sigma_theta": 0.5, "mu_r": 0.0, "sigma_r": 2.0}}, [])
    compiled, reference = _both(net, X)
    r2 = np.log(np.sqrt(2.0))
    diagonal = np.exp(-0.5 * (np.pi / 4) ** 2 / 0.25 - 0.5 * r2**2 / 4)  # x = 1, y = +-1: theta = +-pi/4, r = ln sqrt 2
    side = np.exp(-0.5 * (np.pi / 2) ** 2 / 0.25)  # x = 0, y = +-1: theta = +-pi/2
    back = np.exp(-0.5 * np.pi**2 / 0.25)  # x = -1, y = 0: theta = pi (wrapped into (-pi, pi])
    back_diagonal = np.exp(-0.5 * (3 * np.pi / 4) ** 2 / 0.25 - 0.5 * r2**2 / 4)
    want = np.array([[back_diagonal, back, back_diagonal], [side, 0.0, side], [diagonal, 1.0, diagonal]])
    for s in (compiled, reference):
        assert np.abs(s.read("st")[0] - want).max() <= 1e-15
    assert np.abs(spatial_template(3, 3, 0.0, 0.5, 0.0, 2.0) - want).max() <= 1e-15


def test_the_older_spatial_template_variant_by_hand(tmp_path):
    # gaussian_sigmoid, 3 x 3, linear f(x) = x, w = 0.5: cell (2, 1) is x = 1, y = 0: g = 1, out = 0.5 + 0.5 f(1) = 1
    element = {"kind": "spatial_template", "shape": [3, 3], "variant": "gaussian_sigmoid", "sigma_theta": 0.5, "mu_r": 0.0, "sigma_r": 1.0,
               "sigmoid_weight": 0.5, "sigmoid": {"kind": "linear", "factor": 1.0, "offset": 0.0}}
    compiled, reference = _both(_network(tmp_path, {"st": element, "si": element | {"invert_sides": True}}, []), X)
    back = 0.5 * np.exp(-0.5 * np.pi**2 / 0.25) - 0.5  # x = -1: theta = pi, out = 0.5 g - 0.5
    for s in (compiled, reference):
        assert s.read("st")[0][2, 1] == 1.0 and abs(s.read("st")[0][0, 1] - back) <= 1e-15 and s.read("st")[0][1, 1] == 0.0
        assert s.read("si")[0][0, 1] == 1.0 and abs(s.read("si")[0][2, 1] - back) <= 1e-15
    with pytest.raises(DiagnosticError, match="has no `mu_theta`"):
        _network(tmp_path, {"st": element | {"mu_theta": 1.0}}, [])


def _rate_code(tmp_path, **params):
    data = {"name": "t", "dt": "20 ms", "elements": {"port": {"kind": "input_port", "shape": [11]},
            "r": {"kind": "space_to_rate_code", "size": 11, "tau": "100 ms", "lower": 0, "upper": 10, **params}}, "couplings": [{"from": "port", "to": "r"}]}
    (tmp_path / "r.yaml").write_text(yaml.safe_dump(data))
    net = build_network(dfc.load(tmp_path / "r.yaml"))
    return dfc.compile(net, native=False), ReferenceInterpreter(net)


def test_space_to_rate_code_by_hand(tmp_path):
    # one cell at position 7: s = 1, o = 7, dt/tau s = 0.2 < 2: x <- x + 0.2 (7 - x) = 1.4, 2.52, 3.416
    peak = np.zeros(11)
    peak[7] = 1.0
    for s in _rate_code(tmp_path):
        got = []
        for _ in range(3):
            s.set_input("port", peak)
            s.step()
            got.append(float(s.read("r")[0]))
        assert np.abs(np.array(got) - [1.4, 2.52, 3.416]).max() <= 1e-12
        # s = 100: unstable for one Euler step (dt/tau s = 20), so h = tau/s = 1 ms: v = 0, the fixed point 7 at once
        s.set_input("port", 100 * peak)
        s.step()
        assert abs(float(s.read("r")[0]) - 7.0) <= 1e-12
        s.set_input("port", np.zeros(11))  # no peak: s = 0, the state holds
        s.step()
        assert abs(float(s.read("r")[0]) - 7.0) <= 1e-12
    for no_peak, want in (("zero", 0.0), ("nan", np.nan)):
        for s in _rate_code(tmp_path, jump=True, no_peak=no_peak):
            s.set_input("port", 2 * peak + np.eye(11)[3])  # o / s = (14 + 3) / 3
            s.step()
            assert abs(float(s.read("r")[0]) - 17 / 3) <= 1e-12
            s.set_input("port", np.zeros(11))
            s.step()
            assert np.array_equal(s.read("r")[0], want, equal_nan=True)


def test_cedars_ramp_accumulates_its_step():
    assert np.abs(cedar_ramp(50, 0.0, 49.0) - np.arange(50.0)).max() == 0.0
    positions = cedar_ramp(4, 0.0, 1.0)
    assert positions[0] == 0.0 and abs(positions[-1] - 1.0) <= 1e-15 and space_to_rate_step(0.0, np.ones(4), positions, 10.0, 100.0) == 0.1 * positions.sum()


def test_scalars_to_vector_by_hand(tmp_path):
    steps = {
        "n": {"kind": "field", "tau": "10 ms", "resting_level": 2.0, "sigmoid": {"kind": "linear", "factor": 1.0, "offset": 0.0}},
        "sv": {"kind": "scalars_to_vector", "size": 4},
        "one": {"kind": "scalars_to_vector", "size": 1},
        "b": {"kind": "boost", "amplitude": -1.5},
    }
    couplings = [{"from": "b", "to": "sv", "slot": "scalar_3"}, {"from": "n", "to": "sv"}, {"from": "b", "to": "one"}, {"from": "n", "to": "sv", "slot": "scalar_1", "gain": 0.5}]
    net = _network(tmp_path, steps, couplings)
    compiled, reference = _both(net, X)
    for s in (compiled, reference):
        assert np.array_equal(s.read("sv")[0], [2.0, 1.0, 0.0, -1.5]) and s.read("one")[0] == -1.5
    assert scalars_to_vector([2.0, 1.0, None, -1.5]).tolist() == [2.0, 1.0, 0.0, -1.5]
    with pytest.raises(DiagnosticError, match="slot `scalar_4`"):
        _network(tmp_path, {"sv": {"kind": "scalars_to_vector", "size": 4}, "b": {"kind": "boost", "amplitude": 1.0}}, [{"from": "b", "to": "sv", "slot": "scalar_4"}])


def test_rate_to_space_code_by_hand(tmp_path):
    # t = (x + 1) / 2 over 5 bins: x = -1 -> bin 0, 0 -> 2, 0.49 -> floor(0.745 * 4 + 0.5) = 3, 1 -> 4, 1.5 and -1.1 -> none
    x = np.array([[-1.0, 0.0, 0.49], [1.0, 1.5, -1.1]])
    steps = {"r": {"kind": "rate_to_space_code", "bins": 5, "lower": -1, "upper": 1}, "rv": {"kind": "rate_to_space_code", "bins": 5, "lower": -1, "upper": 1},
             "b": {"kind": "boost", "amplitude": 2.0}}
    net = _network(tmp_path, steps, [{"from": "port", "to": "r"}, {"from": "port", "to": "rv"}, {"from": "b", "to": "rv", "slot": "values"}])
    compiled, reference = _both(net, x)
    want = np.zeros((2, 3, 5))
    for (i, j), k in {(0, 0): 0, (0, 1): 2, (0, 2): 3, (1, 0): 4}.items():
        want[i, j, k] = 1.0
    for s in (compiled, reference):
        assert np.array_equal(s.read("r")[0], want) and np.array_equal(s.read("rv")[0], 2 * want)
    assert np.array_equal(rate_matrix_to_space_code(x, -1.0, 1.0, 5), want)
    with pytest.raises(DiagnosticError, match="both 1"):
        _network(tmp_path, {"r": {"kind": "rate_to_space_code", "lower": 1, "upper": 1}}, [{"from": "port", "to": "r"}])


def test_scalar_division_by_hand(tmp_path):
    steps = {"q": {"kind": "scalar_division"}, "q0": {"kind": "scalar_division", "replacement": 0.25}, "qn": {"kind": "scalar_division"},
             "d": {"kind": "boost", "amplitude": -2.0}, "tiny": {"kind": "boost", "amplitude": 1e-8}}
    couplings = [{"from": "port", "to": "q"}, {"from": "d", "to": "q", "slot": "divisor"}, {"from": "port", "to": "q0"}, {"from": "tiny", "to": "q0", "slot": "divisor"},
                 {"from": "port", "to": "qn"}]  # no divisor: 0, replaced by 1e-6
    compiled, reference = _both(_network(tmp_path, steps, couplings), X)
    for s in (compiled, reference):
        assert np.abs(s.read("q")[0] + X / 2).max() <= 1e-15 and np.abs(s.read("q0")[0] - 4 * X).max() <= 1e-15
        assert np.abs(s.read("qn")[0] - X / 1e-6).max() <= 1e-6


def test_norm_sine_and_switch_by_hand(tmp_path):
    # ||X|| = sqrt(0 + 1 + 4 + 1 + 0.25 + 9) = sqrt(15.25); Switch: g a + (1 - g) b, binary: sign(g)
    steps = {"n": {"kind": "norm"}, "s": {"kind": "sine", "factor": -2.0}, "w": {"kind": "switch"}, "wb": {"kind": "switch", "binary": True},
             "w0": {"kind": "switch"}, "g": {"kind": "boost", "amplitude": 0.25}, "gn": {"kind": "boost", "amplitude": -3.0}, "z": {"kind": "gain", "factor": 2.0}}
    couplings = [{"from": "port", "to": "n"}, {"from": "port", "to": "s"}, {"from": "port", "to": "z"},
                 {"from": "port", "to": "w"}, {"from": "z", "to": "w", "slot": "other"}, {"from": "g", "to": "w", "slot": "factor"},
                 {"from": "port", "to": "wb"}, {"from": "n", "to": "wb", "slot": "other"}, {"from": "gn", "to": "wb", "slot": "factor"},
                 {"from": "port", "to": "w0"}, {"from": "z", "to": "w0", "slot": "other"}]  # no factor: g = 0, the `other` input
    compiled, reference = _both(_network(tmp_path, steps, couplings), X)
    for s in (compiled, reference):
        assert s.read("n").shape == (1,) and abs(s.read("n")[0] - np.sqrt(15.25)) <= 1e-15
        assert np.abs(s.read("s")[0] + 2 * np.sin(X)).max() <= 1e-15
        assert np.abs(s.read("w")[0] - 1.75 * X).max() <= 1e-15  # 0.25 X + 0.75 (2 X)
        assert np.abs(s.read("wb")[0] - (2 * np.sqrt(15.25) - X)).max() <= 1e-14  # sign(-3) = -1: -X + 2 ||X||
        assert np.array_equal(s.read("w0")[0], 2 * X)
    assert np.array_equal(cedar_switch(X, 2 * X, 0.25), 1.75 * X) and float(cedar_norm(X)) == np.sqrt(15.25)


def test_a_norm_takes_one_coupling(tmp_path):
    with pytest.raises(DiagnosticError, match="a norm takes one"):
        _network(tmp_path, {"n": {"kind": "norm"}}, [{"from": "port", "to": "n"}, {"from": "port", "to": "n", "gain": 2.0}])


RESIZE_CASES = [((10,), (7,)), ((9,), (23,)), ((12,), (6,)), ((3,), (8,)), ((7, 9), (3, 4)), ((6, 8), (13, 11)), ((12, 12), (6, 6)), ((5, 8), (11, 3)), ((9, 1), (4, 1))]
CV_FLAGS = {"linear": "INTER_LINEAR", "opencv_nearest": "INTER_NEAREST", "opencv_area": "INTER_AREA", "opencv_cubic": "INTER_CUBIC", "opencv_lanczos4": "INTER_LANCZOS4"}
CV_TOLERANCE = {"linear": 1e-6, "opencv_nearest": 0.0, "opencv_area": 1e-6, "opencv_cubic": 1e-5, "opencv_lanczos4": 1e-5}  # OpenCV's float32 weights


def _resize_network(tmp_path, in_shape, out_shape, method):
    data = {"name": "t", "dt": "10 ms", "elements": {"port": {"kind": "input_port", "shape": list(in_shape)}, "rz": {"kind": "resize", "shape": list(out_shape), "method": method}},
            "couplings": [{"from": "port", "to": "rz"}]}
    (tmp_path / "rz.yaml").write_text(yaml.safe_dump(data))
    return build_network(dfc.load(tmp_path / "rz.yaml"))


@pytest.mark.parametrize("method", list(CV_FLAGS))
@pytest.mark.parametrize(("in_shape", "out_shape"), RESIZE_CASES, ids=[f"{a}->{b}" for a, b in RESIZE_CASES])
def test_the_compiled_resize_is_opencvs(tmp_path, method, in_shape, out_shape):
    """The generated step of every cv::resize interpolation against OpenCV's own cv2.resize (1-D as Cedar's N x 1
    column), the reference interpreter against the step to 1e-12."""
    cv2 = pytest.importorskip("cv2")
    x = np.random.default_rng(sum(in_shape) + 10 * out_shape[0]).standard_normal(in_shape)
    compiled, reference = _both(_resize_network(tmp_path, in_shape, out_shape, method), x)
    flag = getattr(cv2, CV_FLAGS[method])
    if len(in_shape) == 1:
        want = cv2.resize(x.reshape(-1, 1), (1, out_shape[0]), interpolation=flag).reshape(out_shape)
    else:
        want = cv2.resize(x, (out_shape[1], out_shape[0]), interpolation=flag)
    got = compiled.read("rz")[0]
    assert got.shape == tuple(out_shape)
    assert np.abs(got - want).max() <= CV_TOLERANCE[method]
    assert np.abs(reference.read("rz")[0] - got).max() <= 1e-12


@pytest.mark.parametrize(("in_shape", "out_shape"), [((4, 5, 6), (7, 3, 6)), ((3, 3, 3), (2, 5, 4)), ((10,), (4,)), ((6, 4), (3, 9))])
def test_the_compiled_cedar_nd_linear_is_cedars(tmp_path, in_shape, out_shape):
    x = np.random.default_rng(3).standard_normal(in_shape)
    compiled, reference = _both(_resize_network(tmp_path, in_shape, out_shape, "cedar_nd_linear"), x)
    want = cedar_nd_linear(x, out_shape)
    assert np.abs(compiled.read("rz")[0] - want).max() <= 1e-12 and np.abs(reference.read("rz")[0] - want).max() <= 1e-12


def test_cedar_nd_linear_by_hand(tmp_path):
    # 3 -> 2 cells: s = t·3/2 = 0, 1.5; lo = 0, 1; hi = 0, 2; d = 0, 0.5: lo weighted d, hi 1 - d
    x = np.array([1.0, 2.0, 4.0])
    compiled, reference = _both(_resize_network(tmp_path, (3,), (2,), "cedar_nd_linear"), x)
    for s in (compiled, reference):
        assert np.abs(s.read("rz")[0] - [1.0, 0.5 * 2.0 + 0.5 * 4.0]).max() <= 1e-15


def test_resize_methods_and_their_dimensions(tmp_path):
    with pytest.raises(DiagnosticError, match="`opencv_area` resize resamples 1 or 2 dimensions, not 3"):
        _resize_network(tmp_path, (2, 3, 4), (2, 3, 5), "opencv_area")
    assert _resize_network(tmp_path, (2, 3, 4), (2, 3, 5), "cedar_nd_linear").nodes["rz"].shape == (2, 3, 5)


def test_kernel_convolution_by_hand(tmp_path):
    # x (2 x 3) by the 1 x 2 kernel [1, 10]: even, its cell (2 - 1) // 2 = 0 over the output cell: out[i, j] = x[i, j] + 10 x[i, j - 1]
    elements = {"kp": {"kind": "input_port", "shape": [1, 2]}, "kz": {"kind": "input_port"},
                "kc": {"kind": "kernel_convolution", "kernel_shape": [1, 2]}, "ka": {"kind": "kernel_convolution", "kernel_shape": [1, 2], "alternate_even_centre": True},
                "kw": {"kind": "kernel_convolution", "kernel_shape": [1, 2], "border": "cyclic"}, "k0": {"kind": "kernel_convolution", "kernel_shape": []}}
    couplings = [{"from": "port", "to": k} for k in ("kc", "ka", "kw", "k0")] + [{"from": "kp", "to": k, "slot": "kernel"} for k in ("kc", "ka", "kw")] + [{"from": "kz", "to": "k0", "slot": "kernel"}]
    net = _network(tmp_path, elements, couplings)
    compiled, reference = dfc.compile(net, native=False), ReferenceInterpreter(net)
    for s in (compiled, reference):
        s.set_input("port", X)
        s.set_input("kp", np.array([[1.0, 10.0]]))
        s.set_input("kz", np.array(-2.0))
        s.step()
        assert np.array_equal(s.read("kc")[0], [[0.0, 1.0, 12.0], [-1.0, -9.5, 8.0]])
        assert np.array_equal(s.read("ka")[0], [[1.0, 12.0, 20.0], [-9.5, 8.0, 30.0]])  # cell 1 over the output: x[i, j + 1] + 10 x[i, j]
        assert np.array_equal(s.read("kw")[0], [[20.0, 1.0, 12.0], [29.0, -9.5, 8.0]])  # x[i, -1] wraps to x[i, 2]
        assert np.array_equal(s.read("k0")[0], -2.0 * X)
    for name, border, alternate in (("kc", "zero", False), ("ka", "zero", True), ("kw", "cyclic", False)):
        assert np.abs(compiled.read(name)[0] - convolve_with_kernel(X, np.array([[1.0, 10.0]]), border, alternate)).max() <= 1e-15


@pytest.mark.parametrize("border", ["zero", "cyclic", "reflect", "replicate"])
@pytest.mark.parametrize(("shape", "kernel_shape"), [((7,), (3,)), ((6,), (4,)), ((3,), (5,)), ((5, 6), (3, 2)), ((4, 3), (5, 3)), ((2, 3), (5, 7))])
def test_kernel_convolution_equals_cedars(tmp_path, border, shape, kernel_shape):
    data = {"name": "t", "dt": "10 ms", "elements": {"x": {"kind": "input_port", "shape": list(shape)}, "k": {"kind": "input_port", "shape": list(kernel_shape)},
            "kc": {"kind": "kernel_convolution", "kernel_shape": list(kernel_shape), "border": border, "alternate_even_centre": len(shape) == 2}},
            "couplings": [{"from": "x", "to": "kc"}, {"from": "k", "to": "kc", "slot": "kernel"}]}
    (tmp_path / "k.yaml").write_text(yaml.safe_dump(data))
    net = build_network(dfc.load(tmp_path / "k.yaml"))
    rng = np.random.default_rng(len(shape) + sum(kernel_shape))
    x, k = rng.standard_normal(shape), rng.standard_normal(kernel_shape)
    try:
        want = convolve_with_kernel(x, k, border, len(shape) == 2)
    except ValueError:  # a fold Cedar's OpenCV range rejects
        return
    compiled, reference = dfc.compile(net, native=False), ReferenceInterpreter(net)
    for s in (compiled, reference):
        s.set_input("x", x)
        s.set_input("k", k)
        s.step()
        assert np.abs(s.read("kc")[0] - want).max() <= 1e-12


def test_kernel_convolution_needs_the_inputs_dimensionality(tmp_path):
    with pytest.raises(DiagnosticError, match="by a kernel of shape \\[3\\]: the kernel has the input's dimensionality"):
        _network(tmp_path, {"kc": {"kind": "kernel_convolution", "kernel_shape": [3]}}, [{"from": "port", "to": "kc"}])
    with pytest.raises(DiagnosticError, match="Cedar folds the first and fails on the second"):  # rows folded (3 > 2), columns 3 cells short
        _network(tmp_path, {"k": {"kind": "input_port", "shape": [3, 1]}, "kc": {"kind": "kernel_convolution", "kernel_shape": [3, 1], "border": "cyclic"}},
                 [{"from": "port", "to": "kc"}, {"from": "k", "to": "kc", "slot": "kernel"}])
    with pytest.raises(DiagnosticError, match="expects shape \\[1, 3\\]"):
        _network(tmp_path, {"kc": {"kind": "kernel_convolution", "kernel_shape": [1, 3]}}, [{"from": "port", "to": "kc"}, {"from": "port", "to": "kc", "slot": "kernel"}])


CHAIN = {  # the kinds between a port and two fields, summed into their inputs and added straight into them
    "tf": {"kind": "transfer_function", "sigmoid": SIGMOIDS[1]},
    "fl": {"kind": "flip", "flipped": [True, True]},
    "fl2": {"kind": "flip", "flipped": [False, True]},
    "u": {"kind": "field", "shape": [2, 3], "tau": "100 ms", "resting_level": -1.0, "noise": 0.0},
    "v": {"kind": "field", "shape": [2, 2], "tau": "50 ms", "resting_level": -0.5, "noise": 0.0},
    "bx": {"kind": "box_input", "shape": [2, 3], "widths": [1, 2], "left_bounds": [1, 0], "amplitude": 0.7},
    "sl": {"kind": "matrix_slice", "lower": [0, 1], "upper": [2, 3]},
    "sl2": {"kind": "matrix_slice", "lower": [0, 0], "upper": [2, 2], "anchor": "center"},
    "th": {"kind": "threshold", "lower": 0.2, "upper": 1.5},
    "nm": {"kind": "normalization"},
    "nm1": {"kind": "normalization", "norm": "inf", "along": 1},
    "rm": {"kind": "remove_mean"},
    "cv": {"kind": "const_vector", "values": [0.3, -0.2]},
    "st": {"kind": "spatial_template", "shape": [2, 3], "mu_theta": 1.0, "sigma_theta": 0.8, "mu_r": 0.5, "sigma_r": 1.0},
    "rc": {"kind": "space_to_rate_code", "size": 3, "tau": "50 ms", "lower": -1.0, "upper": 2.0},
    "rj": {"kind": "space_to_rate_code", "size": 3, "tau": "50 ms", "jump": True},
    "sv": {"kind": "scalars_to_vector", "size": 3},
    "pt": {"kind": "matrix_slice", "lower": [1, 2], "upper": [2, 3], "squeeze": True},
    "rs": {"kind": "rate_to_space_code", "bins": 4, "lower": 0.0, "upper": 1.0},
    "qd": {"kind": "scalar_division"},
    "rza": {"kind": "resize", "shape": [5, 2], "method": "opencv_area"},
    "rzc": {"kind": "resize", "shape": [2, 3], "method": "opencv_cubic"},
    "rzl": {"kind": "resize", "shape": [2, 2], "method": "opencv_lanczos4"},
    "rzn": {"kind": "resize", "shape": [2, 3], "method": "opencv_nearest"},
    "rz3": {"kind": "resize", "shape": [2, 3, 3], "method": "cedar_nd_linear"},
    "kcz": {"kind": "kernel_convolution", "kernel_shape": [2, 2]},
    "kcc": {"kind": "kernel_convolution", "kernel_shape": [2, 3], "border": "cyclic", "alternate_even_centre": True},
    "kcr": {"kind": "kernel_convolution", "kernel_shape": [2, 2], "border": "reflect"},
    "kc0": {"kind": "kernel_convolution", "kernel_shape": []},
    "st2": {"kind": "spatial_template", "shape": [2, 3], "variant": "gaussian_sigmoid", "horizontal": True, "sigma_theta": 0.8, "mu_r": 0.5, "sigma_r": 1.0},
    "nr": {"kind": "norm"},
    "sn": {"kind": "sine", "factor": -0.7},
    "sw": {"kind": "switch"},
    "swb": {"kind": "switch", "binary": True},
}
CHAIN_COUPLINGS = [
    {"from": "bx", "to": "u"}, {"from": "bx", "to": "tf"}, {"from": "port", "to": "tf"}, {"from": "port", "to": "fl"}, {"from": "tf", "to": "fl2"},
    {"from": "fl", "to": "u"}, {"from": "fl2", "to": "u"}, {"from": "port", "to": "sl"}, {"from": "sl", "to": "v"}, {"from": "u", "to": "sl2"},
    {"from": "sl2", "to": "v", "gain": 0.5}, {"from": "port", "to": "th"}, {"from": "th", "to": "u"}, {"from": "tf", "to": "nm"}, {"from": "nm", "to": "u"},
    {"from": "sl", "to": "nm1"}, {"from": "nm1", "to": "v"}, {"from": "fl", "to": "rm"}, {"from": "rm", "to": "u"},
    {"from": "cv", "to": "v", "projection": {"mapping": [0]}}, {"from": "st", "to": "u", "gain": 0.4},
    {"from": "u", "to": "rc", "projection": {"mapping": ["drop", 0]}, "gain": 30.0}, {"from": "rc", "to": "u", "gain": -0.3},
    {"from": "th", "to": "rj", "projection": {"mapping": ["drop", 0]}}, {"from": "rj", "to": "v", "gain": 0.2},
    {"from": "rc", "to": "sv"}, {"from": "rj", "to": "sv", "slot": "scalar_2", "gain": -0.1}, {"from": "sv", "to": "u", "projection": {"mapping": [1]}, "gain": 0.05},
    {"from": "fl", "to": "pt"}, {"from": "pt", "to": "sv", "slot": "scalar_1"},
    {"from": "u", "to": "rs"}, {"from": "v", "to": "rs", "slot": "values", "projection": {"mapping": ["drop", "drop"]}},
    {"from": "rs", "to": "u", "projection": {"mapping": [0, 1, "drop"]}, "gain": 0.3},
    {"from": "tf", "to": "qd"}, {"from": "rc", "to": "qd", "slot": "divisor", "gain": 0.01},
    {"from": "cv", "to": "qd", "slot": "divisor", "projection": {"mapping": ["drop"], "compression": "max"}}, {"from": "qd", "to": "v", "projection": {"mapping": [0, "drop"], "compression": "max"}, "gain": 0.01},
    {"from": "tf", "to": "rza"}, {"from": "rza", "to": "rzc"}, {"from": "rzc", "to": "u", "gain": 0.2}, {"from": "u", "to": "rzl"}, {"from": "rzl", "to": "v", "gain": 0.3},
    {"from": "port", "to": "rzn"}, {"from": "rzn", "to": "u", "gain": -0.1},
    {"from": "rs", "to": "rz3"}, {"from": "rz3", "to": "u", "projection": {"mapping": [0, 1, "drop"]}, "gain": 0.1},
    {"from": "u", "to": "kcz"}, {"from": "v", "to": "kcz", "slot": "kernel"}, {"from": "kcz", "to": "u", "gain": 0.2},
    {"from": "port", "to": "kcc"}, {"from": "u", "to": "kcc", "slot": "kernel"}, {"from": "kcc", "to": "u", "gain": -0.1},
    {"from": "tf", "to": "kcr"}, {"from": "sl", "to": "kcr", "slot": "kernel"}, {"from": "kcr", "to": "v", "projection": {"mapping": [0, "drop"]}, "gain": 0.1},
    {"from": "v", "to": "kc0"}, {"from": "rc", "to": "kc0", "slot": "kernel"}, {"from": "kc0", "to": "v", "gain": 0.1},
    {"from": "st2", "to": "u", "gain": 0.3},
    {"from": "u", "to": "nr"}, {"from": "tf", "to": "sn"}, {"from": "sn", "to": "sw"}, {"from": "fl", "to": "sw", "slot": "other"}, {"from": "rc", "to": "sw", "slot": "factor"},
    {"from": "sw", "to": "u", "gain": 0.2}, {"from": "nr", "to": "swb"}, {"from": "u", "to": "swb", "slot": "other"}, {"from": "rj", "to": "swb", "slot": "factor", "gain": -1.0},
    {"from": "swb", "to": "u", "gain": -0.05}, {"from": "nr", "to": "v", "gain": 0.1},
]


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
