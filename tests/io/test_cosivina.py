"""``dfc import-cosivina`` against cosivina_python.

* The two presets against cosivina_python's own recorded activations (``*.reference.npz``), noise off,
  after 10, 50, 100 and 200 steps: compiled, reference interpreter, and the CLI (`dfc run`).
* The classes and step orders the presets do not use, against ``Emulator``: cosivina_python's step loop
  written out again from its source, itself first held to the recorded activations.
* The output validates, round-trips, has sanitised names; malformed files fail cleanly.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

import dfc
from dfc.io.cosivina import CosivinaImportError, import_file, write_checked
from dfc.io.names import sanitize
from dfc.lang.schema import NAME_PATTERN

ROOT = Path(__file__).resolve().parents[2]
SHARED = ROOT.parent / "shared" / "cosivina"  # the read-only ground truth lies beside the repository
PRESETS = ["presetCouplingFFT", "presetThreeLayerField_changeDetection"]
DFC = [sys.executable, "-m", "dfc.cli.main"]  # the CLI of the interpreter running the tests, wherever it lies
TOLERANCE = 1e-9


def zero_noise(name: str, tmp_path: Path) -> Path:
    """A copy of a preset with every NormalNoise amplitude set to 0 (the recorded runs are noise-free)."""
    doc = json.loads((SHARED / f"{name}.json").read_text())
    for e in doc["simulator"]["elements"]:
        if e["class"] == "NormalNoise":
            e["param"]["amplitude"] = 0
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(doc))
    return path


def imported(json_path: Path, tmp_path: Path) -> Path:
    out = tmp_path / (json_path.stem + ".yaml")
    write_checked(import_file(json_path).yaml, out)
    return out


def checkpoints(sim, fields: list[str], times: list[int]) -> dict[str, np.ndarray]:
    """Activation of every field (by COSIVINA label) after each number of steps."""
    out, done = {}, 0
    for t in times:
        sim.run(t - done)
        done = t
        for f in fields:
            out[f"{f}@{t}"] = sim.read(sanitize(f), "activation")[0].copy()
    return out


def worst(got: dict[str, np.ndarray], want: dict[str, np.ndarray]) -> dict[str, float]:
    return {k: float(np.abs(got[k].ravel() - np.asarray(want[k]).ravel()).max()) for k in got}


def recorded(name: str, times: list[int] | None = None) -> tuple[list[str], list[int], dict[str, np.ndarray]]:
    z = np.load(SHARED / f"{name}.reference.npz")
    fields, all_times = [str(f) for f in z["__fields__"]], [int(t) for t in z["__times__"]]
    times = times or all_times
    return fields, times, {f"{f}@{t}": z[f"{f}@{t}"] for f in fields for t in times}


# ----------------------------------------------------------------------------------------------
# Parity with cosivina_python's recorded runs


@pytest.mark.parametrize("name", PRESETS)
def test_compiled_matches_cosivina(name: str, tmp_path: Path) -> None:
    fields, times, want = recorded(name)
    sim = dfc.compile(dfc.load(str(imported(zero_noise(name, tmp_path), tmp_path))), dtype="float64")
    errors = worst(checkpoints(sim, fields, times), want)
    assert max(errors.values()) <= TOLERANCE, errors


@pytest.mark.parametrize("name,times", [(PRESETS[1], None), (PRESETS[0], [10])])
def test_reference_interpreter_matches_cosivina(name: str, times, tmp_path: Path) -> None:
    """dfc's semantics, not just its compiler. (The reference interpreter convolves by explicit shifted
    sums: ~2 s per step for CouplingFFT's full-ring 100x100 kernel, so that preset is checked at step 10.)"""
    fields, times, want = recorded(name, times)
    sim = dfc.ReferenceInterpreter(dfc.network(dfc.load(str(imported(zero_noise(name, tmp_path), tmp_path)))))
    errors = worst(checkpoints(sim, fields, times), want)
    assert max(errors.values()) <= TOLERANCE, errors


@pytest.mark.parametrize("name", PRESETS)
def test_cli_matches_cosivina(name: str, tmp_path: Path) -> None:
    """Exactly as the issue states: import-cosivina, then `dfc run --record` with probes."""
    fields, times, want = recorded(name)
    src, out, rec = zero_noise(name, tmp_path), tmp_path / "out.yaml", tmp_path / "r.h5"
    done = subprocess.run([*DFC, "import-cosivina", src, "-o", out], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    probes = [a for f in fields for a in ("--probe", f"{sanitize(f)}:activation")]
    done = subprocess.run([*DFC, "run", out, "--steps", "200", "--record", rec, *probes, "--dtype", "float64"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    with h5py.File(rec, "r") as h5:
        assert h5["time"].shape == (200,)
        got = {f"{f}@{t}": h5[f"probes/{sanitize(f)}:activation"][t - 1] for f in fields for t in times}
    errors = worst(got, want)
    assert max(errors.values()) <= TOLERANCE, errors


# ----------------------------------------------------------------------------------------------
# cosivina_python's step loop, written out again from its source (auxiliary.py and the element classes)


def _gauss(x, mu, sigma, normalized):
    if sigma == 0:
        g = np.zeros(x.shape)
        g[x == mu] = 1.0
    else:
        g = np.exp(-((x - mu) ** 2) / (2 * sigma**2))
    return g / g.sum() if normalized and g.any() else g


def _circular_gauss(x, mu, sigma, normalized):
    half = abs(x[-1] + x[1] - 2 * x[0]) / 2
    d = (x - mu + half) % (2 * half) - half
    if sigma == 0:
        g = np.zeros(x.shape)
        g[d == 0] = 1.0
    else:
        g = np.exp(-0.5 * d**2 / sigma**2)
    return g / g.sum() if normalized and g.any() else g


def _range(sigma, cutoff, n, circular):
    r = np.ceil(sigma * cutoff)
    if circular:
        h = (n - 1) / 2
        return np.array([min(r, np.floor(h)), min(r, np.ceil(h))], dtype=int)
    r = int(min(np.ceil(sigma * cutoff), n - 1))
    return np.array([r, r])


def _conv_rows(x, kernel, kr, circular):
    """Each row convolved (circConv / linearConv of auxiliary.py, no-numba versions)."""
    mode = "wrap" if circular else "constant"
    return np.array([np.convolve(np.pad(row, kr, mode=mode), kernel, "valid") for row in x])


def _kernel_1d(p, sigmas, amps, n):
    kr = _range(max((a != 0) * s for s, a in zip(sigmas, amps)), p["cutoffFactor"], n, p["circular"])
    x = np.arange(-kr[1], kr[0] + 1)
    return sum(a * _gauss(x, 0, s, p["normalized"]) for s, a in zip(sigmas, amps)), kr


def _conv_2d(x, p, sy, sx, a):
    kry = _range((a != 0) * sy, p["cutoffFactor"], p["size"][0], p["circularY"])
    krx = _range((a != 0) * sx, p["cutoffFactor"], p["size"][1], p["circularX"])
    ky = a * _gauss(np.arange(-kry[1], kry[0] + 1), 0, sy, p["normalized"])
    kx = _gauss(np.arange(-krx[1], krx[0] + 1), 0, sx, p["normalized"])
    return _conv_rows(_conv_rows(x.T, ky, kry, p["circularY"]).T, kx, krx, p["circularX"])


class Emulator:
    """Steps a COSIVINA settings document as cosivina_python does: elements in insertion order, each
    reading the current value of its inputs; kernels start with zero output (noise must be 0)."""

    def __init__(self, doc: dict):
        self.elements = doc["simulator"]["elements"]
        self.dt = doc["simulator"]["deltaT"]
        self.c: dict[str, dict[str, np.ndarray]] = {}
        for e in self.elements:
            p, size = e["param"], tuple(e["param"].get("size", (1, 1)))
            c = self.c[e["label"]] = {"output": np.zeros(size)}
            if e["class"] == "NeuralField":
                c["activation"] = np.zeros(size) + p["h"]
                c["output"] = 1 / (1 + np.exp(-p["beta"] * c["activation"]))
            elif e["class"] == "GaussStimulus1D":
                g = _circular_gauss if p["circular"] else _gauss
                c["output"][0] = p["amplitude"] * g(np.arange(1, size[1] + 1), p["position"], p["sigma"], p["normalized"])
            elif e["class"] == "GaussStimulus2D":
                gy = (_circular_gauss if p["circularY"] else _gauss)(np.arange(1, size[0] + 1), p["positionY"], p["sigmaY"], p["normalized"])
                gx = (_circular_gauss if p["circularX"] else _gauss)(np.arange(1, size[1] + 1), p["positionX"], p["sigmaX"], p["normalized"])
                c["output"] = p["amplitude"] * gy.reshape(-1, 1) * gx.reshape(1, -1)
            elif e["class"] == "BoostStimulus":
                c["output"] = p["amplitude"] * np.ones((1, 1))
            elif e["class"] == "CustomStimulus":
                pattern = np.array(p["stimulusPattern"], dtype=float)
                c["output"] = pattern.reshape(1, -1) if pattern.ndim == 1 else pattern
            elif e["class"] == "SumAllDimensions":
                self.c[e["label"]] = {"verticalSum": np.zeros((1, size[1])), "horizontalSum": np.zeros((1, size[0])), "fullSum": np.zeros((1, 1))}
            elif e["class"] == "LateralInteractions1D":
                c["fullSum"] = np.zeros((1, 1))
            elif e["class"] == "LateralInteractions2D":
                c.update(verticalSum=np.zeros((1, size[1])), horizontalSum=np.zeros((1, size[0])), fullSum=np.zeros((1, 1)))

    def inputs(self, e: dict) -> list[np.ndarray]:
        default = {"NeuralField": "output", "SumAllDimensions": "fullSum"}
        items = e["input"] or []
        items = [items] if isinstance(items, dict) else items
        out = []
        for i in items:
            source = next(s for s in self.elements if s["label"] == i["label"])
            out.append(self.c[i["label"]][i.get("component") or default.get(source["class"], "output")])
        return out

    def step(self) -> None:
        for e in self.elements:
            cls, p, c, x = e["class"], e["param"], self.c[e["label"]], self.inputs(e)
            size = tuple(p.get("size", (1, 1)))
            if cls == "NeuralField":
                total = np.zeros(size)
                for value in x:
                    total = total + value
                c["activation"] = c["activation"] + self.dt / p["tau"] * (-c["activation"] + p["h"] + total)
                c["output"] = 1 / (1 + np.exp(-p["beta"] * c["activation"]))
            elif cls == "GaussKernel1D":
                kernel, kr = _kernel_1d(p, [p["sigma"]], [p["amplitude"]], size[1])
                c["output"] = _conv_rows(x[0], kernel, kr, p["circular"])
            elif cls in ("MexicanHatKernel1D", "LateralInteractions1D"):
                kernel, kr = _kernel_1d(p, [p["sigmaExc"], p["sigmaInh"]], [p["amplitudeExc"], -p["amplitudeInh"]], size[1])
                c["output"] = _conv_rows(x[0], kernel, kr, p["circular"])
                if cls == "LateralInteractions1D":
                    c["fullSum"] = np.sum(x[0]).reshape(1, 1)
                    c["output"] = c["output"] + p["amplitudeGlobal"] * c["fullSum"]
            elif cls == "GaussKernel2D":
                c["output"] = _conv_2d(x[0], p, p["sigmaY"], p["sigmaX"], p["amplitude"])
            elif cls in ("MexicanHatKernel2D", "LateralInteractions2D"):
                out = _conv_2d(x[0], p, p["sigmaExcY"], p["sigmaExcX"], p["amplitudeExc"]) - _conv_2d(x[0], p, p["sigmaInhY"], p["sigmaInhX"], p["amplitudeInh"])
                if cls == "LateralInteractions2D":
                    c.update(verticalSum=x[0].sum(0, keepdims=True), horizontalSum=x[0].sum(1).reshape(1, -1), fullSum=x[0].sum().reshape(1, 1))
                    out = out + p["amplitudeGlobal"] * c["fullSum"]
                c["output"] = out
            elif cls == "KernelFFT":
                long = [n for n in size if n > 1]
                sig_e, sig_i = np.ravel(p["sigmaExc"]), np.ravel(p["sigmaInh"])
                ke, ki = np.array(p["amplitudeExc"]), np.array(p["amplitudeInh"])
                for axis, n in enumerate(long):
                    rng = np.concatenate((np.arange(0, n // 2 + 1), np.arange(-((n - 1) // 2), 0)))
                    ke = np.multiply.outer(ke, _gauss(rng, 0, sig_e[axis], p["normalized"]))
                    ki = np.multiply.outer(ki, _gauss(rng, 0, sig_i[axis], p["normalized"]))
                kernel = np.reshape(ke - ki + p["amplitudeGlobal"], size)
                c["output"] = np.fft.irfft2(np.fft.rfft2(x[0]) * np.fft.rfft2(kernel))
            elif cls == "ScaleInput":
                c["output"] = np.zeros(size) + p["amplitude"] * x[0]
            elif cls == "SumInputs":
                c["output"] = np.zeros(size) + sum(x)
            elif cls == "PointwiseProduct":
                c["output"] = np.zeros(size) + x[0] * x[1]
            elif cls == "SumDimension":
                dims = list(np.ravel(p["sumDimensions"]))
                total = x[0].sum() if len(dims) == 2 else x[0].sum(dims[0] - 1)
                c["output"] = p["amplitude"] * np.reshape(total, size)
            elif cls == "SumAllDimensions":
                c.update(verticalSum=x[0].sum(0, keepdims=True), horizontalSum=x[0].sum(1).reshape(1, -1), fullSum=x[0].sum().reshape(1, 1))
            elif cls == "Transpose":
                c["output"] = np.zeros(size) + x[0].T
            elif cls == "ExpandDimension2D":
                shape = (1, size[1]) if p["expandDimension"] == 1 else (size[0], 1)
                c["output"] = np.zeros(size) + np.reshape(x[0], shape)
            elif cls == "NormalNoise":
                assert p["amplitude"] == 0, "the emulator runs noise-free architectures only"

    def run(self, steps: int) -> None:
        for _ in range(steps):
            self.step()

    def read(self, name: str, output: str) -> np.ndarray:
        label = next(e["label"] for e in self.elements if sanitize(e["label"]) == name)
        return self.c[label][output][None]


@pytest.mark.parametrize("name", PRESETS)
def test_emulator_reproduces_cosivina(name: str, tmp_path: Path) -> None:
    """The emulation is faithful where cosivina_python's recorded outputs can tell."""
    fields, times, want = recorded(name)
    sim = Emulator(json.loads(zero_noise(name, tmp_path).read_text()))
    errors = worst(checkpoints(sim, fields, times), want)
    assert max(errors.values()) <= TOLERANCE, errors


# ----------------------------------------------------------------------------------------------
# Every class and the step orders, against the emulator

M, N = 12, 16


def el(label: str, cls: str, *inputs, **param) -> dict:
    items = [{"label": i, "component": ""} if isinstance(i, str) else {"label": i[0], "component": i[1]} for i in inputs]
    return {"label": label, "class": cls, "param": param, "nInputs": len(items), "input": items}


def simulator(*elements: dict, dt: float = 1) -> dict:
    return {"simulator": {"deltaT": dt, "tZero": 0, "nElements": len(elements), "elementLabels": [e["label"] for e in elements], "elements": list(elements)}}


def field(label: str, size, *inputs, tau=10, h=-2, beta=2) -> dict:
    return el(label, "NeuralField", *inputs, size=list(size), tau=tau, h=h, beta=beta)


def every_class() -> dict:
    """All classes, fields first (the usual COSIVINA order); mixed borders, sigma 0, shared DoG ranges."""
    pattern = np.sin(np.arange(N) / 3.0).round(6).tolist()
    return simulator(
        el("stim 2d", "GaussStimulus2D", size=[M, N], sigmaY=2, sigmaX=3, amplitude=4, positionY=4.5, positionX=15, circularY=0, circularX=1, normalized=0),
        el("stim 1d", "GaussStimulus1D", size=[1, N], sigma=2, amplitude=3, position=-2, circular=1, normalized=1),
        el("boost", "BoostStimulus", amplitude=0.5),
        el("custom", "CustomStimulus", stimulusPattern=pattern),
        field("field 2d", (M, N), "stim 2d", "boost", "lat 2d", "mh 2d", "g2d", "expand", "transpose b", "product"),
        field("field a", (1, N), "custom", "stim 1d", "ga", "fft a", "scale full", "sumdim", tau=8, beta=3),
        field("field b", (1, M), "mh b", "scale lat", tau=12, h=-2.5, beta=1.5),
        field("node", (1, 1), "node self", "boost", tau=5, h=-1, beta=4),
        el("lat 2d", "LateralInteractions2D", "field 2d", size=[M, N], sigmaExcY=2, sigmaExcX=3, amplitudeExc=6, sigmaInhY=4, sigmaInhX=5, amplitudeInh=3, amplitudeGlobal=-0.05, circularY=1, circularX=0, normalized=1, cutoffFactor=3),
        el("mh 2d", "MexicanHatKernel2D", "field 2d", size=[M, N], sigmaExcY=1.5, sigmaExcX=2, amplitudeExc=2, sigmaInhY=3, sigmaInhX=3, amplitudeInh=1, circularY=1, circularX=1, normalized=0, cutoffFactor=4),
        el("g2d", "GaussKernel2D", "field 2d", size=[M, N], sigmaY=0, sigmaX=2, amplitude=1.5, circularY=0, circularX=1, normalized=1, cutoffFactor=4),
        el("sums", "SumAllDimensions", "field 2d", size=[M, N]),
        el("ga", "GaussKernel1D", ("sums", "verticalSum"), size=[1, N], sigma=2, amplitude=0.2, circular=0, normalized=1, cutoffFactor=5),
        el("mh b", "MexicanHatKernel1D", ("sums", "horizontalSum"), size=[1, M], sigmaExc=1.5, amplitudeExc=0.4, sigmaInh=3, amplitudeInh=0.2, circular=1, normalized=1, cutoffFactor=4),
        el("fft a", "KernelFFT", "field a", size=[1, N], sigmaExc=[[2]], amplitudeExc=3, sigmaInh=[[6]], amplitudeInh=1.5, amplitudeGlobal=-0.02, circular=[[1]], normalized=1, paddingFactor=5),
        el("scale full", "ScaleInput", ("sums", "fullSum"), size=[1, N], amplitude=0.01),
        el("scale lat", "ScaleInput", ("lat 2d", "horizontalSum"), size=[1, M], amplitude=0.05),
        el("sumdim", "SumDimension", "field 2d", sumDimensions=[1], size=[1, N], amplitude=0.05, dimensionOrder=[1, 2]),
        el("expand", "ExpandDimension2D", "field a", expandDimension=1, size=[M, N]),
        el("transpose b", "Transpose", "field b", size=[M, 1]),
        el("product", "PointwiseProduct", "field a", "transpose b", size=[M, N]),
        el("node self", "GaussKernel1D", "node", size=[1, 1], sigma=2, amplitude=3, circular=1, normalized=1, cutoffFactor=5),
    )


def step_orders() -> dict:
    """Kernels before their fields, a late read between connective elements, a late stimulus sum,
    row-wise 1-D kernels on a 2-D field, a field reading another field's activation."""
    return simulator(
        field("first", (1, N), ("field q", "activation"), h=-1),
        el("k before", "GaussKernel1D", "field p", size=[1, N], sigma=1.5, amplitude=2, circular=0, normalized=0, cutoffFactor=3),
        field("field q", (1, N), "k before", "sum late", tau=6),
        field("field r", (1, N), "z", "stim"),
        el("x", "GaussKernel1D", "y", size=[1, N], sigma=2, amplitude=1, circular=1, normalized=1, cutoffFactor=5),
        el("y", "ScaleInput", "field q", size=[1, N], amplitude=1.5),
        el("z", "MexicanHatKernel1D", "y", size=[1, N], sigmaExc=1, amplitudeExc=3, sigmaInh=2.5, amplitudeInh=1, circular=0, normalized=1, cutoffFactor=5),
        field("field p", (1, N), "x", "stim"),
        el("stim", "GaussStimulus1D", size=[1, N], sigma=1, amplitude=5, position=8, circular=0, normalized=0),
        el("sum late", "SumInputs", "stim", "stim", size=[1, N]),
        field("field m", (M, N), "rows k", "rows lat", "stim"),
        el("rows k", "GaussKernel1D", "field m", size=[M, N], sigma=1, amplitude=2, circular=1, normalized=1, cutoffFactor=5),
        el("rows lat", "LateralInteractions1D", "field m", size=[M, N], sigmaExc=1, amplitudeExc=2, sigmaInh=3, amplitudeInh=1, amplitudeGlobal=-0.01, circular=0, normalized=1, cutoffFactor=4),
    )


def half_step() -> dict:
    """deltaT = 0.5: dt is 0.5 ms, the taus stay in the same unit."""
    doc = step_orders()
    doc["simulator"]["deltaT"] = 0.5
    return doc


@pytest.mark.parametrize("make", [every_class, step_orders, half_step])
@pytest.mark.parametrize("backend", ["compiled", "reference"])
def test_classes_and_orders_match_emulator(make, backend: str, tmp_path: Path) -> None:
    doc = make()
    src = tmp_path / f"{make.__name__}.json"
    src.write_text(json.dumps(doc))
    net = dfc.network(dfc.load(str(imported(src, tmp_path))))
    sim = dfc.compile(net) if backend == "compiled" else dfc.ReferenceInterpreter(net)
    fields = [e["label"] for e in doc["simulator"]["elements"] if e["class"] == "NeuralField"]
    times = [1, 2, 3, 10, 40]
    want = checkpoints(Emulator(doc), fields, times)
    errors = worst(checkpoints(sim, fields, times), want)
    assert max(errors.values()) <= TOLERANCE, errors
    assert max(np.abs(v).max() for v in want.values()) > 0.5  # the dynamics are not trivial


def test_kernel_rule_is_cosivinas() -> None:
    """dfc.semantics.kernels' `discretization: cosivina` samples what computeKernelRange and gauss sample."""
    from dfc.semantics.kernels import kernel_terms
    from dfc.lang.schema import GaussKernel

    for sigma in (0.3, 1, 2.5, 5, 20):
        for cutoff in (1, 3, 5):
            for n in (1, 2, 7, 10, 100):
                for circular in (True, False):
                    kr = _range(sigma, cutoff, n, circular)
                    want = _gauss(np.arange(-kr[1], kr[0] + 1), 0, sigma, True)
                    spec = GaussKernel(kind="gauss", sigma=sigma, limit=cutoff, discretization="cosivina")
                    (term,) = kernel_terms(spec, [n], "cyclic" if circular else "zero")
                    assert term.lows == (-kr[1],) and np.allclose(term.taps[0], want, rtol=0, atol=1e-15), (sigma, cutoff, n, circular)


def test_mapping_uses_the_expected_forms(tmp_path: Path) -> None:
    """Readable forms where they are exact: gauss specs, explicit broadcasting, silence where COSIVINA reads zeros."""
    src = tmp_path / "orders.json"
    src.write_text(json.dumps(step_orders()))
    text = import_file(src).yaml
    arch = dfc.load(str(imported(src, tmp_path)))
    specs = {p: e.spec for p, e in arch.elements.items()}
    assert specs["k_before"].kind == "convolution" and not specs["k_before"].starts_silent  # stepped before its reader
    assert specs["z"].starts_silent and not specs["x"].starts_silent
    late = [c for c in arch.connections if c.source == "y" and c.target == "x"]
    assert late and late[0].starts_silent and [s.op for s in late[0].steps] == ["gain"]  # silent, so a step
    assert specs["sum_late"].kind == "sum" and any(c.starts_silent for c in arch.connections if c.target == "sum_late")
    assert specs["z"].kernel[0].discretization == "cosivina" and "kind: array" in text  # row-wise kernels are arrays


# ----------------------------------------------------------------------------------------------
# Validity, round trip, names


def test_output_validates_and_round_trips(tmp_path: Path) -> None:
    src = zero_noise(PRESETS[1], tmp_path)
    out = imported(src, tmp_path)
    done = subprocess.run([*DFC, "validate", out], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    first = dfc.load(str(out))
    shown = tmp_path / "shown.yaml"
    shown.write_text(first.to_yaml())
    assert dfc.load(str(shown)).canonical() == first.canonical()
    assert import_file(src).yaml == out.read_text()  # deterministic
    text = out.read_text()
    assert text.startswith("# Imported by `dfc import-cosivina` from ")
    assert "one COSIVINA time unit = 1 ms" in text and "starts_silent" in text


def test_names_are_sanitised_and_collisions_reported(tmp_path: Path) -> None:
    doc = simulator(
        el("stim (a)", "GaussStimulus1D", size=[1, N], sigma=2, amplitude=3, position=5, circular=1, normalized=0),
        field("field u", (1, N), "stim (a)", "a -> b"),
        field("field-u", (1, N), "a -> b"),
        el("a -> b", "GaussKernel1D", "field u", size=[1, N], sigma=2, amplitude=1, circular=1, normalized=1, cutoffFactor=5),
    )
    src = tmp_path / "names.json"
    src.write_text(json.dumps(doc))
    result = import_file(src)
    arch = dfc.load(str(imported(src, tmp_path)))
    assert set(arch.elements) == {"stim_a", "field_u", "field_u_2", "a_b"}
    assert all(__import__("re").match(NAME_PATTERN, n) for n in arch.elements)
    assert result.collisions == [("field-u", "field_u", "field_u_2")]
    assert "'field-u' -> field_u_2" in result.yaml
    done = subprocess.run([*DFC, "import-cosivina", src, "-o", tmp_path / "n.yaml"], capture_output=True, text=True)
    assert done.returncode == 0 and "renamed 'field-u' to field_u_2" in done.stdout


def test_noise_becomes_field_noise(tmp_path: Path) -> None:
    """NormalNoise through a sigma-0 kernel of amplitude 2: q = 2, the same variance per step."""
    out = imported(SHARED / f"{PRESETS[1]}.json", tmp_path)
    specs = {p: e.spec for p, e in dfc.load(str(out)).elements.items()}
    assert [specs[f].noise.strength for f in ("field_u", "field_v", "field_w")] == [2.0, 1.0, 2.0]
    assert "noise" not in " ".join(specs) and "independent noise" in out.read_text()
    doc = simulator(
        field("f", (1, 64), "nk", tau=20, h=0),
        el("n", "NormalNoise", size=[1, 64], amplitude=3),
        el("nk", "GaussKernel1D", "n", size=[1, 64], sigma=2, amplitude=1.5, circular=1, normalized=1, cutoffFactor=5),
    )
    src = tmp_path / "noise.json"
    src.write_text(json.dumps(doc))
    spec = dfc.load(str(imported(src, tmp_path))).elements["f"].spec
    assert spec.noise.strength == 3 and spec.noise.kernel.amplitude == 1.5 and spec.border == "cyclic"
    sim = dfc.compile(dfc.load(str(imported(src, tmp_path))), seed=1, batch=400)
    sim.step()  # u = 0 + dt/tau * q/sqrt(dt) * (k * xi): sd = q sqrt(dt)/tau * |k|
    taps = np.exp(-np.arange(-10, 11) ** 2 / 8.0)
    expected = 3 / 20 * 1.5 * np.sqrt(np.sum((taps / taps.sum()) ** 2))
    assert abs(sim.read("f", "activation").std() / expected - 1) < 0.03


# ----------------------------------------------------------------------------------------------
# Malformed files


def _truncated(tmp_path: Path) -> Path:
    path = tmp_path / "bad.json"
    path.write_text((SHARED / f"{PRESETS[1]}.json").read_text()[:2000])
    return path


def _edited(tmp_path: Path, edit) -> Path:
    doc = json.loads((SHARED / f"{PRESETS[1]}.json").read_text())
    edit({e["label"]: e for e in doc["simulator"]["elements"]})
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc))
    return path


def _set(label: str, key: str, value):
    return lambda els: els[label].__setitem__(key, value)


MALFORMED = {
    "truncated": (_truncated, ["not valid JSON", "truncated"]),
    "unknown class": (lambda t: _edited(t, _set("u -> v", "class", "GaussKernel3D")), ["'u -> v'", "unknown COSIVINA class", "GaussKernel3D"]),
    "missing input": (lambda t: _edited(t, _set("w -> v", "input", [{"label": "field x", "component": "output"}])), ["'w -> v'", "'field x'", "not an element"]),
    "size mismatch": (lambda t: _edited(t, lambda els: els["u -> w"]["param"].__setitem__("size", [1, 100])), ["'u -> w'", "'field u'", "[1, 180]", "[1, 100]"]),
    "same-step read": (lambda t: _edited(t, lambda els: els["field w"].__setitem__("input", [{"label": "field u", "component": "output"}])), ["'field w'", "'field u'", "stepped before it"]),
}


@pytest.mark.parametrize("case", list(MALFORMED))
def test_malformed_input_fails_cleanly(case: str, tmp_path: Path) -> None:
    make, words = MALFORMED[case]
    src = make(tmp_path)
    with pytest.raises(CosivinaImportError) as info:
        import_file(src)
    assert all(w in str(info.value) for w in words), str(info.value)
    out = tmp_path / "out" / "x.yaml"
    out.parent.mkdir()
    done = subprocess.run([*DFC, "import-cosivina", src, "-o", out], capture_output=True, text=True)
    assert done.returncode == 1
    assert done.stderr.startswith("error: ") and words[0] in done.stderr and "Traceback" not in done.stderr
    assert os.listdir(out.parent) == []  # no output, no temporary file


@pytest.mark.parametrize(
    "elements,words",
    [
        ([field("a", (1, N)), el("k", "GaussKernel1D", "a", size=[1, N], sigma=1, amplitude=1, circular=1, normalized=1, cutoffFactor=5), field("b", (1, N), "k")], ["'b'", "'k'", "stepped before it"]),
        ([el("k2", "GaussKernel1D", "k1", size=[1, N], sigma=1, amplitude=1, circular=1, normalized=1, cutoffFactor=5), el("k1", "ScaleInput", "a", size=[1, N], amplitude=1), field("a", (1, N)), field("b", (1, N), "k2")], ["'k2'", "2 steps"]),
        ([field("a", (1, N)), el("s", "SumInputs", "a", "b", size=[1, N]), field("b", (1, N)), field("c", (1, N), "s")], ["'s'", "combines"]),
    ],
    ids=["same-step read", "two-step delay", "mixed delays"],
)
def test_step_orders_dfc_cannot_express_are_refused(elements, words, tmp_path: Path) -> None:
    src = tmp_path / "order.json"
    src.write_text(json.dumps(simulator(*elements)))
    with pytest.raises(CosivinaImportError) as info:
        import_file(src)
    assert all(w in str(info.value) for w in words), str(info.value)
