"""``dfc import-cedar``: Cedar steps beyond mid.json's classes, each imported and run.

* A NeuralField saved with ``"activation as output": "true"`` offers its activation u: a coupling from
  it reads u (not f(u)), held to a NumPy integration of the two fields.
* Resize LINEAR, ComponentMultiply and MatrixTypeConverter import as dfc's resize, product and sum and give
  Cedar's numbers (dfc.semantics.cedar, itself held to cv2.resize), every interpolation and 3-D (Cedar's own mapping).
* TransferFunction (and its old id Sigmoid) and Flip import as dfc's transfer_function and flip, with Cedar's
  numbers (dfc.semantics.cedar.elementwise), the legacy Flip parameters and its fitting of the flags included;
  BoxInput as ``box_input`` (dfc.semantics.cedar.sources.box_input).
* Steps with no meaning off the robot and dotted plugin ids become ports, listed in the report; the rest runs.
* Files without a fixed step: the dt chosen and why, in the report and the YAML.
"""

from __future__ import annotations

import numpy as np

import dfc
import pytest

from dfc.io.cedar import CedarImportError, import_cedar
from dfc.semantics.cedar.convolution_input import convolve_with_kernel
from dfc.semantics.cedar.elementwise import component_multiply, flip, normalization, remove_mean, scalar_division, threshold, transfer_function
from dfc.semantics.cedar.rate_code import ramp, rate_matrix_to_space_code, space_to_rate_step
from dfc.semantics.cedar.slicing import matrix_slice, scalars_to_vector, vector_to_scalars
from dfc.semantics.cedar.resize import resize
from dfc.semantics.cedar.sources import box_input, const_matrix, const_vector, spatial_template
from dfc.semantics.cedar.templates import spatial_template_sigmoid
from dfc.semantics.cedar.utilities import linear_dynamics, norm, sinus_dynamics
from dfc.semantics.cedar.utilities import switch as cedar_switch
from test_cedar import conn, encode, gauss_input, gauss_kernel, neural_field, sig, transfer


def _activation_as_output(value: str) -> list:
    source = neural_field("u", [], 20, -1, sig("ExpSigmoid", 4), 0, [gauss_kernel(0, [3], 5)])
    source[1][1] = ("activation as output", value)
    return [
        ("meta", [("format", "1")]),
        ("steps", [
            source,
            ("cedar.processing.sources.Boost", [("name", "b"), ("strength", "3"), ("active", "true"), ("deactivate on reset", "false")]),
            ("cedar.processing.StaticGain", [("name", "g"), ("gain factor", "0.5")]),
            neural_field("v", [], 40, -2, sig("ExpSigmoid", 4), 0, [gauss_kernel(0, [3], 5)]),
        ]),
        ("triggers", [("cedar.processing.LoopedTrigger", [("name", "t"), ("step size", "0.01 s"), ("loop mode", "fake deltaT"), ("fake Euler step size", "0.01 s"), ("listeners", ["u", "v"])])]),
        ("connections", [conn("b.boost", "u.input"), conn("u.activation", "g.input"), conn("g.output", "v.input")]),
    ]


def test_activation_as_output_couples_the_activation(tmp_path):
    source = tmp_path / "act.json"
    source.write_text(encode(_activation_as_output("true")))
    report = import_cedar(source, tmp_path / "out")
    assert {r.cedar: r.kind for r in report.rows}["u"] == "field"
    assert "output: activation" in (tmp_path / "out" / "main.yaml").read_text()
    compiled = dfc.compile(dfc.load(tmp_path / "out" / "main.yaml"))
    u, v, dt = -1.0, -2.0, 10.0
    for _ in range(200):
        compiled.step()
        u, v = u + dt / 20 * (-u - 1 + 3), v + dt / 40 * (-v - 2 + 0.5 * u)
    assert abs(compiled.read("u", "activation")[0] - u) < 1e-9 and abs(compiled.read("v", "activation")[0] - v) < 1e-9
    # v settles at -2 + 0.5·u = -1 with u = 2; reading f(u) ≈ 1 instead it would settle at -1.5
    assert abs(v + 1) < 1e-3 and abs(float(transfer("ExpSigmoid", np.array(2.0), 4)) - 1) < 1e-3


# ----------------------------------------------------------------------------------------------
# Classes that map onto existing dfc kinds: held to dfc.semantics.cedar (Cedar's numbers)

N_IN, N_OUT = 20, 13


def _library_file(interpolation: str = "LINEAR", resize_id: str = "cedar.processing.Resize") -> list:
    return [
        ("meta", [("format", "1")]),
        ("steps", [
            ("cedar.processing.sources.GaussInput", [("name", "g"), ("dimensionality", "1"), ("sizes", [str(N_IN)]), ("amplitude", "2"), ("centers", ["6"]), ("sigma", ["3"]), ("cyclic", "false")]),
            (resize_id, [("name", "rs"), ("output size", [str(N_OUT)]), ("interpolation", interpolation)]),
            ("cedar.processing.sources.GaussInput", [("name", "h"), ("dimensionality", "1"), ("sizes", [str(N_OUT)]), ("amplitude", "1.5"), ("centers", ["4"]), ("sigma", ["2"]), ("cyclic", "false")]),
            ("cedar.processing.sources.Boost", [("name", "b"), ("strength", "-0.5"), ("active", "true"), ("deactivate on reset", "false")]),
            ("cedar.processing.ComponentMultiply", [("name", "prod")]),
            ("cedar.processing.steps.MatrixTypeConverter", [("name", "cast"), ("target type", "Float")]),
            neural_field("u", [N_OUT], 20, -1, sig("ExpSigmoid", 4), 0, [gauss_kernel(0, [3], 5)]),
        ]),
        ("triggers", [("cedar.processing.LoopedTrigger", [("name", "t"), ("step size", "0.01 s"), ("loop mode", "fake deltaT"), ("fake Euler step size", "0.01 s"), ("listeners", ["u"])])]),
        ("connections", [
            conn("g.Gauss input", "rs.input"), conn("rs.output", "prod.operands"), conn("h.Gauss input", "prod.operands"), conn("b.boost", "prod.operands"),
            conn("prod.product", "cast.matrix"), conn("cast.converted matrix", "u.input"),
        ]),
    ]


def test_resize_component_multiply_and_cast_run_with_cedars_numbers(tmp_path):
    source = tmp_path / "lib.json"
    source.write_text(encode(_library_file()))
    report = import_cedar(source, tmp_path / "out")
    kinds = {r.cedar: r.kind for r in report.rows}
    assert (kinds["rs"], kinds["prod"], kinds["cast"]) == ("resize", "product", "sum")
    compiled = dfc.compile(dfc.load(tmp_path / "out" / "main.yaml"))
    compiled.step()
    g = gauss_input((N_IN,), [6], [3], 2.0, False)
    h = gauss_input((N_OUT,), [4], [2], 1.5, False)
    want = component_multiply([resize(g, [N_OUT], "LINEAR"), h, np.array(-0.5)])
    assert np.abs(compiled.read("prod")[0] - want).max() < 1e-12
    assert np.abs(compiled.read("cast")[0] - want).max() < 1e-12
    u = np.full(N_OUT, -1.0) + 10 / 20 * (-np.full(N_OUT, -1.0) - 1 + want)
    assert np.abs(compiled.read("u", "activation")[0] - u).max() < 1e-12


@pytest.mark.parametrize("interpolation", ["LINEAR", "NEAREST", "AREA", "CUBIC", "LANCZOS4"])
def test_resize_every_interpolation_imports_with_cedars_numbers(tmp_path, interpolation):
    source = tmp_path / "lib.json"
    source.write_text(encode(_library_file(interpolation, "cedar.processing.steps.Resize")))
    import_cedar(source, tmp_path / "out")
    method = {"LINEAR": "linear"}.get(interpolation, f"opencv_{interpolation.lower()}")
    assert f"method: {method}" in (tmp_path / "out" / "main.yaml").read_text()
    compiled = dfc.compile(dfc.load(tmp_path / "out" / "main.yaml"))
    compiled.step()
    g = gauss_input((N_IN,), [6], [3], 2.0, False)
    assert np.abs(compiled.read("rs")[0] - resize(g, [N_OUT], interpolation)).max() < 1e-12


def _resize_3d_file(interpolation: str) -> list:
    return [
        ("meta", [("format", "1")]),
        ("steps", [
            ("cedar.processing.sources.GaussInput", [("name", "g"), ("dimensionality", "3"), ("sizes", ["4", "5", "6"]), ("amplitude", "2"), ("centers", ["1", "3", "2"]), ("sigma", ["1", "2", "1.5"]), ("cyclic", "false")]),
            ("cedar.processing.Resize", [("name", "rs"), ("output size", ["7", "3", "6"]), ("interpolation", interpolation)]),
        ]),
        ("connections", [conn("g.Gauss input", "rs.input")]),
    ]


def test_resize_3d_is_cedars_own_linear_mapping(tmp_path):
    source = tmp_path / "r3.json"
    source.write_text(encode(_resize_3d_file("LINEAR")))
    report = import_cedar(source, tmp_path / "out")
    assert "Cedar's own linear mapping" in {r.cedar: r.note for r in report.rows}["rs"]
    compiled = dfc.compile(dfc.load(tmp_path / "out" / "main.yaml"))
    compiled.step()
    g = gauss_input((4, 5, 6), [1, 3, 2], [1, 2, 1.5], 2.0, False)
    assert np.abs(compiled.read("rs")[0] - resize(g, [7, 3, 6], "LINEAR")).max() < 1e-12
    source.write_text(encode(_resize_3d_file("CUBIC")))
    with pytest.raises(CedarImportError, match="3-D input: Cedar resizes .* LINEAR only"):
        import_cedar(source, tmp_path / "out2")
    source.write_text(encode(_resize_3d_file("BILINEAR")))
    with pytest.raises(CedarImportError, match="`interpolation` 'BILINEAR'"):
        import_cedar(source, tmp_path / "out3")


def _flip_file(flip_params: list, tf_id: str, tf_params: list) -> list:
    return [
        ("meta", [("format", "1")]),
        ("steps", [
            ("cedar.processing.sources.GaussInput", [("name", "g"), ("dimensionality", "2"), ("sizes", ["4", "5"]), ("amplitude", "2"), ("centers", ["1", "3"]), ("sigma", ["1", "2"]), ("cyclic", "false")]),
            ("cedar.processing.Flip", [("name", "fl"), *flip_params]),
            (tf_id, [("name", "tf"), *tf_params]),
            neural_field("u", [4, 5], 20, -1, sig("ExpSigmoid", 4), 0, [gauss_kernel(0, [3, 3], 5)]),
        ]),
        ("triggers", [("cedar.processing.LoopedTrigger", [("name", "t"), ("step size", "0.01 s"), ("loop mode", "fake deltaT"), ("fake Euler step size", "0.01 s"), ("listeners", ["u"])])]),
        ("connections", [conn("g.Gauss input", "fl.input"), conn("fl.output", "tf.input"), conn("tf.sigmoided output", "u.input")]),
    ]


class _Exp:
    kind, beta, threshold = "exp", 4.0, 0.5


class _Abs:  # Cedar's default function: AbsSigmoid, beta 100, threshold 0
    kind, beta, threshold = "abs", 100.0, 0.0


@pytest.mark.parametrize("flip_params,flags,tf_id,tf_params,f", [
    ([("flipped dimensions", ["true", "false"])], [True, False], "cedar.processing.TransferFunction", [("function", sig("ExpSigmoid", 4, 0.5))], _Exp),
    ([("flip second dimension", "true"), ("flip first dimension", "false")], [False, True], "cedar.processing.Sigmoid", [("sigmoid", sig("ExpSigmoid", 4, 0.5))], _Exp),
    ([("flipped dimensions", ["false"])], [False, True], "cedar.processing.steps.TransferFunction", [], _Abs),  # fitted: the new entry true
])
def test_flip_and_transfer_function_run_with_cedars_numbers(tmp_path, flip_params, flags, tf_id, tf_params, f):
    source = tmp_path / "flip.json"
    source.write_text(encode(_flip_file(flip_params, tf_id, tf_params)))
    report = import_cedar(source, tmp_path / "out")
    kinds = {r.cedar: r.kind for r in report.rows}
    assert (kinds["fl"], kinds["tf"]) == ("flip", "transfer_function")
    compiled = dfc.compile(dfc.load(tmp_path / "out" / "main.yaml"))
    compiled.step()
    g = gauss_input((4, 5), [1, 3], [1, 2], 2.0, False)
    assert np.array_equal(compiled.read("fl")[0], flip(g, flags))
    want = transfer_function(flip(g, flags), f)
    assert np.abs(compiled.read("tf")[0] - want).max() < 1e-12
    u = np.full((4, 5), -1.0) + 10 / 20 * (-np.full((4, 5), -1.0) - 1 + want)
    assert np.abs(compiled.read("u", "activation")[0] - u).max() < 1e-12


@pytest.mark.parametrize("cls", ["cedar.processing.sources.BoxInput", "cedar.processing.source.BoxInput"])
def test_box_input_runs_with_cedars_numbers(tmp_path, cls):
    box = (cls, [("name", "box"), ("amplitude", "1.5"), ("reference level", "-0.25"), ("dimensionality", "2"), ("widths", ["2", "9"]), ("left bounds", ["1", "3"]), ("sizes", ["4", "5"])])
    data = [
        ("meta", [("format", "1")]),
        ("steps", [box, neural_field("u", [4, 5], 20, -1, sig("ExpSigmoid", 4), 0, [gauss_kernel(0, [3, 3], 5)])]),
        ("triggers", [("cedar.processing.LoopedTrigger", [("name", "t"), ("step size", "0.01 s"), ("loop mode", "fake deltaT"), ("fake Euler step size", "0.01 s"), ("listeners", ["u"])])]),
        ("connections", [conn("box.box input", "u.input")]),
    ]
    report, compiled = _import_data(tmp_path, data, "box.json")
    assert {r.cedar: r.kind for r in report.rows}["box"] == "box_input"
    compiled.step()
    want = box_input([4, 5], 1.5, -0.25, [2, 9], [1, 3])
    assert np.array_equal(compiled.read("box")[0], want) and want[1, 3] == 1.5 and want[0, 0] == -0.25
    u = np.full((4, 5), -1.0) + 10 / 20 * (-np.full((4, 5), -1.0) - 1 + want)
    assert np.abs(compiled.read("u", "activation")[0] - u).max() < 1e-12


def _steps_file(steps: list, connections: list) -> list:
    """A 4 x 5 GaussInput `g` and a 2 x 3 x 4 one `g3` feeding the steps under test (no dynamics: no trigger)."""
    return [
        ("meta", [("format", "1")]),
        ("steps", [
            ("cedar.processing.sources.GaussInput", [("name", "g"), ("dimensionality", "2"), ("sizes", ["4", "5"]), ("amplitude", "2"), ("centers", ["1", "3"]), ("sigma", ["1", "2"]), ("cyclic", "false")]),
            ("cedar.processing.sources.GaussInput", [("name", "g3"), ("dimensionality", "3"), ("sizes", ["2", "3", "4"]), ("amplitude", "1"), ("centers", ["0", "1", "2"]), ("sigma", ["1", "1", "2"]), ("cyclic", "false")]),
            *steps,
        ]),
        ("connections", connections),
    ]


def _import_data(tmp_path, data: list, name: str = "steps.json"):
    """The Cedar file ``data`` written, imported into tmp_path/out and compiled (not stepped)."""
    source = tmp_path / name
    source.write_text(encode(data))
    report = import_cedar(source, tmp_path / "out")
    return report, dfc.compile(dfc.load(tmp_path / "out" / "main.yaml"))


def _imported(tmp_path, steps: list, connections: list):
    report, compiled = _import_data(tmp_path, _steps_file(steps, connections))
    compiled.step()
    return report, compiled


G = gauss_input((4, 5), [1, 3], [1, 2], 2.0, False)


def test_matrix_slice_threshold_normalization_remove_mean_run_with_cedars_numbers(tmp_path):
    steps = [
        ("cedar.processing.MatrixSlice", [("name", "sl"), ("range lower", ["1", "4"]), ("range upper", ["3", "1"])]),  # [1, 3) x [1, 4) (swapped)
        ("cedar.processing.MatrixSlice", [("name", "ce"), ("anchor type", "Center"), ("range lower", ["0", "1"]), ("range upper", ["2", "3"])]),
        ("cedar.processing.MatrixSlice", [("name", "fit"), ("range lower", ["2"]), ("range upper", ["4"])]),  # fitted: [2, 4) x [0, 1)
        ("cedar.processing.Threshold", [("name", "th"), ("lower threshold", "0.5"), ("upper threshold", "1.5")]),
        ("cedar.processing.Threshold", [("name", "th_low"), ("apply upper threshold", "false"), ("lower threshold", "0.2")]),
        ("cedar.processing.Normalization", [("name", "nm"), ("normalization type", "L1Norm"), ("normalized dimensions", ["true", "true"])]),
        ("cedar.processing.Normalization", [("name", "nm3"), ("normalization type", "InfinityNorm"), ("normalized dimensions", ["false", "true", "false"])]),
        ("cedar.processing.Normalization", [("name", "nm_all"), ("normalized dimensions", "")]),  # L2 over all: flags fitted true
        ("cedar.processing.RemoveMean", [("name", "rm")]),
    ]
    connections = [conn("g.Gauss input", f"{n}.matrix") for n in ("sl", "ce", "fit", "rm")] + [conn("g.Gauss input", f"{n}.input") for n in ("th", "th_low", "nm", "nm_all")]
    report, compiled = _imported(tmp_path, steps, connections + [conn("g3.Gauss input", "nm3.input")])
    kinds = {r.cedar: r.kind for r in report.rows}
    assert [kinds[n] for n in ("sl", "th", "nm", "rm")] == ["matrix_slice", "threshold", "normalization", "remove_mean"]
    g3 = gauss_input((2, 3, 4), [0, 1, 2], [1, 1, 2], 1.0, False)
    want = {
        "sl": matrix_slice(G, [1, 4], [3, 1]), "ce": matrix_slice(G, [0, 1], [2, 3], "Center"), "fit": matrix_slice(G, [2, 0], [4, 1])[:, 0],  # 2 x 1: Cedar's 1-D
        "th": threshold(G, 0.5, 1.5), "th_low": threshold(G, 0.2, apply_upper=False), "nm": normalization(G, "L1Norm", [True, True]),
        "nm3": normalization(g3, "InfinityNorm", [False, True, False]), "nm_all": normalization(G, "L2Norm"), "rm": remove_mean(G),
    }
    assert want["sl"].shape == (2, 3) and want["ce"].shape == (2, 2) and want["fit"].shape == (2,) and 0 < want["th"].sum() < 20
    for name, value in want.items():
        assert compiled.read(name)[0].shape == value.shape and np.abs(compiled.read(name)[0] - value).max() <= 1e-12, name
    assert "fitted to the input's 2 dimension(s)" in next(r.note for r in report.rows if r.cedar == "fit")


def test_a_one_cell_matrix_slice_is_cedars_0d_and_feeds_a_node(tmp_path):
    """Cedar's 1 x 1 matrix is 0-D: a MatrixSlice of one entry of a vector drives a 0-D field (`squeeze`)."""
    steps = [
        ("cedar.processing.sources.GaussInput", [("name", "v"), ("dimensionality", "1"), ("sizes", ["6"]), ("amplitude", "2"), ("centers", ["4"]), ("sigma", ["1"]), ("cyclic", "false")]),
        ("cedar.processing.MatrixSlice", [("name", "pick"), ("range lower", ["3"]), ("range upper", ["4"])]),
        neural_field("node", [], 20, -1, sig("ExpSigmoid", 4), 0, []),
    ]
    report, compiled = _imported(tmp_path, steps, [conn("v.Gauss input", "pick.matrix"), conn("pick.slice", "node.input")])
    assert "squeeze: true" in (tmp_path / "out" / "main.yaml").read_text()
    value = gauss_input((6,), [4], [1], 2.0, False)[3]
    assert compiled.read("pick").shape == (1,) and abs(compiled.read("pick")[0] - value) <= 1e-15


def test_const_matrix_const_vector_and_a_0d_convolution_kernel_run_with_cedars_numbers(tmp_path):
    steps = [
        ("cedar.processing.sources.ConstMatrix", [("name", "cm"), ("sizes", ["4", "5"]), ("value", "0.25")]),
        ("cedar.processing.ConstVector", [("name", "cv"), ("number of vector entries", "4"), ("entries", ["1", "-2", "3"])]),
        ("cedar.processing.ConstVector", [("name", "one"), ("entries", ["1.5"])]),  # one entry: 0-D
        ("cedar.processing.steps.Convolution", [("name", "cv0"), ("kernels", ""), ("convolution", [("borderType", "Zero"), ("mode", "Same")])]),
        ("cedar.processing.steps.Sum", [("name", "s")]),
    ]
    connections = [conn("g.Gauss input", "cv0.matrix"), conn("one.vector", "cv0.kernel"), conn("cv0.result", "s.terms"), conn("cm.matrix", "s.terms")]
    report, compiled = _imported(tmp_path, steps, connections)
    kinds = {r.cedar: r.kind for r in report.rows}
    assert (kinds["cm"], kinds["cv"], kinds["one"], kinds["cv0"]) == ("boost", "const_vector", "boost", "kernel_convolution")
    assert np.array_equal(compiled.read("cv")[0], const_vector(4, [1, -2, 3])) and compiled.read("one")[0] == 1.5
    assert np.array_equal(compiled.read("cm")[0], const_matrix([4, 5], 0.25))
    assert np.abs(compiled.read("s")[0] - (convolve_with_kernel(G, np.array(1.5)) + 0.25)).max() <= 1e-12


def test_spatial_template_runs_with_cedars_numbers_and_the_other_parameter_set_is_an_error(tmp_path):
    template = ("cedar.processing.sources.SpatialTemplate", [("name", "st"), ("size x", "7"), ("size y", "9"), ("mu th", "1.2"), ("sigma th hor", "0.5"), ("mu r", "1"), ("sigma r", "2")])
    report, compiled = _imported(tmp_path, [template], [])
    assert {r.cedar: r.kind for r in report.rows}["st"] == "spatial_template"
    assert np.abs(compiled.read("st")[0] - spatial_template(7, 9, 1.2, 0.5, 1.0, 2.0)).max() <= 1e-12
    old = ("cedar.processing.sources.SpatialTemplate", [("name", "st"), ("size x", "7"), ("sigma th vert", "0.5")])
    source = tmp_path / "old.json"
    source.write_text(encode(_steps_file([old], [])))
    with pytest.raises(CedarImportError, match="neither parameter set of Cedar's SpatialTemplate"):
        import_cedar(source, tmp_path / "out2")


@pytest.mark.parametrize(("invert", "horizontal"), [("false", "false"), ("true", "false"), ("false", "true"), ("true", "true")])
def test_the_older_spatial_template_runs_with_cedars_numbers(tmp_path, invert, horizontal):
    """SpatialTemplate.cpp at commit 58e892d: invert sides, horizontal pattern, sigma sigmoid fw, a sigmoid of x."""
    template = ("cedar.processing.sources.SpatialTemplate", [
        ("name", "st"), ("invert sides", invert), ("horizontal pattern", horizontal), ("size x", "7"), ("size y", "6"), ("sigma th hor", "0.5"),
        ("mu r", "1"), ("sigma r", "2"), ("sigma sigmoid fw", "0.3"), ("sigmoid", sig("ExpSigmoid", 2, 0.5)),
    ])
    report, compiled = _imported(tmp_path, [template], [])
    row = {r.cedar: r for r in report.rows}["st"]
    assert row.kind == "spatial_template" and "variant gaussian_sigmoid" in row.note
    f = lambda x: 1 / (1 + np.exp(-2 * (x - 0.5)))  # noqa: E731 - Cedar's ExpSigmoid
    want = spatial_template_sigmoid(7, 6, 0.5, 1.0, 2.0, 0.3, f, invert == "true", horizontal == "true")
    assert np.abs(compiled.read("st")[0] - want).max() <= 1e-12
    defaults = ("cedar.processing.sources.SpatialTemplate", [("name", "st"), ("invert sides", "false")])  # the older defaults: 10 x 10, AbsSigmoid(0, 100)
    (tmp_path / "d").mkdir()
    report, compiled = _imported(tmp_path / "d", [defaults], [])
    assert np.abs(compiled.read("st")[0] - spatial_template_sigmoid()).max() <= 1e-12


@pytest.mark.parametrize("jump", [False, True])
def test_space_to_rate_code_runs_with_cedars_numbers(tmp_path, jump):
    data = [
        ("meta", [("format", "1")]),
        ("steps", [
            ("cedar.processing.sources.GaussInput", [("name", "g"), ("dimensionality", "1"), ("sizes", ["30"]), ("amplitude", "3"), ("centers", ["20"]), ("sigma", ["2"]), ("cyclic", "false")]),
            ("cedar.dynamics.SpaceToRateCode", [("name", "r"), ("lowerLimit", "-1"), ("upperLimit", "2"), ("tau", "0.05 s"), ("jump to fixed point", "true" if jump else "false")]),
        ]),
        ("triggers", [("cedar.processing.LoopedTrigger", [("name", "t"), ("step size", "0.01 s"), ("loop mode", "fake deltaT"), ("fake Euler step size", "0.01 s"), ("listeners", ["r"])])]),
        ("connections", [conn("g.Gauss input", "r.input")]),
    ]
    report, compiled = _import_data(tmp_path, data, "r.json")
    assert {r.cedar: r.kind for r in report.rows}["r"] == "space_to_rate_code"
    a, positions, x = gauss_input((30,), [20], [2], 3.0, False), ramp(30, -1.0, 2.0), 0.0
    for _ in range(5):  # s = 3 sqrt(2 pi) 2 = 15: dt s / tau = 3 >= 2, so Cedar's sub-steps of tau / s
        compiled.step()
        x = space_to_rate_step(x, a, positions, 10.0, 50.0, jump)
        assert abs(compiled.read("r")[0] - x) <= 1e-12
    assert abs(x - float((a * positions).sum() / a.sum())) <= 1e-9  # at the centre of mass


def test_scalars_to_vector_runs_with_cedars_numbers(tmp_path):
    steps = [
        ("cedar.processing.sources.Boost", [("name", "b"), ("strength", "3"), ("active", "true")]),
        ("cedar.processing.sources.Boost", [("name", "c"), ("strength", "-0.5"), ("active", "true")]),
        ("cedar.processing.ScalarsToVector", [("name", "sv"), ("number of vector entries", "4")]),
    ]
    report, compiled = _imported(tmp_path, steps, [conn("b.boost", "sv.scalar 0"), conn("c.boost", "sv.scalar 2")])
    assert {r.cedar: r.kind for r in report.rows}["sv"] == "scalars_to_vector"
    assert np.array_equal(compiled.read("sv")[0], scalars_to_vector([3.0, None, -0.5, None]))
    source = tmp_path / "bad.json"
    source.write_text(encode(_steps_file([steps[2]], [conn("g.Gauss input", "sv.scalar 1")])))
    with pytest.raises(CedarImportError, match="must be 0-D"):
        import_cedar(source, tmp_path / "out2")


def test_vector_to_scalars_runs_with_cedars_numbers(tmp_path):
    """Each connected output `scalar i` becomes a one-cell matrix_slice (0-D) of the step's input; an input nothing
    sizes (a robot component's port) takes `number of vector entries`."""
    steps = [
        ("cedar.processing.sources.GaussInput", [("name", "v"), ("dimensionality", "1"), ("sizes", ["4"]), ("amplitude", "2"), ("centers", ["1"]), ("sigma", ["1"]), ("cyclic", "false")]),
        ("cedar.processing.VectorToScalars", [("name", "vs"), ("number of vector entries", "4")]),
        ("cedar.processing.StaticGain", [("name", "a"), ("gain factor", "1")]),
        ("cedar.processing.StaticGain", [("name", "b"), ("gain factor", "-1")]),
        ("cedar.processing.steps.Component", [("name", "arm"), ("component", "joints")]),
        ("cedar.processing.VectorToScalars", [("name", "joints"), ("number of vector entries", "5")]),
        ("cedar.processing.StaticGain", [("name", "c"), ("gain factor", "2")]),
    ]
    connections = [conn("v.Gauss input", "vs.input vector"), conn("vs.scalar 0", "a.input"), conn("vs.scalar 3", "b.input"),
                   conn("arm.angles", "joints.input vector"), conn("joints.scalar 4", "c.input")]
    report, compiled = _imported(tmp_path, steps, connections)
    assert next(r for r in report.rows if r.cedar == "vs").names == ["vs", "vs_scalar_0", "vs_scalar_3"]
    v = vector_to_scalars(gauss_input((4,), [1], [1], 2.0, False))
    assert compiled.read("a").shape == (1,) and abs(compiled.read("a")[0] - v[0]) <= 1e-15 and abs(compiled.read("b")[0] + v[3]) <= 1e-15
    assert compiled.read("arm").shape == (1, 5)
    compiled.set_input("arm", np.arange(5.0))
    compiled.step()
    assert compiled.read("c")[0] == 8.0


def test_rate_matrix_to_space_code_runs_with_cedars_numbers(tmp_path):
    steps = [
        ("cedar.dynamics.RateMatrixToSpaceCode", [("name", "rs"), ("lower limit", "0"), ("upper limit", "2"), ("number of bins", "6")]),
        ("cedar.dynamics.RateMatrixToSpaceCode", [("name", "same"), ("lower limit", "0.5"), ("upper limit", "0.5")]),
    ]
    connections = [conn("g.Gauss input", "rs.bin map"), conn("g.Gauss input", "rs.values"), conn("g.Gauss input", "same.bin map")]
    report, compiled = _imported(tmp_path, steps, connections)
    assert {r.cedar: r.kind for r in report.rows}["rs"] == "rate_to_space_code"
    assert compiled.read("rs").shape == (1, 4, 5, 6) and np.array_equal(compiled.read("rs")[0], rate_matrix_to_space_code(G, 0.0, 2.0, 6, G))
    assert np.array_equal(compiled.read("same")[0], rate_matrix_to_space_code(G, 0.5, 0.5, 10))  # the upper limit reset to 0.6
    assert "reset to 0.6" in next(r.note for r in report.rows if r.cedar == "same")


def test_scalar_division_runs_with_cedars_numbers(tmp_path):
    steps = [
        ("cedar.processing.sources.Boost", [("name", "d"), ("strength", "4"), ("active", "true")]),
        ("cedar.processing.sources.Boost", [("name", "z"), ("strength", "0"), ("active", "true")]),
        ("cedar.processing.ScalarDivision", [("name", "q")]),
        ("cedar.processing.ScalarDivision", [("name", "q0"), ("zero divisor replacement", "0.5")]),
    ]
    connections = [conn("g.Gauss input", "q.matrix"), conn("d.boost", "q.divisor"), conn("g.Gauss input", "q0.matrix"), conn("z.boost", "q0.divisor")]
    report, compiled = _imported(tmp_path, steps, connections)
    assert {r.cedar: r.kind for r in report.rows}["q"] == "scalar_division"
    assert np.abs(compiled.read("q")[0] - scalar_division(G, 4.0)).max() <= 1e-15
    assert np.abs(compiled.read("q0")[0] - scalar_division(G, 0.0, True, 0.5)).max() <= 1e-15 and np.abs(compiled.read("q0")[0] - 2 * G).max() <= 1e-15


def _kernel_input_file(border: str, alternate: str, kernel_step: tuple) -> list:
    """A 4 x 5 GaussInput convolved by a computed kernel (``kernel_step``, named `k`), the Convolution's border and
    alternate even centre as given; a kernel list too, which the `kernel` input takes precedence over."""
    settings = [("borderType", border), ("mode", "Same"), ("alternate even kernel center", alternate)]
    gauss = ("cedar.aux.kernel.Gauss", [("dimensionality", "2"), ("amplitude", "1"), ("sigmas", ["1", "1"]), ("normalize", "true"), ("shifts", ["0", "0"]), ("limit", "5")])
    steps = [kernel_step, ("cedar.processing.steps.Convolution", [("name", "c"), ("kernels", [gauss]), ("convolution", settings)])]
    return _steps_file(steps, [conn("g.Gauss input", "c.matrix"), conn("k.Gauss input", "c.kernel")])


@pytest.mark.parametrize(("border", "alternate", "sizes"), [("Zero", "false", ["3", "3"]), ("Cyclic", "true", ["2", "4"]), ("Reflect", "false", ["4", "2"]), ("Replicate", "true", ["5", "6"])])
def test_a_convolution_by_a_computed_kernel_runs_with_cedars_numbers(tmp_path, border, alternate, sizes):
    kernel_step = ("cedar.processing.sources.GaussInput", [("name", "k"), ("dimensionality", "2"), ("sizes", sizes), ("amplitude", "1"), ("centers", ["1", "0"]), ("sigma", ["1", "2"]), ("cyclic", "false")])
    report, compiled = _import_data(tmp_path, _kernel_input_file(border, alternate, kernel_step))
    compiled.step()
    row = {r.cedar: r for r in report.rows}["c"]
    assert row.kind == "kernel_convolution" and "takes precedence over the kernel list" in row.note
    k = gauss_input(tuple(int(s) for s in sizes), [1, 0], [1, 2], 1.0, False)
    want = convolve_with_kernel(G, k, border.lower(), alternate == "true")
    assert np.abs(compiled.read("c")[0] - want).max() <= 1e-12


def test_a_computed_kernel_of_another_dimensionality_is_an_error(tmp_path):
    kernel_step = ("cedar.processing.sources.GaussInput", [("name", "k"), ("dimensionality", "3"), ("sizes", ["2", "2", "2"]), ("amplitude", "1"), ("centers", ["0", "0", "0"]), ("sigma", ["1", "1", "1"]), ("cyclic", "false")])
    source = tmp_path / "k.json"
    source.write_text(encode(_kernel_input_file("Zero", "false", kernel_step)))
    with pytest.raises(CedarImportError, match=r"a kernel input of \[2, 2, 2\] for a `matrix` of \[4, 5\]"):
        import_cedar(source, tmp_path / "out")


def test_normalizing_two_of_three_dimensions_is_an_error_as_in_cedar(tmp_path):
    steps = [("cedar.processing.Normalization", [("name", "n"), ("normalized dimensions", ["true", "true", "false"])])]
    source = tmp_path / "n.json"
    source.write_text(encode(_steps_file(steps, [conn("g3.Gauss input", "n.input")])))
    with pytest.raises(CedarImportError, match="Cedar does not implement it"):
        import_cedar(source, tmp_path / "out")


# ----------------------------------------------------------------------------------------------
# Steps with no meaning off the robot, and dotted plugins, become ports

def _ports_file() -> list:
    return [
        ("meta", [("format", "1")]),
        ("steps", [
            ("cedar.processing.sources.TCPReader", [("name", "reader"), ("port", "50000")]),
            ("cedar.proc.steps.RewardHebbTrace", [("name", "reward trace"), ("learning rate", "0.1")]),
            ("cedar.processing.StaticGain", [("name", "g"), ("gain factor", "2")]),
            neural_field("u", [8], 20, -1, sig("ExpSigmoid", 4), 0, [gauss_kernel(0, [3], 5)]),
            ("cedar.processing.sinks.TCPWriter", [("name", "writer")]),
            ("cedar.processing.steps.Component", [("name", "arm")]),
        ]),
        ("triggers", [("cedar.processing.LoopedTrigger", [("name", "t"), ("step size", "0.02 s"), ("loop mode", "real deltaT"), ("listeners", ["u"])])]),
        ("connections", [
            conn("reader.output", "g.input"), conn("g.output", "u.input"), conn("u.sigmoided activation", "writer.input"),
            conn("reward trace.trace", "u.input"), conn("u.sigmoided activation", "reward trace.input"),
        ]),
    ]


def test_off_robot_steps_and_dotted_plugins_become_ports(tmp_path):
    source = tmp_path / "ports.json"
    source.write_text(encode(_ports_file()))
    report = import_cedar(source, tmp_path / "out")
    rows = {r.cedar: r for r in report.rows}
    assert rows["reader"].kind == "input_port" and rows["writer"].kind == "output_port"
    assert rows["reward trace"].kind == "input_port + output_port" and "plugin" in rows["reward trace"].note
    assert rows["arm"].kind == "-" and "no port" in report.table()  # unconnected: nothing to bind
    assert "became ports" in report.table() and "reader (cedar.processing.sources.TCPReader) -> main.yaml: reader" in report.table()
    arch = dfc.load(tmp_path / "out" / "main.yaml")
    assert set(arch.input_ports()) == {"reader", "reward_trace_trace"} and set(arch.output_ports()) == {"writer", "reward_trace_input"}
    assert arch.elements["reader"].spec.shape == [8]  # the field it feeds through the gain
    compiled = dfc.compile(arch)
    compiled.set_input("reader", 1.0)
    for _ in range(100):
        compiled.step()
    assert abs(compiled.read("u", "activation")[0][0] - 1.0) < 1e-3  # u -> -1 + 2·1
    # a wall-clock trigger with no fixed step: its step size, said in the report and the YAML
    text = (tmp_path / "out" / "main.yaml").read_text()
    assert "no `fake Euler step size` in the file: the trigger's nominal step size" in text
    assert any("nominal step size" in n for n in report.notes) and arch.dt_ms == 20.0


def test_unknown_cedar_classes_stay_errors(tmp_path):  # (no class of the corpus or the favourites is pending any more)
    for cls, message in (
        ("cedar.processing.steps.Foo", "unknown step type `cedar.processing.steps.Foo`"),
    ):
        data = _ports_file()
        data[1] = ("steps", [*data[1][1], (cls, [("name", "x")])])
        source = tmp_path / "bad.json"
        source.write_text(encode(data))
        with pytest.raises(CedarImportError) as error:
            import_cedar(source, tmp_path / "out")
        assert message in str(error.value)


# ----------------------------------------------------------------------------------------------
# Time: files without a fixed step


def _trigger_file(trigger: list) -> list:
    return [
        ("meta", [("format", "1")]),
        ("steps", [neural_field("u", [], 20, -1, sig("ExpSigmoid", 4), 0, [gauss_kernel(0, [3], 5)])]),
        ("triggers", [("cedar.processing.LoopedTrigger", [("name", "t"), *trigger, ("listeners", ["u"])])]),
    ]


@pytest.mark.parametrize(("trigger", "dt_ms", "why"), [
    ([("loop mode", "real deltaT")], 20.0, "no step size in the file: 20 ms, current Cedar's default step"),
    ([("loop mode", "RealTime"), ("step size", "5")], 5.0, "a number without a unit, from a Cedar before time units: milliseconds"),
    ([("loop mode", "Fixed"), ("step size", "2"), ("idle time", "0.01")], 2.0, "milliseconds, the unit of its LoopedThread"),
    ([("loop mode", "fake deltaT"), ("step size", "0.02 s"), ("fake Euler step size", "0.01 s")], 10.0, ""),
])
def test_dt_of_files_without_a_fixed_step_is_said(tmp_path, trigger, dt_ms, why):
    source = tmp_path / "t.json"
    source.write_text(encode(_trigger_file(trigger)))
    report = import_cedar(source, tmp_path / "out")
    main = tmp_path / "out" / "main.yaml"
    assert dfc.load(main).dt_ms == dt_ms
    dt_line = next(n for n in report.notes if n.startswith("dt = "))
    assert why in dt_line and f"# {dt_line}" in main.read_text()


def test_robot_arm_steps_become_ports_named_after_them(tmp_path):
    """ForwardKinematics, PseudoInverseKinematics and RotationOnPlane read a robot arm's kinematic chain (Cedar's
    `component`): off the robot each is ports, an input port where it feeds a step, an output port where it is fed."""
    steps = [
        ("cedar.processing.steps.ForwardKinematics", [("name", "fk"), ("component", "new robot.arm")]),
        ("cedar.processing.StaticGain", [("name", "g"), ("gain factor", "2")]),
        ("cedar.processing.steps.PseudoInverseKinematics", [("name", "pik"), ("component", "new robot.arm")]),
        ("cedar.processing.steps.RotationOnPlane", [("name", "rot")]),
        ("cedar.processing.StaticGain", [("name", "h"), ("gain factor", "-1")]),
    ]
    connections = [conn("fk.end-effector position", "g.input"), conn("g.output", "pik.input"), conn("rot.output", "h.input")]
    source = tmp_path / "arm.json"
    source.write_text(encode([("meta", [("format", "1")]), ("steps", steps), ("connections", connections)]))
    report = import_cedar(source, tmp_path / "out")
    rows = {r.cedar: r for r in report.rows}
    assert rows["fk"].kind == "input_port" and rows["rot"].kind == "input_port" and rows["pik"].kind == "output_port"
    assert "no meaning off the robot" in rows["pik"].note and "kinematic chain" in (tmp_path / "out" / "main.yaml").read_text()
    compiled = dfc.compile(dfc.load(tmp_path / "out" / "main.yaml"))
    compiled.set_input("fk", 1.5)
    compiled.step()
    assert compiled.read("pik")[0] == 3.0


def test_norm_switch_linear_and_sinus_dynamics_run_with_cedars_numbers(tmp_path):
    """Norm -> norm (0-D), Switch -> switch (input 1, input 2, factor; make binary: the sign), LinearDynamics ->
    a linear transfer_function (-lambda (s - fixed point)), SinusDynamics -> sine (-lambda sin(angle))."""
    steps = [
        ("cedar.processing.Norm", [("name", "n")]),
        ("cedar.processing.sources.ConstMatrix", [("name", "f"), ("sizes", ["1", "1"]), ("value", "0.25")]),
        ("cedar.processing.StaticGain", [("name", "two"), ("gain factor", "2")]),
        ("cedar.processing.steps.Switch", [("name", "sw")]),
        ("cedar.processing.steps.Switch", [("name", "swb"), ("make binary", "true")]),
        ("cedar.processing.StaticGain", [("name", "minus"), ("gain factor", "-3")]),
        ("cedar.processing.steps.LinearDynamics", [("name", "lin"), ("lambda", "-0.1"), ("fixed point", "1")]),
        ("cedar.processing.steps.SinusDynamics", [("name", "sin"), ("lambda", "-1"), ("fixed point", "0")]),
    ]
    connections = [conn("g.Gauss input", "n.input"), conn("g.Gauss input", "two.input"), conn("g.Gauss input", "sw.input 1"), conn("two.output", "sw.input 2"),
                   conn("f.matrix", "sw.factor"), conn("g.Gauss input", "swb.input 1"), conn("two.output", "swb.input 2"), conn("f.matrix", "minus.input"),
                   conn("minus.output", "swb.factor"), conn("n.output", "lin.speed"), conn("n.output", "sin.angle")]
    report, compiled = _imported(tmp_path, steps, connections)
    kinds = {r.cedar: r.kind for r in report.rows}
    assert (kinds["n"], kinds["sw"], kinds["lin"], kinds["sin"]) == ("norm", "switch", "transfer_function", "sine")
    s = float(norm(G))
    assert compiled.read("n").shape == (1,) and abs(compiled.read("n")[0] - s) <= 1e-12
    assert np.abs(compiled.read("sw")[0] - cedar_switch(G, 2 * G, 0.25)).max() <= 1e-15  # 0.25 G + 0.75 (2 G)
    assert np.abs(compiled.read("swb")[0] - cedar_switch(G, 2 * G, -0.75, binary=True)).max() <= 1e-15  # sign: -G + 2 (2 G)
    assert np.abs(compiled.read("swb")[0] - 3 * G).max() <= 1e-15
    assert abs(compiled.read("lin")[0] - linear_dynamics(s, -0.1, 1.0)) <= 1e-15 and abs(compiled.read("sin")[0] - sinus_dynamics(s, -1.0)) <= 1e-15


def test_a_one_cell_box_input_is_0d_as_in_cedar(tmp_path):
    """Cedar's getDimensionalityOf: a 1 x 1 matrix is 0-D, so a BoxInput or GaussInput of sizes [1] (or [1, 1]) feeds
    the 0-D slots of ScalarsToVector; dfc imports it as a boost of its one value (a box: amplitude inside, else reference)."""
    steps = [
        ("cedar.processing.sources.BoxInput", [("name", "b"), ("dimensionality", "1"), ("sizes", ["1"]), ("amplitude", "3"), ("reference level", "0.5"), ("widths", ["1"]), ("left bounds", ["0"])]),
        ("cedar.processing.sources.BoxInput", [("name", "off"), ("dimensionality", "2"), ("sizes", ["1", "1"]), ("amplitude", "3"), ("reference level", "0.5"), ("widths", ["1", "1"]), ("left bounds", ["1", "0"])]),
        ("cedar.processing.steps.Sum", [("name", "s")]),
        ("cedar.processing.ScalarsToVector", [("name", "sv"), ("number of vector entries", "3")]),
        ("cedar.processing.sources.GaussInput", [("name", "g1"), ("dimensionality", "1"), ("sizes", ["1"]), ("amplitude", "2"), ("centers", ["1"]), ("sigma", ["1"]), ("cyclic", "false")]),
    ]
    connections = [conn("b.box input", "s.terms"), conn("off.box input", "s.terms"), conn("s.sum", "sv.scalar 0"), conn("off.box input", "sv.scalar 1"),
                   conn("g1.Gauss input", "sv.scalar 2")]
    report, compiled = _imported(tmp_path, steps, connections)
    kinds = {r.cedar: r.kind for r in report.rows}
    assert kinds["b"] == kinds["g1"] == "boost" and "1 x 1" in next(r.note for r in report.rows if r.cedar == "b")
    assert compiled.read("b").shape == (1,) and np.array_equal(compiled.read("sv")[0][:2], [3.5, 0.5])  # 3 + 0.5 (off: its box outside)
    assert abs(compiled.read("sv")[0][2] - 2 * np.exp(-0.5)) <= 1e-15 and compiled.read("sv")[0][2] == gauss_input((1,), [1], [1], 2.0, False)[0]


def test_an_empty_dimension_mapping_of_a_1d_input_stops_the_import(tmp_path):
    """Cedar fills an empty mapping when the input connects (ProjectionMapping::initialize); dfc does not yet, and
    says so, for an input with dimensions (of a one-cell input, 0-D, the empty mapping is right: the corpus's
    perf_Projection/base.json runs)."""
    source = tmp_path / "p.json"
    source.write_text(encode([("meta", [("format", "1")]), ("steps", [
        ("cedar.processing.sources.GaussInput", [("name", "source"), ("dimensionality", "1"), ("sizes", ["5"]), ("amplitude", "1"), ("centers", ["3"]), ("sigma", ["3"]), ("cyclic", "false")]),
        ("cedar.processing.Projection", [("name", "projection"), ("dimension mapping", ""), ("output dimensionality", "0"), ("output dimension sizes", ""), ("compression type", "SUM")]),
    ]), ("connections", [conn("source.Gauss input", "projection.input")])]))
    with pytest.raises(CedarImportError, match="`dimension mapping` has 0 entries but the input has 1 dimension"):
        import_cedar(source, tmp_path / "out")
