"""Both steppers, the compiled step and the reference interpreter, implement ``dfc.runtime.stepper.Stepper``."""

from __future__ import annotations

import inspect
from pathlib import Path

import h5py
import numpy as np
import pytest

import dfc
from dfc.reference import ReferenceInterpreter
from dfc.runtime.recording import Recorder
from dfc.runtime.simulator import Simulator
from dfc.runtime.stepper import Stepper

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "detection.yaml"


def _steppers():
    network = dfc.network(str(EXAMPLE))
    return {"compiled": dfc.compile(network, native=False), "reference": ReferenceInterpreter(network)}


def _members() -> list[str]:
    hinted = [n for n in Stepper.__annotations__]
    methods = [n for n, v in vars(Stepper).items() if not n.startswith("_") and (inspect.isfunction(v) or isinstance(v, property))]
    return hinted + methods


@pytest.mark.parametrize("which", ["compiled", "reference"])
def test_each_stepper_has_every_member_of_the_protocol(which):
    stepper = _steppers()[which]
    assert isinstance(stepper, Stepper)
    missing = [name for name in _members() if not hasattr(stepper, name)]
    assert not missing, f"{which} lacks {missing}"
    for name, value in vars(Stepper).items():  # methods take the parameters the protocol names
        if inspect.isfunction(value) and not name.startswith("_"):
            wanted = list(inspect.signature(value).parameters)[1:]
            given = list(inspect.signature(getattr(stepper, name)).parameters)
            assert given[: len(wanted)] == wanted, f"{which}.{name}{given} is not {name}{wanted}"
    assert isinstance(stepper.live_views, bool) and stepper.batch == 1 and stepper.step_index == 0


def test_live_views_says_whether_a_read_array_follows_the_steps():
    for which, stepper in _steppers().items():
        before = stepper.read("u", "activation")
        kept = before.copy()
        stepper.run(20)
        after = stepper.read("u", "activation")
        assert not np.array_equal(after, kept), "the field does not move; the test shows nothing"
        assert (after is before) == stepper.live_views, which
        assert np.array_equal(before, after) == stepper.live_views, which


def test_the_simulator_records_the_same_probes_from_either_stepper(tmp_path):
    runs = {}
    for which, stepper in _steppers().items():
        out = tmp_path / f"{which}.h5"
        recorder = Recorder(out, {"dt_ms": stepper.network.dt_ms}, {"u": (100,), "u:activation": (100,)}, flush_every=4)
        sim = Simulator(stepper, recorder=recorder, probes=["u", "u:activation"])
        sim.run(steps=30)
        recorder.close()
        with h5py.File(out) as f:
            runs[which] = {name: f["probes"][name][...] for name in ("u", "u:activation")}
        assert len(runs[which]["u"]) == 30 and np.ptp(runs[which]["u:activation"][:, 50]) > 0.5
    for name in ("u", "u:activation"):
        np.testing.assert_allclose(runs["compiled"][name], runs["reference"][name], rtol=0, atol=1e-12)
