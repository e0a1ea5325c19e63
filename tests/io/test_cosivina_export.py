"""``dfc export-cosivina``: round trips through ``dfc import-cosivina`` and through cosivina_python itself.

* (a) export -> import again: the re-imported architecture runs to the same activations (1e-9).
* (b) cosivina_python (the peer in ``<repo>/../shared/peers/cosivina_python``, run in a subprocess with
  PYTHONPATH pointing at it; never a dependency of dfc) loads the exported JSON, and its run gives the
  activations of dfc's run of the source file (1e-9, noise off, float64), and for the two COSIVINA presets
  also their own recorded runs.
* On the two presets, the examples COSIVINA can express (with the logistic sigmoid set by -p: every
  example uses dfc's default abs sigmoid, which COSIVINA lacks), and one file with every construct.
* What COSIVINA cannot express fails with FILE:LINE:COL, the element and what COSIVINA lacks.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import dfc
from dfc import DiagnosticError
from dfc.io.cosivina import import_file, write_checked
from dfc.io.cosivina_export import export_network
from dfc.io.names import sanitize

ROOT = Path(__file__).resolve().parents[2]
SHARED = ROOT.parent / "shared"  # the read-only ground truth lies beside the repository
PEER = SHARED / "peers" / "cosivina_python"
DFC = [sys.executable, "-m", "dfc.cli.main"]
TOLERANCE = 1e-9
LOGISTIC = "{kind: exp, beta: 4}"

PEER_RUN = """
import json, sys
import numpy as np
from cosivina.nonumba import Simulator
path, out, times = sys.argv[1], sys.argv[2], [int(t) for t in sys.argv[3].split(",")]
fields = [e["label"] for e in json.load(open(path))["simulator"]["elements"] if e["class"] == "NeuralField"]
sim = Simulator(file=path)
sim.init()
done, rec = 0, {}
for t in times:
    for _ in range(t - done):
        sim.step()
    done = t
    for f in fields:
        rec[f + "@" + str(t)] = np.array(sim.getComponent(f, "activation"))
np.savez(out, **rec)
"""


def peer_run(json_path: Path, times: list[int], tmp_path: Path) -> dict[str, np.ndarray]:
    """Every field's activation in cosivina_python's own run of the file (no numba)."""
    script, out = tmp_path / "peer_run.py", tmp_path / "peer.npz"
    script.write_text(PEER_RUN)
    env = {**os.environ, "PYTHONPATH": str(PEER)}
    done = subprocess.run([sys.executable, str(script), str(json_path), str(out), ",".join(map(str, times))], env=env, capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    with np.load(out) as z:
        return {k: z[k] for k in z.files}


def dfc_run(net, times: list[int], names: dict[str, str]) -> dict[str, np.ndarray]:
    """Activations of dfc's compiled run (float64), keyed like the peer's: COSIVINA label @ step."""
    sim = dfc.compile(net, dtype="float64")
    out, done = {}, 0
    for t in times:
        sim.run(t - done)
        done = t
        for label, name in names.items():
            out[f"{label}@{t}"] = np.asarray(sim.read(name, "activation")).copy()
    return out


def fields_of(net) -> dict[str, str]:
    return {n.id: n.id for n in net.nodes.values() if n.kind == "field"}


def worst(got: dict[str, np.ndarray], want: dict[str, np.ndarray]) -> float:
    assert got.keys() == want.keys()
    return max(float(np.abs(got[k].ravel() - np.asarray(want[k]).ravel()).max()) for k in got)


def inputs_of(element: dict) -> list[dict]:
    """An element's inputs as a list (the file writes none as null and one as an object, like Matlab)."""
    given = element["input"]
    return [] if given is None else [given] if isinstance(given, dict) else given


def exported(net, tmp_path: Path, name: str = "out") -> Path:
    path = tmp_path / f"{name}.json"
    path.write_text(export_network(net).json)
    return path


def reimported(json_path: Path, tmp_path: Path):
    out = tmp_path / (json_path.stem + ".reimported.yaml")
    write_checked(import_file(json_path).yaml, out)
    return dfc.network(str(out))


def round_trips(net, tmp_path: Path, times: list[int]) -> tuple[float, float]:
    """(worst |Δ| of the re-import, worst |Δ| of the peer), each against dfc's run of ``net``."""
    json_path = exported(net, tmp_path)
    names = fields_of(net)
    want = dfc_run(net, times, names)
    again = dfc_run(reimported(json_path, tmp_path), times, {label: sanitize(label) for label in names})
    peer = {k: v for k, v in peer_run(json_path, times, tmp_path).items()}
    return worst(again, want), worst(peer, want)


# ----------------------------------------------------------------------------------------------
# The two COSIVINA presets: COSIVINA -> dfc -> COSIVINA


def preset_yaml(name: str, tmp_path: Path) -> Path:
    out = tmp_path / f"{name}.yaml"
    write_checked(import_file(SHARED / "cosivina" / f"{name}.json").yaml, out)
    return out


PRESETS = {
    "presetCouplingFFT": ["field_v", "field_s", "field_f"],
    "presetThreeLayerField_changeDetection": ["field_u", "field_v", "field_w"],
}


@pytest.mark.parametrize("name", PRESETS)
def test_presets_through_the_cli_and_the_peer(name: str, tmp_path: Path) -> None:
    """import -> `dfc export-cosivina` (noise off by -p) -> cosivina_python: its run equals dfc's run of the
    imported file and the preset's own recorded run."""
    source = preset_yaml(name, tmp_path)
    quiet = [f"{f}.noise=0" for f in PRESETS[name]]
    out = tmp_path / "exported.json"
    args = [a for q in quiet for a in ("-p", q)]
    done = subprocess.run([*DFC, "export-cosivina", str(source), "-o", str(out), *args], capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert f"wrote {out}" in done.stdout
    z = np.load(SHARED / "cosivina" / f"{name}.reference.npz")
    times = [int(t) for t in z["__times__"]]
    peer = peer_run(out, times, tmp_path)
    recorded = {f"{sanitize(f)}@{t}": z[f"{f}@{t}"] for f in z["__fields__"] for t in times}
    assert worst(peer, recorded) <= TOLERANCE
    net = dfc.network(str(source), quiet)
    early = times[:2]  # dfc's own run, 50 steps (the importer's tests hold it to the recorded run up to 200)
    assert worst({k: v for k, v in peer.items() if int(k.split("@")[1]) in early}, dfc_run(net, early, fields_of(net))) <= TOLERANCE


@pytest.mark.parametrize("name", PRESETS)
def test_presets_import_again_to_the_same_activations(name: str, tmp_path: Path) -> None:
    net = dfc.network(str(preset_yaml(name, tmp_path)), [f"{f}.noise=0" for f in PRESETS[name]])
    times = [1, 2, 10, 30]
    json_path = exported(net, tmp_path)
    again = dfc_run(reimported(json_path, tmp_path), times, {f: f for f in PRESETS[name]})
    assert worst(again, dfc_run(net, times, fields_of(net))) <= TOLERANCE
    written = json.loads(json_path.read_text())["simulator"]
    original = json.loads((SHARED / "cosivina" / f"{name}.json").read_text())["simulator"]
    keys = {e["class"]: set(e["param"]) for e in original["elements"]}
    shared = [e for e in written["elements"] if e["class"] in keys]
    assert {"NeuralField", "GaussKernel1D", "GaussStimulus1D", "SumInputs"} <= {e["class"] for e in shared}
    for e in shared:  # the presets' format: the same parameters per class, flags as 0/1, inputs null/object/list
        assert set(e["param"]) == keys[e["class"]], e
        flags = [np.ravel(v).tolist() for k, v in e["param"].items() if k.startswith(("circular", "normalized"))]
        assert e["nInputs"] == len(inputs_of(e)) and all(f in (0, 1) and not isinstance(f, bool) for flag in flags for f in flag), e
    assert written["nElements"] == len(written["elements"]) and written["elementLabels"] == [e["label"] for e in written["elements"]]


# ----------------------------------------------------------------------------------------------
# The examples COSIVINA can express (with COSIVINA's logistic sigmoid) and every construct


EXAMPLES = {
    "detection": ["u"],
    "selection": ["u"],
    "field_2d": ["u"],
}


@pytest.mark.parametrize("name", EXAMPLES)
def test_examples_round_trip(name: str, tmp_path: Path) -> None:
    overrides = [o for f in EXAMPLES[name] for o in (f"{f}.sigmoid={LOGISTIC}", f"{f}.noise=0")]
    net = dfc.network(str(ROOT / "examples" / f"{name}.yaml"), overrides)
    again, peer = round_trips(net, tmp_path, [1, 2, 3, 10, 100])
    assert again <= TOLERANCE and peer <= TOLERANCE, (again, peer)


EVERY = """
name: every
dt: 1 ms
elements:
  s1: {kind: gauss_input, shape: [16], center: 5, sigma: 2, amplitude: 3}
  s2: {kind: gauss_input, shape: [12, 16], center: [3, 10.5], sigma: [2, 3], amplitude: 4, cyclic: [true, false], normalize: true}
  b: {kind: boost, amplitude: 0.5}
  bs: {kind: boost, shape: [16], amplitude: 0.25}
  a:
    kind: field
    shape: [16]
    tau: 10 ms
    resting_level: -2
    sigmoid: {kind: exp, beta: 2}
    lateral: {kind: dog, excitatory: {amplitude: 3, sigma: 1.5}, inhibitory: {amplitude: -1.5, sigma: 4}}
    global_inhibition: -0.05
  c: {kind: field, shape: [16], tau: 8 ms, resting_level: -2, sigmoid: {kind: exp, beta: 2}, lateral: {kind: gauss, amplitude: 2, sigma: 8}, global_inhibition: -0.02}
  r: {kind: field, shape: [16], tau: 12 ms, resting_level: -2, sigmoid: {kind: exp, beta: 2}, border: cyclic, lateral: {kind: gauss, amplitude: 1, sigma: 2}}
  v: {kind: field, shape: [12, 16], tau: 10 ms, resting_level: -2, sigmoid: {kind: exp, beta: 2}, lateral: {kind: gauss, amplitude: 2, sigma: [1.5, 2.5]}, global_inhibition: -0.01}
  w:
    kind: field
    shape: [16, 12]
    tau: 10 ms
    resting_level: -2
    sigmoid: {kind: exp, beta: 3}
    lateral: {kind: dog, excitatory: {amplitude: 2, sigma: 1.5}, inhibitory: {amplitude: -1, sigma: 3}}
    global_inhibition: -0.005
  n: {kind: field, tau: 10 ms, resting_level: -1, sigmoid: {kind: exp, beta: 2}, lateral: {kind: gauss, amplitude: 1.5, sigma: 2}, global_inhibition: -0.3}
  k: {kind: field, shape: [12], tau: 10 ms, resting_level: -2, sigmoid: {kind: exp, beta: 2}}
  g: {kind: gain, factor: 0.7}
  p: {kind: product}
  cv: {kind: convolution, kernel: {kind: gauss, sigma: 2, amplitude: 1.5, discretization: cosivina}, border: cyclic}
  sm: {kind: sum}
  pj: {kind: projection, mapping: [drop, 0], compression: mean}
  q: {kind: gain, factor: 2, starts_silent: true}
couplings:
  - {from: s1, to: a}
  - {from: b, to: a}
  - {from: s2, to: v}
  - {from: a, to: c, gain: 1.2}
  - {from: c, to: a, output: activation, gain: 0.1}
  - {from: c, to: r}
  - {from: r, to: c}
  - {from: a, to: v, projection: {mapping: [1]}}
  - {from: k, to: v, projection: {mapping: [0]}, gain: 0.5}
  - {from: v, to: k, projection: {mapping: [0, drop]}}
  - {from: v, to: w, projection: {mapping: [1, 0]}, gain: 0.3}
  - {from: v, to: pj}
  - {from: pj, to: g}
  - {from: g, to: a}
  - {from: a, to: p}
  - {from: c, to: p}
  - {from: p, to: r, gain: 0.8}
  - {from: r, to: cv}
  - {from: cv, to: sm}
  - {from: bs, to: sm}
  - {from: sm, to: c}
  - {from: a, to: n, projection: {mapping: [drop]}, gain: 0.2}
  - {from: n, to: a}
  - {from: v, to: n, projection: {mapping: [drop, drop], compression: mean}, gain: 2, starts_silent: true}
  - {from: bs, to: n, projection: {mapping: [drop]}, gain: 0.1}
  - {from: a, to: q}
  - {from: q, to: r}
  - {from: w, to: r, kernel: {kind: gauss, sigma: 1}, projection: {mapping: [0, drop]}, gain: 0.05}
  - from: w
    to: w
    border: cyclic
    kernel: [{kind: gauss, sigma: 2, amplitude: 1, limit: 20, discretization: cosivina}, {kind: gauss, sigma: 4, amplitude: -0.5, limit: 20, discretization: cosivina}]
"""
"""Every exportable construct: a dog, a Cedar window COSIVINA would cap (c), cyclic and per-axis kernels,
lateral kernels with global inhibition (LateralInteractions1D/2D), a whole-ring kernel (KernelFFT),
a 0-D node's kernel and self-inhibition, sums, means, expansions, a transpose, a product, a shaped boost
summed, field -> field couplings both ways, `activation` read, `starts_silent` on an element and on a
coupling. h = -2, beta = 2, so that a wrong value on step 1 (f(h) = 0.018) shows."""

MODULE = """
description: a node and its ports
elements:
  cue: {kind: input_port, shape: [16]}
  bias: {kind: input_port, default: 0.4}
  m: {kind: field, shape: [16], tau: 10 ms, resting_level: -2, sigmoid: {kind: exp, beta: 2}, lateral: {kind: gauss, amplitude: 1, sigma: 1}}
  out: {kind: output_port, shape: [16]}
couplings:
  - {from: cue, to: m}
  - {from: bias, to: m}
  - {from: m, to: out}
"""

TOP = """
name: with_modules
dt: 2 ms
elements:
  stim: {kind: gauss_input, shape: [16], center: 7, sigma: 2, amplitude: 4}
  u: {kind: field, shape: [16], tau: 20 ms, resting_level: -2, sigmoid: {kind: exp, beta: 2}}
modules:
  left: {file: module.yaml}
  right: {file: module.yaml}
couplings:
  - {from: stim, to: left.cue}
  - {from: left.out, to: right.cue, gain: 1.5}
  - {from: right.out, to: u}
"""


def test_every_construct_round_trips(tmp_path: Path) -> None:
    path = tmp_path / "every.yaml"
    path.write_text(EVERY)
    again, peer = round_trips(dfc.network(str(path)), tmp_path, [1, 2, 3, 10, 40])
    assert again <= TOLERANCE and peer <= TOLERANCE, (again, peer)


def test_modules_and_ports_round_trip(tmp_path: Path) -> None:
    (tmp_path / "module.yaml").write_text(MODULE)
    (tmp_path / "top.yaml").write_text(TOP)
    net = dfc.network(str(tmp_path / "top.yaml"))
    again, peer = round_trips(net, tmp_path, [1, 2, 3, 20])
    assert again <= TOLERANCE and peer <= TOLERANCE, (again, peer)
    doc = json.loads(exported(net, tmp_path).read_text())["simulator"]
    assert doc["deltaT"] == 2 and "left.m" in doc["elementLabels"]
    boosts = {e["label"]: e["param"]["amplitude"] for e in doc["elements"] if e["class"] == "BoostStimulus"}
    assert boosts == {"left.bias": 0.4, "right.bias": 0.4}  # an unfed module port gives its default


def test_step_order_and_kernel_parameters(tmp_path: Path) -> None:
    """Processing before the fields, silent elements after them; Cedar windows as cutoffFactors,
    a window COSIVINA would cap written unnormalised with dfc's sum divided out."""
    path = tmp_path / "every.yaml"
    path.write_text(EVERY)
    elements = json.loads(exported(dfc.network(str(path)), tmp_path).read_text())["simulator"]["elements"]
    at = {e["label"]: i for i, e in enumerate(elements)}
    by = {e["label"]: e for e in elements}
    first_field = min(i for i, e in enumerate(elements) if e["class"] == "NeuralField")
    last_field = max(i for i, e in enumerate(elements) if e["class"] == "NeuralField")
    assert at["q"] > last_field and at["v -> n (projection)"] > last_field  # starts_silent
    assert all(at[k] < first_field for k in ("a -> a (1, exc)", "v -> v", "p", "pj", "a global", "c -> r", "w -> w"))
    classes = {k: by[k]["class"] for k in ("a -> a (1, exc)", "c -> c", "r -> r", "v -> v", "w -> w", "n -> n", "a global")}
    assert classes == {"a -> a (1, exc)": "GaussKernel1D", "c -> c": "LateralInteractions1D", "r -> r": "GaussKernel1D", "v -> v": "LateralInteractions2D",
                       "w -> w": "KernelFFT", "n -> n": "ScaleInput", "a global": "SumDimension"}
    assert by["v -> v"]["param"]["amplitudeGlobal"] == -0.01 and "v global" not in by
    hat2 = by["w -> w (2)"]["param"]  # the 2-D dog with global inhibition: one LateralInteractions2D
    assert by["w -> w (2)"]["class"] == "LateralInteractions2D" and (hat2["amplitudeExc"], hat2["amplitudeInh"], hat2["sigmaInhY"]) == (2, 1, 3)
    assert by["c -> r"]["class"] == "ScaleInput"  # c is stepped before r: read through an identity
    assert {"label": "r", "component": "output"} in inputs_of(by["c"])  # r is stepped after c: read directly
    assert by["c -> a"]["input"] == {"label": "c", "component": "activation"} and by["s1"]["input"] is None
    hat = [by["a -> a (1, exc)"]["param"], by["a -> a (2, inh)"]["param"]]
    assert [(p["sigma"], p["amplitude"], p["normalized"]) for p in hat] == [(1.5, 3, 1), (4, -1.5, 1)]
    assert np.ceil(1.5 * hat[0]["cutoffFactor"]) == 4 and np.ceil(4 * hat[1]["cutoffFactor"]) == 10  # Cedar: 9 and 21 cells
    capped = by["c -> c"]["param"]
    taps = np.exp(-np.arange(-20, 21) ** 2 / (2 * 8.0**2))  # dfc's 41-cell window; COSIVINA caps it at 31
    assert capped["normalized"] == 0 and capped["amplitudeExc"] == pytest.approx(2 / taps.sum(), rel=1e-15) and capped["amplitudeGlobal"] == -0.02


def test_noise_is_exported_and_imported_back(tmp_path: Path) -> None:
    path = tmp_path / "noisy.yaml"
    path.write_text(EVERY.replace("global_inhibition: -0.01}", "global_inhibition: -0.01, noise: {strength: 0.3, kernel: {kind: gauss, sigma: 1, discretization: cosivina}}}")
                    .replace("lateral: {kind: gauss, amplitude: 1, sigma: 2}}", "lateral: {kind: gauss, amplitude: 1, sigma: 2}, noise: 0.2}"))
    json_path = exported(dfc.network(str(path)), tmp_path)
    by = {e["label"]: e for e in json.loads(json_path.read_text())["simulator"]["elements"]}
    assert by["v noise"]["class"] == "NormalNoise" and by["v noise"]["param"] == {"size": [12, 16], "amplitude": 0.3}
    assert by["v noise kernel"]["class"] == "GaussKernel2D" and by["v noise kernel"]["input"] == {"label": "v noise", "component": "output"}
    assert {"label": "v noise kernel", "component": "output"} in inputs_of(by["v"])
    assert by["r noise"]["param"]["amplitude"] == 0.2 and {"label": "r noise", "component": "output"} in inputs_of(by["r"])
    back = reimported(json_path, tmp_path).nodes
    assert back["v"].spec.noise.strength == 0.3 and back["v"].spec.noise.kernel.sigma == [1.0]
    assert back["r"].spec.noise.strength == 0.2 and back["r"].spec.noise.kernel is None
    noisy = peer_run(json_path, [5], tmp_path)
    assert all(np.all(np.isfinite(v)) for v in noisy.values())


# ----------------------------------------------------------------------------------------------
# What COSIVINA cannot express


def _field(extra: str = "", name: str = "u", shape: str = "[20]") -> str:
    return f"  {name}: {{kind: field, shape: {shape}, tau: 10 ms, resting_level: -2, sigmoid: {{kind: exp, beta: 2}}{extra}}}\n"


HEAD = "name: bad\ndt: 1 ms\nelements:\n"
REFUSED = {
    "abs sigmoid": (HEAD + "  u: {kind: field, shape: [20], tau: 10 ms, resting_level: -2}\n", 4, ["`u` (field)", "abs", "logistic"]),
    "threshold": (HEAD + "  u: {kind: field, tau: 10 ms, resting_level: -2, sigmoid: {kind: exp, beta: 2, threshold: 1}}\n", 4, ["threshold of 1", "logistic"]),
    "memory trace": (HEAD + _field() + "  t: {kind: memory_trace, shape: [20], tau_build: 1 s, tau_decay: 2 s}\ncouplings:\n  - {from: u, to: t}\n", 5, ["`t`", "no element", "memory_trace"]),
    "input port": (HEAD + "  cue: {kind: input_port, shape: [20]}\n" + _field() + "couplings:\n  - {from: cue, to: u}\n", 4, ["`cue`", "set from outside", "external value"]),
    "max": (HEAD + _field() + _field(name="n", shape="[]") + "couplings:\n  - {from: u, to: n, projection: {mapping: [drop], compression: max}}\n", 7, ["`max`", "SumDimension"]),
    "box kernel": (HEAD + _field(", lateral: {kind: box, width: 3}"), 4, ["`box` kernel", "Gaussians"]),
    "reflect": (HEAD + _field(", border: reflect, lateral: {kind: gauss, sigma: 2}"), 4, ["border `reflect`", "circular or zero-padded"]),
    "shift": (HEAD + _field(", lateral: {kind: gauss, sigma: 2, shift: 1}"), 4, ["`shift`", "centred"]),
    "3-D": (HEAD + _field(shape="[4, 4, 4]"), 4, ["3 dimensions", "at most 2"]),
    "resize": (HEAD + _field() + _field(name="v", shape="[10]") + "  rs: {kind: resize, shape: [10]}\ncouplings:\n  - {from: u, to: rs}\n  - {from: rs, to: v}\n",
               6, ["`rs`", "no element for `resize`"]),
    "initial": (HEAD + _field(", initial: 1"), 4, ["initial activation", "start at h"]),
    "switch": (HEAD + _field() + "  b: {kind: boost, amplitude: 1}\n" + _field(name="n", shape="[]") + "couplings:\n  - {from: b, to: u}\n  - {from: n, to: b, slot: switch}\n",
               5, ["`b`", "switch", "constant"]),
    "wrapping kernel": (HEAD + _field(", border: cyclic, lateral: {kind: gauss, sigma: 3}", shape="[10]"), 4, ["wraps onto itself", "half the field"]),
    "two windows": (HEAD + _field(", lateral: {kind: gauss, sigma: [1, 3]}", shape="[20, 20]"), 4, ["no single COSIVINA cutoffFactor", "5, 15 cells"]),
    "silent after shared": (
        HEAD + _field() + _field(name="v") + "  g: {kind: gain, factor: 1}\n  q: {kind: gain, factor: 1, starts_silent: true}\n"
        "couplings:\n  - {from: u, to: g}\n  - {from: g, to: v}\n  - {from: g, to: q}\n  - {from: q, to: v}\n",
        7, ["'q' starts silent", "reads 'g'", "step order"],
    ),
}


@pytest.mark.parametrize("case", REFUSED)
def test_what_cosivina_lacks_is_refused(case: str, tmp_path: Path) -> None:
    text, line, words = REFUSED[case]
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(DiagnosticError) as caught:
        export_network(dfc.network(str(path)))
    errors = [d for d in caught.value.diagnostics.sorted() if d.severity == "error"]
    assert len(errors) == 1 and errors[0].location.line == line and errors[0].location.file == str(path), errors
    for word in words:
        assert word in errors[0].format(), (word, errors[0].format())


def test_the_cli_refuses_without_a_traceback_and_writes_nothing(tmp_path: Path) -> None:
    path, out = tmp_path / "bad.yaml", tmp_path / "bad.json"
    path.write_text(REFUSED["switch"][0])
    done = subprocess.run([*DFC, "export-cosivina", str(path), "-o", str(out)], capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 1 and "Traceback" not in done.stderr and not out.exists(), done.stderr
    assert done.stderr.startswith("bad.yaml:5:3: error: `b` (boost): has a `switch` input; COSIVINA's BoostStimulus is a constant"), done.stderr


def test_every_problem_is_reported_at_once(tmp_path: Path) -> None:
    path = tmp_path / "habituation.yaml"
    done = subprocess.run([*DFC, "export-cosivina", str(ROOT / "examples" / "habituation.yaml"), "-o", str(path)], capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 1 and not path.exists()
    assert "habituation.yaml:9:3: error: `u` (field): has the `abs` sigmoid" in done.stderr
    assert "habituation.yaml:17:3: error: `trace` (memory_trace)" in done.stderr
    assert 'hint: write `sigmoid: {kind: exp, beta: 4}` (on the command line: -p "u.sigmoid={kind: exp, beta: 4}")' in done.stderr
