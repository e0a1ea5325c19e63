"""The compiled step function equals the reference interpreter (1e-12 in float64) and batches equal
single runs, on every example and on randomly generated architectures."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dfc
from dfc.graph.network import build_network
from dfc.reference import ReferenceInterpreter
from dfc.semantics.cedar.convolution_input import convolve_with_kernel
from dfc.semantics.cedar.slicing import slice_range

EXAMPLES = sorted(p for p in Path("examples").glob("*.yaml"))


def _outputs(network):
    for node in network.nodes.values():
        if node.element is None or node.kind == "gauss_input":
            continue
        for output in node.element.outputs:
            yield node.id, output
        if node.kind == "field":
            yield node.id, "input"  # the drive h + every input, a probe of both steppers


def _max_difference(compiled, reference, network) -> float:
    """Largest difference, relative where the values exceed 1 (float64 resolves ~1e-16 of a value)."""
    worst = 0.0
    for element, output in _outputs(network):
        ref = reference.read(element, output)
        scale = np.maximum(1.0, np.abs(ref))
        worst = max(worst, float(np.max(np.abs(compiled.read(element, output) - ref) / scale)))
    return worst


def _drive(steppers, network, steps: int, seed: int) -> float:
    rng = np.random.default_rng(seed)
    ports = {p: n.shape for p, n in steppers[0].input_ports.items()}
    worst = 0.0
    for _ in range(steps):
        for port, shape in ports.items():
            value = rng.uniform(0, 2, (steppers[0].batch,) + tuple(shape))
            for s in steppers:
                s.set_input(port, value)
        for s in steppers:
            s.step()
        worst = max(worst, _max_difference(steppers[0], steppers[1], network))
    return worst


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
@pytest.mark.parametrize("method", [None, "matrix", "banded", "taps", "fft"])
def test_compiled_equals_reference_on_every_example(path, method):
    network = dfc.network(str(path))
    compiled = dfc.compile(network, batch=2, seeds=[11, 12], convolution=method)
    reference = ReferenceInterpreter(network, batch=2, seeds=[11, 12])
    assert _drive([compiled, reference], network, steps=60, seed=1) <= 1e-12


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_a_batch_equals_its_instances_run_alone(path):
    network = dfc.network(str(path))
    batch = dfc.compile(network, batch=3, seeds=[5, 6, 7])
    singles = [dfc.compile(network, batch=1, seeds=[s]) for s in (5, 6, 7)]
    rng = np.random.default_rng(0)
    for _ in range(40):
        for port, node in batch.input_ports.items():
            value = rng.uniform(0, 2, (3,) + tuple(node.shape))
            batch.set_input(port, value)
            for b, single in enumerate(singles):
                single.set_input(port, value[b : b + 1])
        batch.step()
        for single in singles:
            single.step()
    for element, output in _outputs(network):
        for b, single in enumerate(singles):
            assert np.array_equal(batch.read(element, output)[b], single.read(element, output)[0]), (element, output, b)


def test_float32_stays_close_to_float64():
    network = dfc.network("examples/field_2d.yaml")
    a = dfc.compile(network, dtype="float32", seed=1)
    b = dfc.compile(network, dtype="float64", seed=1, noise="numpy")
    a.run(50)
    b.run(50)
    assert a.read("u", "activation").dtype == np.float32
    assert np.abs(a.read("u", "activation") - b.read("u", "activation")).max() < 0.05


# ---------------------------------------------------------------------------------------------
# Random architectures

SIGMOIDS = [
    {"kind": "abs", "beta": 10.0, "threshold": 0.0},
    {"kind": "exp", "beta": 4.0, "threshold": -0.5},
    {"kind": "heaviside", "threshold": 0.0},
    {"kind": "relu", "beta": 0.5, "threshold": 0.2},
]


@st.composite
def kernels(draw, ndim: int):
    kind = draw(st.sampled_from(["gauss", "dog", "box"]))
    if kind == "gauss":
        return {"kind": "gauss", "amplitude": draw(st.floats(-2, 2)), "sigma": draw(st.floats(0.6, 3)), "limit": draw(st.sampled_from([3.0, 5.0]))}
    if kind == "dog":
        return {"kind": "dog", "excitatory": {"amplitude": 2.0, "sigma": 1.0}, "inhibitory": {"amplitude": -1.0, "sigma": draw(st.floats(2, 4))}}
    return {"kind": "box", "amplitude": draw(st.floats(-1, 1)), "width": draw(st.integers(1, 4))}


def _shape(element: dict) -> list:
    if element["kind"] == "scalars_to_vector":
        return [element["size"]] if element["size"] > 1 else []
    return [len(element["values"])] if element["kind"] == "const_vector" else element.get("shape", [])


@st.composite
def architectures(draw):
    shapes = draw(st.lists(st.sampled_from([[], [7], [12], [5, 8], [6, 6], [1], [1, 8]]), min_size=2, max_size=5))
    elements, couplings = {}, []
    for i, shape in enumerate(shapes):
        sigmoid = draw(st.sampled_from(SIGMOIDS))
        bounded = sigmoid["kind"] != "relu"
        spec = {
            "kind": "field",
            "shape": shape,
            "tau": f"{draw(st.sampled_from([60, 100, 200]))} ms",
            "resting_level": draw(st.floats(-3, 0)),
            "sigmoid": sigmoid,
            "noise": draw(st.sampled_from([0.0, 0.2])),
            "global_inhibition": draw(st.sampled_from([0.0, -0.05])),
        }
        if bounded and draw(st.booleans()):
            spec["lateral"] = [draw(kernels(len(shape)))]
            spec["border"] = draw(st.sampled_from(["zero", "cyclic", "reflect", "replicate"]))
        elements[f"f{i}"] = spec
    names = list(elements)
    for j in range(draw(st.integers(0, 2))):
        shape = draw(st.sampled_from(shapes))
        elements[f"mt{j}"] = {
            "kind": "memory_trace",
            "shape": shape,
            "tau_build": "200 ms",
            "tau_decay": "1 s",
            "sigmoid": {"kind": "abs", "beta": 5.0, "threshold": 0.3},
            "gate_threshold": draw(st.sampled_from([None, 0.1])),
        }
        sources = [n for n in names if _shape(elements[n]) == shape]
        couplings.append({"from": draw(st.sampled_from(sources)), "to": f"mt{j}"})
        nodes = [n for n in names if _shape(elements[n]) == []]
        if nodes and draw(st.booleans()):
            couplings.append({"from": draw(st.sampled_from(nodes)), "to": f"mt{j}", "slot": "gate"})
        names.append(f"mt{j}")
    mean_free: set[str] = set()  # remove_mean outputs and what only reorders them
    for j in range(draw(st.integers(0, 3))):  # Cedar's TransferFunction, Flip, MatrixSlice, Threshold, Normalization, RemoveMean
        src = draw(st.sampled_from(names))
        shape = _shape(elements[src])
        # a mean-free value is 0 up to rounding where its input is uniform: nothing discontinuous or scale-free reads it
        cancels = src in mean_free
        kind = draw(st.sampled_from((["remove_mean"] if cancels else ["transfer_function", "threshold", "normalization", "remove_mean"]) + (["flip", "matrix_slice"] if len(shape) else [])))
        if kind == "flip":
            elements[f"rv{j}"] = {"kind": "flip", "shape": shape, "flipped": draw(st.lists(st.booleans(), min_size=len(shape), max_size=len(shape)))}
        elif kind == "matrix_slice":
            lower, upper = (draw(st.lists(st.integers(0, n - 1), min_size=len(shape), max_size=len(shape))) for n in (min(shape), max(shape) + 2))
            anchor = draw(st.sampled_from(["absolute", "center"]))
            ranges = [slice_range(n, lo, up, anchor.capitalize()) for n, lo, up in zip(shape, lower, upper)]
            if any(end <= start for start, end in ranges):
                continue
            squeeze = draw(st.booleans())
            sizes = [end - start for start, end in ranges]
            elements[f"rv{j}"] = {"kind": "matrix_slice", "shape": [n for n in sizes if n != 1] if squeeze else sizes, "lower": lower, "upper": upper, "anchor": anchor, "squeeze": squeeze}
        elif kind == "threshold":
            elements[f"rv{j}"] = {"kind": "threshold", "shape": shape, "lower": draw(st.sampled_from([None, -0.2, 0.3])), "upper": draw(st.sampled_from([None, 0.8]))}
        elif kind == "normalization":
            along = draw(st.sampled_from([None, *range(len(shape))]))
            elements[f"rv{j}"] = {"kind": "normalization", "shape": shape, "norm": draw(st.sampled_from(["l1", "l2", "inf"])), "along": along}
        elif kind == "remove_mean":
            elements[f"rv{j}"] = {"kind": "remove_mean", "shape": shape}
        else:
            elements[f"rv{j}"] = {"kind": "transfer_function", "shape": shape, "sigmoid": draw(st.sampled_from(SIGMOIDS))}
        couplings.append({"from": src, "to": f"rv{j}"})
        names.append(f"rv{j}")
        if kind == "remove_mean" or cancels:
            mean_free.add(f"rv{j}")
    resizable = [n for n in names if 1 <= len(_shape(elements[n])) <= 2]
    if resizable and draw(st.booleans()):  # Cedar's Resize: every interpolation, to a field's shape of that dimensionality where one exists
        src = draw(st.sampled_from(resizable))
        ndim = len(_shape(elements[src]))
        to = draw(st.sampled_from([s for s in shapes if len(s) == ndim] or [[3, 5][:ndim]]))
        method = draw(st.sampled_from(["linear", "nearest", "opencv_nearest", "opencv_area", "opencv_cubic", "opencv_lanczos4", "cedar_nd_linear"]))
        elements["rsz"] = {"kind": "resize", "shape": to, "method": method}
        couplings.append({"from": src, "to": "rsz"})
        names.append("rsz")
        if src in mean_free:  # an interpolation of values 0 up to rounding is that too
            mean_free.add("rsz")
    if resizable and draw(st.booleans()):  # Cedar's Convolution by its `kernel` input: another element of the same dimensionality, or 0-D
        src = draw(st.sampled_from(resizable))
        ndim = len(_shape(elements[src]))
        kernel = draw(st.sampled_from([n for n in names if len(_shape(elements[n])) in (0, ndim)]))
        border = draw(st.sampled_from(["zero", "cyclic", "reflect", "replicate"]))
        try:  # a cyclic fold Cedar's OpenCV rejects (an unfolded axis 2 or more cells shorter than the input)
            convolve_with_kernel(np.zeros(_shape(elements[src])), np.zeros(_shape(elements[kernel])), border)
        except ValueError:
            border = "zero"
        elements["kconv"] = {"kind": "kernel_convolution", "shape": _shape(elements[src]), "kernel_shape": _shape(elements[kernel]), "border": border, "alternate_even_centre": draw(st.booleans())}
        couplings += [{"from": src, "to": "kconv"}, {"from": kernel, "to": "kconv", "slot": "kernel", "gain": draw(st.sampled_from([0.1, -0.3]))}]
        names.append("kconv")
        if src in mean_free:
            mean_free.add("kconv")
    if shapes[-1] and draw(st.booleans()):  # Cedar's BoxInput
        n = len(shapes[-1])
        elements["box"] = {"kind": "box_input", "shape": shapes[-1], "widths": draw(st.lists(st.integers(0, 9), min_size=n, max_size=n)),
                           "left_bounds": draw(st.lists(st.integers(0, 8), min_size=n, max_size=n)), "amplitude": draw(st.floats(-2, 2)), "reference": draw(st.sampled_from([0.0, 0.3]))}
        names.append("box")
    if len(shapes[-1]) == 1 and draw(st.booleans()):  # Cedar's ConstVector
        elements["cvec"] = {"kind": "const_vector", "values": draw(st.lists(st.floats(-2, 2), min_size=shapes[-1][0], max_size=shapes[-1][0]))}
        names.append("cvec")
    if len(shapes[-1]) == 2 and min(shapes[-1]) >= 2 and draw(st.booleans()):  # Cedar's SpatialTemplate
        elements["tmpl"] = {"kind": "spatial_template", "shape": shapes[-1], "mu_theta": draw(st.floats(-3, 3)), "sigma_theta": draw(st.floats(0.2, 2)), "mu_r": draw(st.floats(0, 3)), "sigma_r": draw(st.floats(0.5, 5))}
        if draw(st.booleans()):  # the older SpatialTemplate
            elements["tmpl"] |= {"mu_theta": 0.0, "variant": "gaussian_sigmoid", "invert_sides": draw(st.booleans()), "horizontal": draw(st.booleans()),
                                 "sigmoid_weight": draw(st.floats(0, 1)), "sigmoid": draw(st.sampled_from(SIGMOIDS))}
        names.append("tmpl")
    one_d = [n for n in names if len(_shape(elements[n])) == 1 and _shape(elements[n])[0] >= 2 and n not in mean_free]  # a centroid is scale-free
    if one_d and draw(st.booleans()):  # Cedar's SpaceToRateCode reading a 1-D element
        src = draw(st.sampled_from(one_d))
        elements["rate"] = {"kind": "space_to_rate_code", "size": _shape(elements[src])[0], "tau": f"{draw(st.sampled_from([30, 100]))} ms",
                            "lower": draw(st.floats(-5, 0)), "upper": draw(st.floats(1, 50)), "jump": draw(st.booleans())}
        couplings.append({"from": src, "to": "rate", "gain": draw(st.sampled_from([1.0, 40.0]))})
        names.append("rate")
    zero_d = [n for n in names if not _shape(elements[n])]
    if zero_d and draw(st.booleans()):  # Cedar's ScalarsToVector of 0-D elements
        size = draw(st.integers(1, 5))
        elements["vec"] = {"kind": "scalars_to_vector", "size": size}
        for i in sorted(set(draw(st.lists(st.integers(0, size - 1), min_size=1, max_size=size)))):
            couplings.append({"from": draw(st.sampled_from(zero_d)), "to": "vec", "slot": f"scalar_{i}", "gain": draw(st.floats(-2, 2))})
        names.append("vec")
    small = [n for n in names if 1 <= len(_shape(elements[n])) <= 2 and not n.startswith("rate") and n not in mean_free]  # bins: discontinuous
    if small and draw(st.booleans()):  # Cedar's RateMatrixToSpaceCode of a 1-D or 2-D element, read back by a projection
        src = draw(st.sampled_from(small))
        elements["bins"] = {"kind": "rate_to_space_code", "bins": draw(st.integers(1, 6)), "lower": draw(st.floats(-1, 0)), "upper": draw(st.floats(0.5, 2))}
        couplings.append({"from": src, "to": "bins"})
        names.append("bins")
        elements["bins"]["shape"] = _shape(elements[src]) + [elements["bins"]["bins"]]
    if draw(st.booleans()):  # Cedar's ScalarDivision by a divisor away from 0 (a boost)
        src = draw(st.sampled_from([n for n in names if not n.startswith(("bins", "vec"))]))
        elements["dvs"] = {"kind": "boost", "amplitude": draw(st.sampled_from([-2.0, 0.5, 1.5]))}
        elements["quot"] = {"kind": "scalar_division", "shape": _shape(elements[src])}
        couplings += [{"from": src, "to": "quot"}, {"from": "dvs", "to": "quot", "slot": "divisor"}]
        names.append("quot")
    if draw(st.booleans()):  # Cedar's Norm (0-D), SinusDynamics (a sine) and Switch (a blend by a 0-D factor)
        src = draw(st.sampled_from([n for n in names if not n.startswith(("bins", "vec"))]))
        other = draw(st.sampled_from([n for n in names if _shape(elements[n]) in ([], _shape(elements[src])) and not n.startswith(("bins", "vec"))]))
        elements["nrm"] = {"kind": "norm"}
        elements["sin"] = {"kind": "sine", "factor": draw(st.sampled_from([-1.0, 0.5])), "shape": _shape(elements[src])}
        elements["swf"] = {"kind": "boost", "amplitude": draw(st.sampled_from([-0.5, 0.0, 0.3, 1.0]))}
        elements["sw"] = {"kind": "switch", "binary": draw(st.booleans()), "shape": _shape(elements[src])}
        couplings += [{"from": src, "to": "nrm"}, {"from": src, "to": "sin"}, {"from": "sin", "to": "sw"}, {"from": other, "to": "sw", "slot": "other"},
                      {"from": "swf", "to": "sw", "slot": "factor"}, {"from": "nrm", "to": "sw", "slot": "factor", "gain": 0.01}]
        names += ["nrm", "sin", "sw"]
    elements["port"] = {"kind": "input_port", "shape": shapes[0]}
    couplings.append({"from": "port", "to": "f0", "gain": 0.5})
    for _ in range(draw(st.integers(1, 6))):
        src, dst = draw(st.sampled_from(names)), draw(st.sampled_from([n for n in names if n.startswith("f")]))
        s_shape, d_shape = _shape(elements[src]), _shape(elements[dst])
        coupling = {"from": src, "to": dst, "gain": draw(st.floats(-1.5, 1.5))}
        if s_shape == d_shape and s_shape and draw(st.booleans()):
            coupling["kernel"] = draw(kernels(len(s_shape)))
            coupling["border"] = draw(st.sampled_from(["zero", "cyclic"]))
        elif s_shape != d_shape and s_shape:
            coupling["projection"] = {"mapping": ["drop"] * len(s_shape), "compression": draw(st.sampled_from(["sum", "mean", "max", "min"]))}
        elif len(s_shape) == 1 and len(d_shape) == 2 and d_shape[1] == s_shape[0]:
            coupling["projection"] = {"mapping": [1]}
        couplings.append(coupling)
    return {"name": "random", "dt": "20 ms", "seed": draw(st.integers(0, 1000)), "elements": elements, "couplings": couplings}


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=architectures(), method=st.sampled_from([None, "matrix", "banded", "taps", "fft"]))
def test_compiled_equals_reference_on_random_architectures(tmp_path, data, method):
    path = tmp_path / "random.yaml"
    path.write_text(yaml.safe_dump(data))
    network = build_network(dfc.load(path))
    compiled = dfc.compile(network, batch=2, seeds=[1, 2], convolution=method)
    reference = ReferenceInterpreter(network, batch=2, seeds=[1, 2])
    assert _drive([compiled, reference], network, steps=25, seed=3) <= 1e-12


def test_kernel_terms_shared_between_couplings_keep_their_own_taps(tmp_path):
    """Regression (found by hypothesis): two couplings with the same difference of Gaussians on one source
    share both terms; each shared term must keep its own taps."""
    path = tmp_path / "shared.yaml"
    path.write_text(yaml.safe_dump({
        "name": "shared", "dt": "20 ms",
        "elements": {
            "f0": {"kind": "field", "shape": [7], "tau": "60 ms", "resting_level": 0.0, "sigmoid": {"kind": "relu", "beta": 0.5, "threshold": 0.2}},
            "f1": {"kind": "field", "shape": [7], "tau": "60 ms", "resting_level": 0.0, "sigmoid": {"kind": "abs", "beta": 10.0}},
            "port": {"kind": "input_port", "shape": [7]},
        },
        "couplings": [
            {"from": "port", "to": "f0", "gain": 0.5},
            {"from": "port", "to": "f1", "gain": 0.7},
        ] + [{"from": "f1", "to": "f0", "gain": g, "border": "cyclic",
              "kernel": {"kind": "dog", "excitatory": {"amplitude": 2.0, "sigma": 1.0}, "inhibitory": {"amplitude": -1.0, "sigma": 2.0}}} for g in (0.3, 1.0)],
    }))
    network = build_network(dfc.load(path))
    compiled = dfc.compile(network, batch=2, seeds=[1, 2])
    assert [c.method for c in compiled.convolutions].count("shared") == 2
    assert _drive([compiled, ReferenceInterpreter(network, batch=2, seeds=[1, 2])], network, steps=25, seed=3) <= 1e-12
