"""Recordings made with the real ``dfc run`` (or the real ``Recorder``), shared by the viz tests."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import dfc
from dfc.runtime.recording import Recorder, architecture_attributes
from viz_helpers import DATA, EVENT_SCHEMA, EVENTS, dfc_cli

EVERY_KIND_PROBES = ("intention", "cos", "perception", "memory", "space", "weights:weights")


@pytest.fixture(scope="session")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """every_kind.yaml run for 1.5 s with 0-D, 1-D and 2-D probes."""
    out = tmp_path_factory.mktemp("run") / "every_kind.h5"
    args = ["run", str(DATA / "every_kind.yaml"), "--duration", "1.5s", "--record", str(out), "-q"]
    for probe in EVERY_KIND_PROBES:
        args += ["--probe", probe]
    done = dfc_cli(*args)
    assert done.returncode == 0, done.stderr
    return out


@pytest.fixture(scope="session")
def batch_recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("batch") / "batch.h5"
    done = dfc_cli("run", str(DATA / "every_kind.yaml"), "--duration", "0.5s", "--batch", "3", "--record", str(out), "--probe", "intention", "--probe", "perception", "-q")
    assert done.returncode == 0, done.stderr
    return out


@pytest.fixture(scope="session")
def world_recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A recording of nested_modules.yaml with world events, written by the real ``Recorder``."""
    out = tmp_path_factory.mktemp("world") / "world.h5"
    arch = dfc.load(DATA / "nested_modules.yaml")
    probes = {"choice": (), "left.field": (50,), "decision.select": (50,)}
    recorder = Recorder(out, architecture_attributes(arch, [7], np.float64, 1, "numpy", command="crafted by tests/viz"), probes, events=EVENT_SCHEMA)
    cells = np.arange(50)
    for step in range(1, 101):
        t = step * 20.0
        bump = np.exp(-((cells - 10 - step * 0.3) ** 2) / 18.0)
        recorder.record(t, {"choice": np.array(math.sin(t / 300.0)), "left.field": bump, "decision.select": bump - 0.5})
        recorder.object_poses({"cube": np.array([0.5, 0.0, 0.02, 0, 0, 0, 1.0])})
    recorder.world_events(EVENTS)
    recorder.close(summary={"steps": 100, "exit_code": 0})
    return out
