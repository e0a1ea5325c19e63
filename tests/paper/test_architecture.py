"""The curiosity architecture itself (architectures/curiosity/): it validates with every preset, the
generated step equals the reference interpreter on it, and it runs 600 s with every input at zero."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

import dfc

ROOT = Path(__file__).resolve().parents[2]
CURIOSITY = ROOT / "architectures" / "curiosity" / "curiosity.yaml"
PRESETS = sorted((CURIOSITY.parent / "presets").glob("*.yaml"))
DFC = [sys.executable, "-m", "dfc.cli.main"]


def test_every_preset_is_tested():
    assert {p.stem for p in PRESETS} >= {"baseline", "error_inhibition", "persistence", "fast_habituation", "slow_habituation", "incremental"}


@pytest.mark.parametrize("preset", [None, *PRESETS], ids=lambda p: "no preset" if p is None else p.stem)
def test_validates(preset):
    command = DFC + ["validate", str(CURIOSITY)] + (["--preset", str(preset)] if preset else [])
    proc = subprocess.run(command, capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "error" not in proc.stdout + proc.stderr


def test_generated_step_equals_the_reference_interpreter_on_it():
    """Every state after 12 steps (float64, numpy noise, the same streams), with every input port driven
    by random values, so the fields, traces and Hebbian weights all see input."""
    network = dfc.network(str(CURIOSITY), presets=[str(CURIOSITY.parent / "presets" / "baseline.yaml")])
    compiled = dfc.compile(network, dtype="float64", noise="numpy", seed=3)
    reference = dfc.ReferenceInterpreter(network, dtype="float64", noise="numpy", seed=3)
    rng = np.random.default_rng(0)
    states = [n.id for n in network.nodes.values() if n.kind in ("field", "memory_trace", "slow_boost", "iterative_boost", "hebbian")]
    assert len(states) > 50  # 38 fields, 16 memory traces, boosts, the Hebbian weights
    for _ in range(12):
        for port, node in compiled.input_ports.items():
            value = rng.uniform(0.0, 1.0, (1, *node.shape))
            compiled.set_input(port, value)
            reference.set_input(port, value)
        compiled.step()
        reference.step()
    for element in states:
        output = "weights" if network.nodes[element].kind == "hebbian" else "activation"
        a, b = compiled.read(element, output), reference.read(element, output)
        assert np.allclose(a, b, rtol=0, atol=1e-12), f"{element}: max difference {np.abs(a - b).max():g}"
    assert any(np.abs(compiled.read(e, "activation")).max() > 0.1 for e in states if network.nodes[e].kind == "memory_trace")


@pytest.mark.slow
def test_600_s_with_every_input_at_zero(tmp_path):
    """The paper's check: 600 s simulated with all inputs at zero, no NaN (the run stops naming the element
    if one appears); the resting architecture stays quiet and explores (no goal, no exploitation)."""
    out = tmp_path / "rest.h5"
    command = DFC + ["run", str(CURIOSITY), "--preset", str(CURIOSITY.parent / "presets" / "baseline.yaml"), "--duration", "600s",
                     "--seed", "1", "--dtype", "float32", "--noise", "pool", "--record", str(out), "--every", "250", "--quiet"]
    proc = subprocess.run(command, capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    with h5py.File(out, "r") as f:
        assert f.attrs["summary"] and len(f["time"]) == 120 and f["time"][-1] == pytest.approx(600_000.0)
        probes = {name: f["probes"][name][:] for name in f["probes"]}
    assert len(probes) > 30
    for name, values in probes.items():
        assert np.isfinite(values).all(), name
    assert probes["locus_coeruleus.exploit_node"].max() < 0.5
