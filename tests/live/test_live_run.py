"""``dfc.live`` without a browser: frames, parameters, and the simulation thread steered by commands."""

from __future__ import annotations

import threading
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from dfc.lang.diagnostics import Diagnostics
from dfc.lang.loader import load
from dfc.live.frames import Snapshots, decode, encode, shown_elements
from dfc.live.runner import LiveRun
from dfc.live.tuning import Tuning, carry_state, parameters, retuned
from dfc.app.job import Job, prepare, start

ROOT = Path(__file__).resolve().parents[2]
DETECTION = ROOT / "examples" / "detection.yaml"
FIELD_2D = ROOT / "examples" / "field_2d.yaml"


def prepared(file: Path = DETECTION, **options):
    job = Job(file, steps=options.pop("steps", 0), seed=1, **options)
    return job, prepare(job, Diagnostics())


class Frames:
    """What the simulation thread publishes, for a test to wait on."""

    def __init__(self, live: LiveRun):
        self.items: list[tuple[dict, dict]] = []
        self.arrived = threading.Condition()
        live.publish = self.publish
        self.live = live

    def publish(self, header: dict, message: bytes) -> None:
        with self.arrived:
            self.items.append(decode(message))
            self.arrived.notify_all()

    def next(self, where=lambda header: True, timeout: float = 30.0) -> tuple[dict, dict]:
        """The next frame whose header satisfies ``where`` (asking for frames as a page would)."""
        seen = len(self.items)
        with self.arrived:
            while True:
                for header, arrays in self.items[seen:]:
                    if where(header):
                        return header, arrays
                seen = len(self.items)
                self.live.want_frame()
                assert self.arrived.wait(timeout), "no frame came"


def live_run(file: Path = DETECTION, total=None, **options) -> tuple[LiveRun, Frames]:
    job, ready = prepared(file, steps=total or 0)
    live = LiveRun(job, ready, start(job, ready), total=total, refresh_hz=50.0, **options)
    return live, Frames(live)


def test_a_frame_survives_encoding_1d_as_float32_2d_within_a_255th_of_its_range():
    _, ready = prepared(FIELD_2D)
    ready.stepper.run(30)
    shown = shown_elements(ready.network)
    wanted = [(s.id, c) for s in shown for c in s.channels]
    arrays = Snapshots(shown).take(ready.stepper, wanted)
    assert any(a.ndim == 2 for a in arrays.values()), "field_2d has a 2-D field"
    header, back = decode(encode({"step": 30}, arrays))
    assert header["step"] == 30 and set(back) == set(arrays)
    for key, value in arrays.items():
        if value.ndim == 2:  # to half a level of 255 over its range
            np.testing.assert_allclose(back[key], value, atol=float(value.max() - value.min()) / 255 * 0.51 + 1e-9, err_msg=str(key))
        else:  # as float32
            np.testing.assert_array_equal(back[key], np.asarray(value, np.float32), err_msg=str(key))


def test_sliders_cover_declared_parameters_and_field_attributes_with_their_units():
    table = {p.key: p for p in parameters(load(ROOT / "architectures/curiosity/curiosity.yaml"))}
    tau = table["habituation.tau_build"]
    assert (tau.value, tau.unit, tau.minimum) == (4.0, "s", 0.0) and tau.maximum == 12.0
    assert tau.override(2) == "habituation.tau_build=2.0 s"
    assert table["habituation.object_selection_nf.resting_level"].value == -0.75
    assert table["habituation.visual_memory.tau_decay"].unit == "ms"
    assert table["habituation.inhibition"].minimum < -0.4 < table["habituation.inhibition"].maximum


def test_a_new_value_at_step_0_gives_the_run_of_the_same_value_given_with_p():
    job, ready = prepared()
    tuning = Tuning.of(ready.architecture)
    tuning.set("stimulus_strength", 3.0)
    new = retuned(job, tuning)
    carry_state(ready.stepper, new.stepper)
    new.stepper.run(100)
    _, given = prepared(overrides=["stimulus_strength=3"])
    given.stepper.run(100)
    np.testing.assert_array_equal(new.stepper.read("u", "activation"), given.stepper.read("u", "activation"))
    ready.stepper.run(100)
    assert not np.array_equal(ready.stepper.read("u", "activation"), given.stepper.read("u", "activation"))


def test_a_refused_value_is_not_applied_and_says_why():
    live, _ = live_run(paused=True)
    live.start()
    try:
        with pytest.raises(ValueError, match="tau"):
            live.set_parameter("u.tau", -5.0)
        assert live.tuning.changed == {}
        with pytest.raises(KeyError):
            live.set_parameter("u.no_such_thing", 1.0)
    finally:
        live.stop()


def test_pause_step_reset_and_a_parameter_change_mid_run():
    live, frames = live_run(total=None, paused=True, speed=None)
    live.subscribe([("u", "u"), ("u", "f")])
    live.start()
    try:
        header, _ = frames.next()
        assert (header["state"], header["step"]) == ("paused", 0)
        live.command("step", 7)
        header, arrays = frames.next(lambda h: h["step"] == 7)
        assert header["state"] == "paused" and arrays[("u", "u")].shape == (100,)
        live.command("run")
        frames.next(lambda h: h["step"] > 50)
        live.command("pause")
        paused, _ = frames.next(lambda h: h["state"] == "paused")
        assert live.status()["step"] == paused["step"], "a paused run does not step"

        # a change mid-run goes on from the current state: the same as carrying that state into a -p run
        at = paused["step"]
        state = live.sim.stepper.state_dict()
        live.set_parameter("stimulus_strength", 2.0)
        live.command("step", 40)
        _, arrays = frames.next(lambda h: h["step"] == at + 40)
        _, given = prepared(overrides=["stimulus_strength=2.0"])
        given.stepper.load_state_dict(state)
        given.stepper.run(40)
        np.testing.assert_array_equal(arrays[("u", "u")], given.stepper.read("u", "activation")[0].astype(np.float32))

        live.command("reset")
        header, arrays = frames.next(lambda h: h["step"] == 0)
        assert live.tuning.changed == {"stimulus_strength": 2.0}, "a reset keeps the parameters"
        np.testing.assert_array_equal(arrays[("u", "u")], np.full(100, -5.0, np.float32))
    finally:
        live.stop()


def test_a_run_with_an_end_closes_its_recording_there(tmp_path: Path):
    from dfc.viz.run import Run

    job, ready = prepared(steps=60)
    job = replace(job, record=tmp_path / "live.h5")
    live = LiveRun(job, ready, start(job, ready), total=60, refresh_hz=50.0, speed=None)
    frames = Frames(live)
    live.start()
    try:
        header, _ = frames.next(lambda h: h["state"] == "ended")
        assert header["step"] == 60
        run = Run.open(tmp_path / "live.h5")
        assert run.steps == 60 and run.summary["steps"] == 60
    finally:
        live.stop()
