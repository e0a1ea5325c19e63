"""The simulator, schedules, recordings, checkpoints and the `dfc run`/`dfc compile` commands."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

import dfc
from dfc.runtime.recording import Recorder, read_recording
from dfc.runtime.schedule import load_schedule
from dfc.runtime.simulator import SimulationError, Simulator

DFC = [sys.executable, "-m", "dfc.cli.main"]


def write(path: Path, text: str) -> Path:
    path.write_text(textwrap.dedent(text))
    return path


def run_cli(*args: str, cwd: Path | None = None, check: bool = True) -> subprocess.CompletedProcess:
    result = subprocess.run(DFC + list(args), capture_output=True, text=True, cwd=cwd)
    assert "Traceback" not in result.stderr, result.stderr
    if check:
        assert result.returncode == 0, result.stderr
    return result


def test_dfc_run_writes_the_recording_layout(tmp_path):
    out = tmp_path / "out.h5"
    result = run_cli("run", "examples/detection.yaml", "--duration", "2s", "--record", str(out), "--probe", "u", "--probe", "u:activation", "--seed", "4")
    assert "100 steps (2 s simulated)" in result.stderr and "steps/s" in result.stderr and "real time" in result.stderr
    with h5py.File(out, "r") as f:
        assert f["time"].shape == (100,) and f["time"][0] == 20.0 and f["time"][-1] == 2000.0
        assert f["probes/u"].shape == (100, 100) and f["probes/u:activation"].shape == (100, 100)
        assert f["probes/u"].chunks is not None
        attrs = dict(f.attrs)
    for key in ("architecture", "architecture_sha256", "seed", "dt_ms", "dtype", "dfc_version", "parameters"):
        assert key in attrs
    assert attrs["seed"] == 4 and attrs["dt_ms"] == 20.0 and attrs["dtype"] == "float64"
    assert attrs["noise"] == "philox" and attrs["sigmoid_form"] == "exp"  # what the numbers depend on
    assert json.loads(attrs["parameters"]) == {"stimulus_strength": 7}
    reloaded = tmp_path / "arch.yaml"
    reloaded.write_text(attrs["architecture"])
    assert dfc.load(reloaded).canonical()["elements"] == dfc.load("examples/detection.yaml").canonical()["elements"]
    # the recorded run is the run: replay it in-process with the same seed
    compiled = dfc.compile("examples/detection.yaml", seed=4)
    compiled.run(100)
    assert np.array_equal(read_recording(out)["probes"]["u:activation"][-1], compiled.read("u", "activation")[0])


def test_dfc_run_batch_records_a_batch_axis(tmp_path):
    out = tmp_path / "b.h5"
    run_cli("run", "examples/selection.yaml", "--steps", "10", "--batch", "3", "--record", str(out), "--probe", "u", "--dtype", "float32")
    with h5py.File(out, "r") as f:
        assert f["probes/u"].shape == (10, 3, 100) and f["probes/u"].dtype == np.float32
        assert json.loads(f.attrs["seeds"]) == [1, 2, 3]


def test_a_resumed_run_is_bit_identical_to_an_uninterrupted_one(tmp_path):
    for stepper in (lambda: dfc.compile("examples/field_2d.yaml", dtype="float32"), lambda: dfc.ReferenceInterpreter(dfc.network("examples/habituation.yaml"))):
        whole = Simulator(stepper())
        whole.run(steps=80)
        first = Simulator(stepper())
        first.run(steps=30)
        first.save_state(tmp_path / "state.npz")
        resumed = Simulator(stepper())
        resumed.load_state(tmp_path / "state.npz")
        resumed.run(steps=50)
        network = whole.network
        for node in network.nodes.values():
            if node.dynamic:
                assert np.array_equal(whole.read(node.id, "activation"), resumed.read(node.id, "activation")), node.id


def test_checkpoints_move_between_cli_runs_with_a_changed_parameter(tmp_path):
    state = tmp_path / "s.npz"
    run_cli("run", "examples/detection.yaml", "--steps", "100", "--save-state", str(state))
    out = tmp_path / "r.h5"
    run_cli("run", "examples/detection.yaml", "-p", "stimulus_strength=0", "--load-state", str(state), "--steps", "150", "--record", str(out), "--probe", "u")
    u = read_recording(out)["probes"]["u"]
    assert u[0].max() > 0.9 and u[-1].max() < 0.1  # the peak decays once the stimulus is gone
    assert read_recording(out)["time"][0] == pytest.approx(2020.0)  # time continues from the checkpoint


def test_sigterm_leaves_a_readable_recording_of_every_step_before_it(tmp_path):
    out = tmp_path / "long.h5"
    proc = subprocess.Popen(DFC + ["run", "examples/field_2d.yaml", "--duration", "3600s", "--record", str(out), "--probe", "u"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while time.time() < deadline:
        time.sleep(0.5)
        if out.exists() and out.stat().st_size > 2_000_000:
            break
    time.sleep(1.0)  # past the first flush (64 steps): steps held only in the recorder's buffer must land too
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    assert "interrupted by SIGTERM" in err and "Traceback" not in err
    rec = read_recording(out)
    steps = len(rec["time"])
    assert steps > 64 and rec["probes"]["u"].shape == (steps, 100, 100)
    assert np.all(np.diff(rec["time"]) == 20.0) and rec["time"][0] == 20.0
    assert json.loads(rec["attrs"]["summary"])["steps"] == steps


def test_schedules_drive_ports(tmp_path):
    schedule = write(tmp_path / "s.yaml", """
        inputs:
          cue:
            - {at: 0.2 s, until: 1.2 s, bump: {center: 40, sigma: 4, amplitude: 6}}
            - {at: 2 s, for: 100 ms, every: 1 s, count: 3, value: 0.5}
    """)
    compiled = dfc.compile("examples/working_memory.yaml")
    ports = {p: (tuple(n.shape), 0.0) for p, n in compiled.input_ports.items()}
    s = load_schedule(schedule, ports).ports["cue"]
    assert s(0.0).max() == 0.0 and s(500.0).max() == pytest.approx(6.0) and s(1200.0).max() == 0.0
    assert np.argmax(s(500.0)) == 40
    assert np.all(s(2050.0) == 0.5) and np.all(s(2150.0) == 0.0) and np.all(s(4050.0) == 0.5) and np.all(s(5050.0) == 0.0)
    out = tmp_path / "r.h5"
    run_cli("run", "examples/working_memory.yaml", "--duration", "4s", "--inputs", "examples/schedules/working_memory.yaml", "--record", str(out), "--probe", "memory", "--probe", "cue")
    rec = read_recording(out)
    assert rec["probes"]["cue"][20].max() > 5 and rec["probes"]["cue"][-1].max() == 0.0
    assert rec["probes"]["memory"][-1].max() > 0.9  # remembered after the cue


def test_csv_schedules_and_schedule_errors(tmp_path):
    arch = write(tmp_path / "a.yaml", """
        name: nodes
        dt: 10 ms
        elements:
          a: {kind: input_port}
          n: {kind: field, tau: 100 ms, resting_level: -1}
        couplings: [{from: a, to: n}]
    """)
    csv = tmp_path / "s.csv"
    csv.write_text("time_s,a\n0,0\n0.5,2\n1.0,0\n")
    compiled = dfc.compile(str(arch))
    ports = {p: (tuple(n.shape), 0.0) for p, n in compiled.input_ports.items()}
    s = load_schedule(csv, ports).ports["a"]
    assert s(100.0) == 0 and s(600.0) == 2 and s(1500.0) == 0
    bad = write(tmp_path / "bad.yaml", """
        inputs:
          b: [{at: 1 s, value: 1}]
          a: [{at: 1, value: 1}]
    """)
    result = run_cli("run", str(arch), "--steps", "5", "--inputs", str(bad), check=False)
    assert result.returncode == 1
    assert "bad.yaml:3:3: error: the architecture has no input port `b`" in result.stderr
    assert "bad.yaml:4:12: error: `at`: the duration 1 has no unit" in result.stderr


def test_a_blow_up_stops_the_run_naming_the_element_and_the_step(tmp_path):
    arch = write(tmp_path / "boom.yaml", """
        name: boom
        dt: 20 ms
        elements:
          calm: {kind: field, tau: 100 ms, resting_level: -1}
          runaway: {kind: field, shape: [5], tau: 100 ms, resting_level: 1, sigmoid: {kind: linear, factor: 30}}
        couplings: [{from: runaway, to: runaway}]
    """)
    sim = Simulator(dfc.compile(str(arch)))
    with pytest.raises(SimulationError, match=r"non-finite value in `runaway.*` at step \d+"):
        sim.run(steps=1000)
    out = tmp_path / "r.h5"
    result = run_cli("run", str(arch), "--steps", "1000", "--record", str(out), check=False)
    assert result.returncode == 1 and "non-finite value in `runaway" in result.stderr
    assert len(read_recording(out)["time"]) > 0  # what was recorded before is kept


def test_a_nan_from_a_port_is_found_by_the_periodic_non_finite_check():
    """A NaN entering through a port raises nothing (quiet NaNs propagate): the check every
    ``check_every`` steps finds it and names an element it reached."""
    compiled = dfc.compile("examples/working_memory.yaml")
    sim = Simulator(compiled, check_every=16)
    sim.run(steps=3)
    compiled.set_input("cue", np.full(100, np.nan))
    with pytest.raises(SimulationError, match=r"non-finite value in `\w+.*` found at step 16 "):
        sim.run(steps=100)
    assert compiled.step_index == 16


@pytest.mark.parametrize("batch", [1, 2])
def test_a_recording_holds_every_steps_value_of_every_probe(tmp_path, batch):
    """Rows equal what ``read`` gives after each step, for 0-D and 1-D elements, across more than one flush."""
    arch = write(tmp_path / "probed.yaml", """
        name: probed
        dt: 20 ms
        elements:
          drive: {kind: input_port}
          node: {kind: field, tau: 60 ms, resting_level: -1, noise: 0.2}
          u: {kind: field, shape: [6], tau: 100 ms, resting_level: -2, noise: 0.2}
        couplings: [{from: drive, to: node}, {from: node, to: u}]
    """)
    seeds = [4, 5][:batch]
    recorded = dfc.compile(str(arch), batch=batch, seeds=seeds, dtype="float32")
    probes = {"node": (), "u": (6,)} if batch == 1 else {"node": (batch,), "u": (batch, 6)}
    recorder = Recorder(tmp_path / "r.h5", {}, probes, dtype=np.float32, flush_every=8)
    sim = Simulator(recorded, recorder=recorder, probes=list(probes))
    sim.set_input("drive", lambda t_ms: np.sin(t_ms / 100.0) * 3.0)
    sim.run(steps=20)
    recorder.close()
    alone = dfc.compile(str(arch), batch=batch, seeds=seeds, dtype="float32")
    expected = {name: [] for name in probes}
    for k in range(20):
        alone.set_input("drive", np.sin(k * 20.0 / 100.0) * 3.0)
        alone.step()
        for name in probes:
            value = alone.read(name).copy()
            expected[name].append(value[0] if batch == 1 else value)
    rows = read_recording(tmp_path / "r.h5")["probes"]
    for name in probes:
        assert rows[name].shape == (20,) + probes[name]
        assert np.array_equal(rows[name], np.array(expected[name])), name
    assert len(np.unique(rows["node"])) > 10  # a value that changes from step to step


def test_dfc_compile_writes_a_readable_module(tmp_path):
    out = tmp_path / "step.py"
    result = run_cli("compile", "examples/modules_twice.yaml", "-o", str(out), "--dtype", "float32")
    source = out.read_text()
    assert "def bind(ns):" in source and "def step(first):" in source
    for name in ("strong.memory", "weak.memory", "readout", "strong.remembered -> readout"):
        assert name in source, name
    assert "lateral" in result.stderr and "->" in result.stderr  # the convolution methods chosen
    compile(source, str(out), "exec")


def test_dfc_compile_writes_the_native_kernels_c_source(tmp_path):
    out, c_file = tmp_path / "step.py", tmp_path / "step.c"
    result = run_cli("compile", "examples/field_2d.yaml", "-o", str(out), "--c", str(c_file))
    assert "int k0(void **P)" in c_file.read_text() and "kernels replacing" in result.stderr
    refused = run_cli("compile", "examples/field_2d.yaml", "--no-native", "--c", str(c_file), check=False)
    assert refused.returncode == 1 and "no native kernels" in refused.stderr


def test_run_reports_unknown_probes_and_ports_clearly(tmp_path):
    result = run_cli("run", "examples/detection.yaml", "--steps", "2", "--probe", "v", check=False)
    assert result.returncode == 1 and "no element `v`" in result.stderr
