"""Non-finite values at run time: a NaN given to an input port stops the step it would enter (naming the port
and the time), a diverging element is named in 1-D and 2-D, and the recording says at which step the first
non-finite value appeared."""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

import h5py
import numpy as np
import pytest

import dfc
from dfc.runtime.recording import Recorder, architecture_attributes
from dfc.runtime.simulator import SimulationError, Simulator, non_finite_at

RUNAWAY = """
    name: runaway_{dims}d
    dt: 20 ms
    kernels:
      excitation: {{kind: gauss, amplitude: 30, sigma: 3}}
    elements:
      stimulus: {{kind: gauss_input, shape: {shape}, center: {center}, sigma: 3, amplitude: 5}}
      calm: {{kind: field, tau: 100 ms, resting_level: -1}}
      u: {{kind: field, shape: {shape}, tau: 100 ms, resting_level: -1, lateral: excitation, sigmoid: {{kind: linear, factor: 30}}}}
    couplings: [{{from: stimulus, to: u}}]
"""


def runaway(tmp_path: Path, dims: int) -> Path:
    shape, center = ("[50]", "25") if dims == 1 else ("[20, 20]", "[10, 10]")
    path = tmp_path / f"runaway_{dims}d.yaml"
    path.write_text(textwrap.dedent(RUNAWAY.format(dims=dims, shape=shape, center=center)))
    return path


@pytest.mark.parametrize("native", [True, False], ids=["native", "numpy"])
@pytest.mark.parametrize("dims", [1, 2])
def test_a_diverging_field_is_named_in_1d_and_2d(tmp_path, dims, native):
    """The overflow happens in an intermediate (the lateral convolution, the linear sigmoid) before any state
    is written: the element is still named, and the recording says at which step."""
    arch = runaway(tmp_path, dims)
    stepper = dfc.compile(str(arch), native=native)
    out = tmp_path / "r.h5"
    recorder = Recorder(out, architecture_attributes(dfc.load(arch), [1], np.float64, 1, "numpy"), {"calm": ()}, flush_every=16)
    sim = Simulator(stepper, recorder=recorder, probes=["calm"])
    with pytest.raises(SimulationError) as caught:
        sim.run(steps=2000)
    message = str(caught.value)
    assert message.startswith("non-finite value in `u") and "intermediate" not in message, message
    step = int(message.split(" at step ")[1].split()[0])
    assert stepper.step_index == step - 1  # the failed step is not counted
    recorder.close(summary={"steps": stepper.step_index})
    with h5py.File(out, "r") as f:
        assert f.attrs["first_non_finite_step"] == step
        assert json.loads(f.attrs["first_non_finite"])["where"].startswith("`u")
        assert f["time"].shape == (step - 1,)  # every finite step before it is recorded


def test_a_nan_from_a_schedule_stops_the_step_it_enters_naming_the_port_and_time(tmp_path):
    stepper = dfc.compile("examples/working_memory.yaml")
    out = tmp_path / "r.h5"
    recorder = Recorder(out, architecture_attributes(dfc.load("examples/working_memory.yaml"), [1], np.float64, 1, "numpy"), {"memory": (100,)}, flush_every=8)
    sim = Simulator(stepper, recorder=recorder, probes=["memory"])
    sim.set_input("cue", lambda t: np.full(100, np.nan) if t >= 1000.0 else np.zeros(100))
    with pytest.raises(SimulationError, match=r"input port `cue` was given NaN at \[0\] \(100 non-finite values\) for step 51 \(t = 1 s\); the step was not taken"):
        sim.run(steps=500)
    assert stepper.step_index == 50 and np.isfinite(stepper.read("memory")).all()
    recorder.close()
    with h5py.File(out, "r") as f:
        assert f["time"].shape == (50,) and np.isfinite(f["probes/memory"][:]).all()  # no NaN row recorded
        assert f.attrs["first_non_finite_step"] == 51
        assert json.loads(f.attrs["first_non_finite"]) == {"step": 51, "time_ms": 1000.0, "where": "input port `cue`"}


def test_a_constant_non_finite_input_is_refused_when_set():
    sim = Simulator(dfc.compile("examples/working_memory.yaml"))
    with pytest.raises(SimulationError, match=r"input port `cue` was given an infinity at \[7\] for step 1"):
        sim.set_input("cue", np.where(np.arange(100) == 7, np.inf, 0.0))


def test_the_recording_notes_the_first_non_finite_row_of_a_probe(tmp_path):
    """A NaN written into the state directly (as native kernels can make one without a floating-point error)
    is found by the periodic check; the recording's own scan gives the exact first step."""
    stepper = dfc.compile("examples/detection.yaml")
    out = tmp_path / "r.h5"
    recorder = Recorder(out, {"dt_ms": 20.0}, {"u": (100,)}, flush_every=16)
    sim = Simulator(stepper, recorder=recorder, probes=["u"], check_every=64)
    sim.run(steps=21)
    stepper.read("u", "activation")[0, 3] = np.nan  # a state buffer: NaN from here on
    with pytest.raises(SimulationError, match=r"found at step 64 "):
        sim.run(steps=100)
    recorder.close()
    with h5py.File(out, "r") as f:
        rows = f["probes/u"][:]
        assert np.isfinite(rows[:21]).all() and not np.isfinite(rows[21]).all()
        assert f.attrs["first_non_finite_step"] == 22 and "probe `u`" in f.attrs["first_non_finite"]


@pytest.mark.parametrize(("value", "expected"), [
    (np.zeros(4), None), (1.5, None), (np.array([True, False]), None), (np.array([1e308, 1e308]), None),
    (np.array([0.0, np.nan, np.nan]), "NaN at [1] (2 non-finite values)"), (float("-inf"), "an infinity"),
    (np.array([[0.0, 0.0], [0.0, np.inf]]), "an infinity at [1, 1]"),
])
def test_non_finite_at_says_what_is_wrong(value, expected):
    assert non_finite_at(value) == expected
