"""``dfc import-cedar``: parity with the real Cedar library, independent integrations, mid.json, errors.

* Every sim of ../shared/cedar-validation (real Cedar 6.1.0 outputs) is imported and run by its
  protocol (u = h, 500 steps with inputs, every GaussInput amplitude to 0 without reset, 500 more); each
  CSV Cedar gave must match to 2e-4 with the same bump / no-bump state.
* With dt < tau (where ordering and dt/tau errors show), imported sims and a small multi-class Cedar file
  (groups, Preshapes, IterativeBoost, Projection, Sum, Boost, Box, borders, a plugin port) are held to
  plain NumPy integrations of Cedar's equations written here from docs/import-cedar.md.
* The paper's mid.json: all 164 steps in the table, the wiring equal to the reference inventory's 220
  step-to-step edges (less the 4 ignored ``inhibition`` inputs), valid, compiles, 500 steps finite.
* Malformed inputs: a clear error naming the element, exit 1, no output directory.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

import dfc
from dfc.io.cedar import CedarImportError, import_cedar

ROOT = Path(__file__).resolve().parents[2]
SHARED = ROOT.parent / "shared"  # the read-only ground truth lies beside the repository
VALIDATION = SHARED / "cedar-validation"
MID = SHARED / "cedar" / "mid.json"
INVENTORY = SHARED / "reference" / "mid_inventory.json"
DFC = [sys.executable, "-m", "dfc.cli.main"]  # the CLI of the interpreter running the tests, wherever it lies
SIMS = [(d, s) for d in ("1d", "2d") for s in json.loads((VALIDATION / d / "manifest.json").read_text())["sims"]]


# ----------------------------------------------------------------------------------------------
# Cedar's equations, written out again (docs/import-cedar.md, cedar-semantics §2)


def cedar_gauss_taps(sigma: float, limit: float, shift: float = 0.0) -> np.ndarray:
    n = math.ceil(limit * sigma)
    n += n % 2 == 0
    x = np.arange(n) - n // 2 - shift
    taps = np.exp(-(x**2) / (2 * sigma**2))
    return taps / taps.sum()


PAD = {"cyclic": "wrap", "zero": "constant", "reflect": "symmetric", "replicate": "edge"}


def convolve_axis(f: np.ndarray, taps: np.ndarray, axis: int, border: str) -> np.ndarray:
    """out[i] = sum_j taps[j] f[i - (j - r)], the window centred at r = len // 2, padded per border."""
    r = len(taps) // 2
    pad = [(0, 0)] * f.ndim
    pad[axis] = (r, r)
    g = np.pad(f, pad, mode=PAD[border])
    n = f.shape[axis]
    return sum(w * np.take(g, np.arange(n) + 2 * r - j, axis=axis) for j, w in enumerate(taps))


def gauss_conv(f: np.ndarray, amplitude: float, sigmas: list, limit: float, border: str) -> np.ndarray:
    out = f
    for axis, sigma in enumerate(sigmas):
        out = convolve_axis(out, cedar_gauss_taps(sigma, limit), axis, border)
    return amplitude * out


def transfer(kind: str, x: np.ndarray, beta: float = 100.0, theta: float = 0.0) -> np.ndarray:
    if kind == "AbsSigmoid":
        y = beta * (x - theta)
        return 0.5 * (1 + y / (1 + np.abs(y)))
    if kind == "ExpSigmoid":
        with np.errstate(over="ignore"):
            return 1 / (1 + np.exp(-beta * (x - theta)))
    assert kind == "HeavisideSigmoid"
    return (x > theta).astype(float)


def gauss_input(shape: tuple, centers: list, sigmas: list, amplitude: float, cyclic: bool) -> np.ndarray:
    out = np.full(shape, amplitude)
    for axis, (n, c, s) in enumerate(zip(shape, centers, sigmas)):
        d = np.abs(np.arange(n) - c)
        d = np.minimum(d, n - d) if cyclic else d
        out = out * np.exp(-(d**2) / (2 * s**2)).reshape([n if a == axis else 1 for a in range(len(shape))])
    return out


def reference_sim(params: dict, dt: float, steps: int, stimulus: bool, u: np.ndarray) -> np.ndarray:
    """One phase of a validation sim: Euler steps of Cedar's field equation from u."""
    shape = tuple(params["sizes"])
    sig = params["sigmoid"]
    s = sum(gauss_input(shape, i["centers"], i["sigma"], i["amplitude"], i["cyclic"]) for i in params["inputs"]) if stimulus else 0.0
    border = params["border"].lower()
    for _ in range(steps):
        f = transfer(sig["type"], u, sig["beta"], sig["threshold"])
        lateral = sum(gauss_conv(f, k["amplitude"], k["sigmas"], k["limit"], border) for k in params["kernels"])
        u = u + dt / params["tau"] * (-u + params["h"] + lateral + params["global_inhibition"] * f.sum() + s)
    return u


# ----------------------------------------------------------------------------------------------
# Helpers


def run_protocol(main: Path, gauss_inputs: list[str], field: str, steps: int = 500, dtype: str = "float64") -> tuple[np.ndarray, np.ndarray]:
    """The suite's protocol: `steps` with the inputs, then every GaussInput amplitude 0 (no reset)."""
    with_input = dfc.compile(dfc.load(main), dtype=dtype)
    with_input.run(steps)
    first = with_input.read(field, "activation")[0].copy()
    without = dfc.compile(dfc.load(main, overrides=[f"{g}.amplitude=0" for g in gauss_inputs]), dtype=dtype)
    without.load_state_dict(with_input.state_dict())
    without.run(steps)
    return first, without.read(field, "activation")[0].copy()


def imported(tmp_path: Path, source: Path, name: str = "out", **kw):
    out = tmp_path / name
    report = import_cedar(source, out, **kw)
    gauss = [r.names[0] for r in report.rows if r.kind == "gauss_input"]
    fields = [r.names[0] for r in report.rows if r.kind == "field"]
    return out / "main.yaml", report, gauss, fields


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([*DFC, *args], capture_output=True, text=True, timeout=120)


# ----------------------------------------------------------------------------------------------
# Parity with Cedar


@pytest.mark.parametrize("dtype", ["float64", "float32"])
@pytest.mark.parametrize(("folder", "sim"), SIMS, ids=[f"{d}/{s['sim']}" for d, s in SIMS])
def test_parity_with_cedar(tmp_path, folder, sim, dtype):
    main, report, gauss, fields = imported(tmp_path, VALIDATION / folder / f"{sim['sim']}.json", dt="25 ms")
    assert len(report.rows) == 1 + len(sim["params"]["inputs"]) and len(fields) == 1
    phases = dict(zip(("with_stimulus", "without_stimulus"), run_protocol(main, gauss, fields[0], dtype=dtype)))
    checked = 0
    for phase, u in phases.items():
        csv = VALIDATION / folder / f"{sim['sim']}_{phase}.csv"
        if not csv.exists():
            continue
        cedar = np.loadtxt(csv, delimiter=",").reshape(u.shape)
        assert np.abs(u - cedar).max() <= 2e-4, f"{phase}: max |du| = {np.abs(u - cedar).max():.3g}"
        assert (u.max() > 0) == (cedar.max() > 0), f"{phase}: bump state differs"
        checked += 1
    assert checked == len([f for f in sim["files"] if f["local"].endswith(".csv") and "/" not in f["local"]])


@pytest.mark.parametrize("sim_id", ["1d/sim_045_sigmoid_b100", "1d/sim_028_heaviside", "1d/sim_094_abssigmoid_b100", "2d/sim_041_sigmoid_b100"])
def test_dt_smaller_than_tau_matches_independent_integration(tmp_path, sim_id):
    folder, name = sim_id.split("/")
    params = next(s for d, s in SIMS if d == folder and s["sim"] == name)["params"]
    main, _, gauss, fields = imported(tmp_path, VALIDATION / folder / f"{name}.json", dt="5 ms")
    assert dfc.load(main).dt_ms == 5.0
    u0 = np.full(tuple(params["sizes"]), params["h"])
    for steps in (7, 120):
        first, second = run_protocol(main, gauss, fields[0], steps=steps)
        ref_first = reference_sim(params, 5.0, steps, True, u0)
        ref_second = reference_sim(params, 5.0, steps, False, ref_first)
        assert np.abs(first - ref_first).max() < 1e-9
        assert np.abs(second - ref_second).max() < 1e-9
        assert np.abs(first - u0).max() > 0.5  # far from rest: the transient, not a fixed point, is compared


# ----------------------------------------------------------------------------------------------
# A small Cedar file with every other class, in a group with connectors and a plugin port


def encode(value) -> str:
    """JSON text where a list of (key, value) pairs is an object, so keys can repeat as in Cedar files."""
    if isinstance(value, list) and value and all(isinstance(x, tuple) for x in value):
        return "{" + ", ".join(f"{json.dumps(k)}: {encode(v)}" for k, v in value) + "}"
    if isinstance(value, list):
        return "[" + ", ".join(encode(v) for v in value) + "]"
    return json.dumps(value)


def gauss_kernel(amplitude, sigmas, limit, shifts=None):
    n = len(sigmas)
    return ("cedar.aux.kernel.Gauss", [("dimensionality", str(n)), ("anchor", ["0"] * n), ("amplitude", str(amplitude)), ("sigmas", [str(x) for x in sigmas]),
                                       ("normalize", "true"), ("shifts", [str(x) for x in shifts or [0] * n]), ("limit", str(limit))])


def neural_field(name, sizes, tau, h, sigmoid, gi, kernels, border="Zero"):
    return ("cedar.dynamics.NeuralField", [
        ("name", name), ("activation as output", "false"), ("dimensionality", str(len(sizes))), ("sizes", [str(s) for s in sizes] or ""),
        ("time scale", str(tau)), ("resting level", str(h)), ("input noise gain", "0"), ("multiplicative noise (input)", "false"),
        ("multiplicative noise (activation)", "false"), ("sigmoid", sigmoid), ("global inhibition", str(gi)), ("lateral kernels", kernels),
        ("lateral kernel convolution", [("borderType", border), ("mode", "Same"), ("engine", [("type", "cedar.aux.conv.OpenCV")]), ("alternate even kernel center", "false")]),
        ("noise correlation kernel", [("dimensionality", "1"), ("amplitude", "0"), ("sigmas", ["3"]), ("limit", "5")]),
    ])


def sig(kind, beta=None, theta=0):
    return [("type", f"cedar.aux.math.{kind}"), ("threshold", str(theta))] + ([("beta", str(beta))] if beta is not None else [])


def conn(source, target):
    return [("source", source), ("target", target)]


N = 30
CTL = [
    ("meta", [("format", "1")]),
    ("steps", [
        neural_field("node", [], 30, -1.5, sig("ExpSigmoid", 5), -0.2, [gauss_kernel(1, [3], 5)]),
        ("cedar.dynamics.Preshape", [("name", "trace"), ("dimensionality", "0"), ("sizes", ""), ("time scale build up", "1500"), ("time scale decay", "400"), ("sigmoid", sig("AbsSigmoid", 1000, 0.5))]),
        ("IterativeBoost", [("name", "ramp up"), ("Boost Step", "0.002"), ("Boost Limit", "0.5")]),
        ("cedar.processing.StaticGain", [("name", "ext gain"), ("gain factor", "1")]),
        ("RosFloat", [("name", "ext"), ("Topic name", "/test/ext")]),
    ]),
    ("connectors", [("drive", "true"), ("gate", "false"), ("ramp", "false")]),
    ("connections", [
        conn("drive.output", "node.input"), conn("ext.Value", "ext gain.input"), conn("ext gain.output", "node.input"),
        conn("node.sigmoided activation", "ramp up.ready"), conn("node.sigmoided activation", "gate.input"),
        conn("drive.output", "trace.input"), conn("trace.activation", "ramp up.peak stop"), conn("ramp up.boost", "ramp.input"),
    ]),
]
MIXED = [
    ("meta", [("format", "1")]),
    ("steps", [
        ("cedar.processing.sources.GaussInput", [("name", "stim"), ("dimensionality", "1"), ("sizes", [str(N)]), ("amplitude", "6"), ("centers", ["10"]), ("sigma", ["2"]), ("cyclic", "false")]),
        neural_field("u", [N], 50, -3, sig("AbsSigmoid", 4), -0.05, [gauss_kernel(2, [2], 3), gauss_kernel(-1, [4], 5)], border="Reflect"),
        ("cedar.processing.steps.Convolution", [("name", "conv"), ("kernels", [gauss_kernel(1.5, [1.5], 5, shifts=[1])]),
                                                ("convolution", [("borderType", "Zero"), ("mode", "Same"), ("engine", [("type", "cedar.aux.conv.OpenCV")])])]),
        ("cedar.processing.Projection", [("name", "peak"), ("dimension mapping", [("0", "4294967295")]), ("output dimensionality", "0"), ("output dimension sizes", ""), ("compression type", "MAXIMUM")]),
        ("cedar.processing.StaticGain", [("name", "g"), ("gain factor", "2")]),
        ("Preshape", [("name", "mem"), ("dimensionality", "1"), ("choice", "1"), ("sizes", [str(N)]), ("time scale build up", "200"), ("time scale decay", "800"), ("sigmoid", sig("HeavisideSigmoid", theta=0.5))]),
        ("cedar.processing.Projection", [("name", "expand"), ("dimension mapping", ""), ("output dimensionality", "1"), ("output dimension sizes", [str(N)]), ("compression type", "SUM")]),
        ("cedar.processing.steps.Sum", [("name", "s")]),
        neural_field("v", [N], 40, -2, sig("HeavisideSigmoid"), -0.02, [("cedar.aux.kernel.Box", [("dimensionality", "1"), ("anchor", ["0"]), ("amplitude", "0.5"), ("widths", ["3"])])], border="Cyclic"),
        ("cedar.processing.sources.Boost", [("name", "b"), ("strength", "0.3"), ("active", "true"), ("deactivate on reset", "false")]),
        ("FooSensor", [("name", "foo"), ("Topic", "/foo")]),  # plugins dfc does not know: ports from their connections
        ("BarSink", [("name", "bar")]),
        ("cedar.processing.StaticGain", [("name", "loose"), ("gain factor", "3")]),  # connected to nothing
    ]),
    ("triggers", [("cedar.processing.LoopedTrigger", [("name", "main"), ("step size", "0.005 s"), ("fake Euler step size", "0.005 s"), ("loop mode", "fake deltaT"), ("listeners", ["u", "v", "mem", "ctl"])])]),
    ("groups", [("ctl", CTL)]),
    ("connections", [
        conn("stim.Gauss input", "u.input"), conn("u.sigmoided activation", "conv.matrix"), conn("u.sigmoided activation", "peak.input"),
        conn("peak.output", "g.input"), conn("g.output", "ctl.drive"), conn("ctl.gate", "mem.peak detector"), conn("conv.result", "mem.input"),
        conn("ctl.gate", "expand.input"), conn("expand.output", "s.terms"), conn("conv.result", "s.terms"), conn("s.sum", "v.input"),
        conn("ctl.ramp", "v.input"), conn("b.boost", "v.input"), conn("foo.reading", "v.input"), conn("u.sigmoided activation", "bar.field"),
    ]),
]


def mixed_reference(steps: int, ext: float, state: dict | None = None) -> list[dict]:
    """Cedar's equations for MIXED, dfc's synchronous order (outputs from the pre-update state), dt 5 ms."""
    dt = 5.0
    x = state or {"u": np.full(N, -3.0), "v": np.full(N, -2.0), "node": -1.5, "trace": 0.0, "ib": 0.0, "mem": np.zeros(N)}
    stim = gauss_input((N,), [10], [2], 6.0, False)
    c_node = cedar_gauss_taps(3, 5)[7]
    history = []
    for _ in range(steps):
        fu = transfer("AbsSigmoid", x["u"], 4)
        fv = transfer("HeavisideSigmoid", x["v"])
        fnode = float(transfer("ExpSigmoid", np.array(x["node"]), 5))
        conv = 1.5 * convolve_axis(fu, cedar_gauss_taps(1.5, 5, shift=1), 0, "zero")
        drive = 2.0 * fu.max()
        s = conv + fnode
        lat_u = gauss_conv(fu, 2, [2], 3, "reflect") + gauss_conv(fu, -1, [4], 5, "reflect")
        lat_v = 0.5 * convolve_axis(fv, np.ones(3), 0, "cyclic")
        new = {
            "u": x["u"] + dt / 50 * (-x["u"] - 3 + lat_u - 0.05 * fu.sum() + stim),
            "v": x["v"] + dt / 40 * (-x["v"] - 2 + lat_v - 0.02 * fv.sum() + s + x["ib"] + 0.3),
            "node": x["node"] + dt / 30 * (-x["node"] - 1.5 + c_node * fnode - 0.2 * fnode + drive + ext),
        }
        sm = transfer("HeavisideSigmoid", conv, theta=0.5)
        new["mem"] = x["mem"] + (fnode * (dt / 200 * (conv - x["mem"]) * sm - dt / 800 * x["mem"] * (1 - sm)) if fnode > 0.1 else 0.0)
        st = float(transfer("AbsSigmoid", np.array(drive), 1000, 0.5))
        new["trace"] = x["trace"] + dt / 1500 * (drive - x["trace"]) * st - dt / 400 * x["trace"] * (1 - st)
        new["ib"] = 0.0 if fnode <= 0.8 else (x["ib"] if x["trace"] > 0.8 else min(x["ib"] + 0.002, 0.5))
        x = new
        history.append(x)
    return history


MIXED_STATES = {"u": "u", "v": "v", "mem": "mem", "node": "ctl.node", "trace": "ctl.trace", "ib": "ctl.ramp_up"}


def test_mixed_classes_match_independent_integration(tmp_path):
    source = tmp_path / "mixed.json"
    source.write_text(encode(MIXED))
    main, report, _, _ = imported(tmp_path, source)
    arch = dfc.load(main)
    assert arch.dt_ms == 5.0 and set(arch.input_ports()) == {"ctl_ext", "foo"} and set(arch.output_ports()) == {"bar"}
    kinds = {r.cedar: r.kind for r in report.rows}
    assert kinds["ctl/ext"] == kinds["foo"] == "input_port" and kinds["bar"] == "output_port" and kinds["loose"] == "sum"
    assert arch.elements["foo"].spec.shape == arch.elements["bar"].spec.shape == [N]
    compiled = dfc.compile(arch)
    compiled.set_input("ctl_ext", 0.2)
    reference = mixed_reference(600, 0.2)
    for step in range(600):
        compiled.step()
        if step % 25 == 24 or step < 5:
            for key, path in MIXED_STATES.items():
                got = compiled.read(path, "activation")[0]
                assert np.abs(got - reference[step][key]).max() < 1e-9, f"{key} at step {step + 1}"
    final = reference[-1]
    # every mechanism was exercised: node on, boost ramped then held, gated memory and trace built, v bumped
    assert final["node"] > 0.3 and 0 < final["ib"] < 0.5 and final["trace"] > 0.8 and final["mem"].max() > 0.3 and final["v"].max() > 0
    assert any(0 < h["ib"] < final["ib"] for h in reference)


def test_with_data_starts_from_the_saved_state(tmp_path):
    source = tmp_path / "mixed.json"
    source.write_text(encode(MIXED))
    mem = np.linspace(0.0, 0.6, N)
    (tmp_path / "mixed.json.data").write_text(encode([
        ("mem", [("OUTPUT", [("activation", "Mat,CV_32F,30,1\n" + ",".join(f"{v:.6g}" for v in mem))])]),
        ("ctl", [("trace", [("OUTPUT", [("activation", "Mat,CV_32F,1,1\n0.25")])])]),
    ]))
    main, report, _, _ = imported(tmp_path, source, with_data=True)
    rows = {r.cedar: r.note for r in report.rows}
    assert "mixed.json.data" in rows["mem"] and "mixed.json.data" in rows["ctl/trace"]
    assert (main.parent / "main.mem.npy").exists()
    compiled = dfc.compile(dfc.load(main))
    assert np.array_equal(compiled.read("mem", "activation")[0], np.array([float(f"{v:.6g}") for v in mem]))
    assert compiled.read("ctl.trace", "activation")[0] == 0.25
    compiled.run(40)
    start = {"u": np.full(N, -3.0), "v": np.full(N, -2.0), "node": -1.5, "trace": 0.25, "ib": 0.0, "mem": np.array([float(f"{v:.6g}") for v in mem])}
    reference = mixed_reference(40, 0.0, start)[-1]
    for key, path in MIXED_STATES.items():
        assert np.abs(compiled.read(path, "activation")[0] - reference[key]).max() < 1e-9, key


# ----------------------------------------------------------------------------------------------
# The paper's architecture

EXPECTED_KINDS = {
    "cedar.dynamics.NeuralField": "field", "cedar.processing.StaticGain": "gain", "cedar.processing.Projection": "projection",
    "cedar.processing.steps.Convolution": "convolution", "cedar.dynamics.Preshape": "memory_trace", "Preshape": "memory_trace",
    "cedar.processing.sources.Boost": "boost", "cedar.processing.sources.GaussInput": "gauss_input", "IterativeBoost": "iterative_boost",
    "RosFloat": "input_port", "RosBool": "input_port", "ErrorSubscriber": "input_port", "RosGoalSubscriber": "input_port", "RosScene": "input_port",
    "PosToField": "input_port + output_port", "MotorTwoDim": "output_port", "RosFloatPublisher": "output_port", "RosDatas": "output_port",
    "RosGoalPublisher": "output_port", "RosGoalContPub": "output_port", "RosHebbian": "output_port",
}


@pytest.fixture(scope="module")
def mid(tmp_path_factory):
    out = tmp_path_factory.mktemp("mid")
    return import_cedar(MID, out / "plain"), import_cedar(MID, out / "data", with_data=True)


def test_mid_mapping_table_accounts_for_every_step(mid):
    report, _ = mid
    inventory = json.loads(INVENTORY.read_text())
    assert len(report.rows) == 164
    assert sorted(r.cedar for r in report.rows) == sorted(e["fq"] for e in inventory["elements"])
    assert {r.cls: r.kind for r in report.rows} == EXPECTED_KINDS
    assert sum(n for (cls, _), n in report.counts().items()) == 164
    assert all(r.names and r.file for r in report.rows)
    custom = [r for r in report.rows if r.cls == "Preshape"]
    assert len(custom) == 7 and all("gate_threshold" not in r.note and "choice 1" in r.note for r in custom)
    assert sum("inhibition" in r.note for r in custom) == 4
    assert sum("inhibition" in o for o in report.omitted) == 4 and sum("carries nothing" in o for o in report.omitted) == 2
    table = report.table()
    assert "real deltaT" in table and "cannot be reproduced" in table and "164 Cedar steps" in table
    assert all(r.cedar in table for r in report.rows)
    assert "wall-clock" in (Path(report.out_dir) / "main.yaml").read_text()


def _module_path(rel: str) -> str:
    return "" if rel == "main.yaml" else rel.removesuffix(".yaml").replace("/", ".")


def test_mid_wiring_equals_the_inventory(mid):
    """Following dfc's couplings through connector and re-export ports gives Cedar's 220 step-to-step
    edges, less the 4 into the custom Preshape's ignored `inhibition` slot."""
    from dfc.io.cedar_steps import CLASSES
    from dfc.lang.schema import SLOTS

    report, _ = mid
    arch = dfc.load(Path(report.out_dir) / "main.yaml")
    cedar_of, cls_of = {}, {}
    for r in report.rows:
        module = _module_path(r.file)
        for name in r.names:
            cedar_of[f"{module}.{name}" if module else name] = r.cedar
        cls_of[r.cedar] = r.cls
    assert all(not c.steps for c in arch.connections)
    found = []
    for c in arch.connections:
        if c.source not in cedar_of:
            continue
        frontier = [(c.target, c.slot)]
        while frontier:
            target, slot = frontier.pop()
            if target in cedar_of:
                kind = arch.elements[target].kind
                found.append((cedar_of[c.source], cedar_of[target], None if kind.endswith("_port") else slot))
            else:
                frontier += [(d.target, d.slot) for d in arch.connections if d.source == target]
    expected = []
    for e in json.loads(INVENTORY.read_text())["connections_flat"]:
        cls = cls_of[e["target"]]
        if cls not in CLASSES:
            expected.append((e["source"], e["target"], None))
        elif CLASSES[cls].inputs[e["target_slot"]] is not None:
            expected.append((e["source"], e["target"], CLASSES[cls].inputs[e["target_slot"]]))
    assert len(expected) == 216
    assert sorted(found, key=str) == sorted(expected, key=str)
    assert {SLOTS[arch.elements[p].kind][0] for p in cedar_of if arch.elements[p].kind == "field"} == {"input"}


def test_mid_shapes_equal_the_inventory():
    from dfc.io.cedar_graph import Graph, Node
    from dfc.io.cedar_json import read_architecture

    graph = Graph(read_architecture(MID))
    for element in json.loads(INVENTORY.read_text())["elements"]:
        node = Node("" if element["group"] == "(root)" else element["group"], element["name"], "step")
        shapes = {list(s) == element["output shape"] for end, s in graph.shapes.items() if end.node == node}
        assert shapes == ({True} if element["output shape"] is not None else set()), element["fq"]


def test_mid_compiles_and_runs_10_s(mid):
    plain, with_data = mid
    for report in (plain, with_data):
        arch = dfc.load(Path(report.out_dir) / "main.yaml")
        assert arch.dt_ms == 20.0
        assert len(arch.input_ports()) == 14 and len(arch.output_ports()) == 12
        compiled = dfc.compile(arch, seed=3)
        compiled.run(500)
        states = [n for n in compiled.network.nodes.values() if n.kind in ("field", "memory_trace", "iterative_boost")]
        assert len(states) == 38 + 16 + 2
        for node in states:
            assert np.isfinite(compiled.read(node.id, "activation")).all(), node.id
        for port in arch.output_ports():
            assert np.isfinite(compiled.read(port, "output")).all(), port


def test_mid_with_data_initial_values(mid):
    _, report = mid
    compiled = dfc.compile(dfc.load(Path(report.out_dir) / "main.yaml"))
    data = json.loads(MID.with_name("mid.json.data").read_text())

    def saved(*path):
        node = data
        for key in path:
            node = node[key]
        head, body = node["OUTPUT"]["activation"].split("\n", 1)
        rows, cols = map(int, head.split(",")[2:])
        return np.array([float(x) for x in body.replace("\n", ",").split(",") if x]).reshape(rows, cols)

    assert np.array_equal(compiled.read("IM_update_2.filtered", "activation")[0], saved("IM update 2", "filtered"))
    assert np.array_equal(compiled.read("perceptions.Preshape_3", "activation")[0], saved("perceptions", "Preshape 3"))
    assert compiled.read("Locus_coerulus.persistence.transcient_action", "activation")[0] == saved("Locus coerulus", "persistence", "transcient action")[0, 0]
    assert compiled.read("action.transcient_IOR_explor", "activation")[0] == pytest.approx(0.537461)
    assert compiled.read("IM_update_2.IMs", "activation").max() == 0


# ----------------------------------------------------------------------------------------------
# Malformed inputs

SIM = VALIDATION / "1d" / "sim_045_sigmoid_b100.json"
BROKEN = {
    "truncated": (lambda t: t[: len(t) // 2], "not valid JSON"),
    "unknown step type": (lambda t: t.replace('"cedar.dynamics.NeuralField":', '"cedar.dynamics.NeuralFeld":'), "`Neural Field`: unknown step type"),
    "missing slot": (lambda t: t.replace('"Neural Field.input"', '"Neural Field.inptu"'), "`Neural Field` (cedar.dynamics.NeuralField) has no input slot `inptu`"),
    "missing element": (lambda t: t.replace('"Gauss Input.Gauss input"', '"Gauss Inputs.Gauss input"'), "no element `Gauss Inputs`"),
    "size mismatch": (lambda t: t.replace('"sizes": ["100"],\n            "amplitude"', '"sizes": ["90"],\n            "amplitude"'), "`Neural Field` (cedar.dynamics.NeuralField): size mismatch: `Gauss Input.Gauss input -> Neural Field.input` gives shape [90]"),
    "convolution mode": (lambda t: t.replace('"mode": "Same"', '"mode": "Full"'), "`Neural Field` (cedar.dynamics.NeuralField): lateral kernel convolution: convolution mode `Full` is not supported"),
    "bad number": (lambda t: t.replace('"resting level": "-4.0"', '"resting level": "minus four"'), "`Neural Field` (cedar.dynamics.NeuralField): parameter `resting level` = 'minus four' is not a number"),
}


@pytest.mark.parametrize("case", list(BROKEN))
def test_malformed_input_is_a_clear_error_and_writes_nothing(tmp_path, case):
    mutate, message = BROKEN[case]
    text = SIM.read_text()
    assert mutate(text) != text
    source = tmp_path / "broken.json"
    source.write_text(mutate(text))
    with pytest.raises(CedarImportError) as error:
        import_cedar(source, tmp_path / "out", dt="25 ms")
    assert message in str(error.value)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["broken.json"]


def test_malformed_data_file(tmp_path):
    source = tmp_path / "mixed.json"
    source.write_text(encode(MIXED))
    for data, message in (
        ([("mem", [("OUTPUT", [("activation", "Mat,CV_32F,20,1\n" + ",".join(["0"] * 20))])])], "`mem`: the data file holds a 20x1 matrix"),
        ([("nope", [("OUTPUT", [("activation", "Mat,CV_32F,1,1\n0")])])], "saved data for `nope`, which is not an element"),
        ([("ctl", [("trace", [("OUTPUT", [("activation", "Mat,CV_32F,1,1\n0,1")])])])], "the header says 1x1 = 1 values but there are 2"),
    ):
        (tmp_path / "mixed.json.data").write_text(encode(data))
        with pytest.raises(CedarImportError, match=".*") as error:
            import_cedar(source, tmp_path / "out", with_data=True)
        assert message in str(error.value)
        assert not (tmp_path / "out").exists()


def test_existing_output_needs_force(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("x")
    with pytest.raises(CedarImportError, match="exists and is not empty; pass --force"):
        import_cedar(SIM, out, dt="25 ms")
    assert (out / "keep.txt").exists()
    import_cedar(SIM, out, dt="25 ms", force=True)
    assert sorted(p.name for p in out.iterdir()) == ["import-report.md", "main.yaml"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_dt_needs_a_unit_or_the_option(tmp_path):
    with pytest.raises(CedarImportError, match=r"trigger `LoopedTrigger` \(loop mode `0`\): `step size` = '1' -> no usable duration.*pass --dt"):
        import_cedar(SIM, tmp_path / "out")
    assert not (tmp_path / "out").exists()


# ----------------------------------------------------------------------------------------------
# Through the command line


def test_cli_import_validate_and_run_parity(tmp_path):
    out = tmp_path / "mid"
    done = cli("import-cedar", str(MID), "-o", str(out), "--with-data")
    assert done.returncode == 0, done.stderr
    assert "164 Cedar steps" in done.stdout and "cannot be reproduced" in done.stdout
    valid = cli("validate", str(out / "main.yaml"))
    assert valid.returncode == 0 and "valid (" in valid.stdout, valid.stdout + valid.stderr

    sim = VALIDATION / "1d" / "sim_041_abssigmoid_b100"
    assert cli("import-cedar", f"{sim}.json", "-o", str(tmp_path / "s41"), "--dt", "25ms", "-q").returncode == 0
    main, state = tmp_path / "s41" / "main.yaml", tmp_path / "s41.ckpt"
    first = cli("run", str(main), "--steps", "500", "-q", "--record", str(tmp_path / "a.h5"), "--probe", "Neural_Field:activation", "--save-state", str(state))
    assert first.returncode == 0, first.stderr
    second = cli("run", str(main), "--steps", "500", "-q", "--record", str(tmp_path / "b.h5"), "--probe", "Neural_Field:activation",
                 "--load-state", str(state), "-p", "Gauss_Input.amplitude=0")
    assert second.returncode == 0, second.stderr
    for h5, phase in (("a.h5", "with_stimulus"), ("b.h5", "without_stimulus")):
        with h5py.File(tmp_path / h5) as f:
            u = f["probes/Neural_Field:activation"][-1]
        assert np.abs(u - np.loadtxt(f"{sim}_{phase}.csv", delimiter=",")).max() <= 2e-4


@pytest.mark.parametrize("case", ["truncated", "size mismatch"])
def test_cli_malformed_exit_1(tmp_path, case):
    mutate, message = BROKEN[case]
    source = tmp_path / "broken.json"
    source.write_text(mutate(SIM.read_text()))
    done = cli("import-cedar", str(source), "-o", str(tmp_path / "out"), "--dt", "25 ms")
    assert done.returncode == 1 and done.stderr.startswith("error: ") and message in done.stderr
    assert "Traceback" not in done.stderr and not (tmp_path / "out").exists()
