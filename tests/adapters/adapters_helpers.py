"""Helpers of the adapter tests: ``dfc`` in a subprocess, recordings as plain Python."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from dfc.runtime.recording import read_recording

ROOT = Path(__file__).resolve().parents[2]
DFC = Path(sys.executable).with_name("dfc")
CURIOSITY = ROOT / "architectures/curiosity/curiosity.yaml"
BASELINE = ROOT / "architectures/curiosity/presets/baseline.yaml"
PANDA_BINDINGS = ROOT / "architectures/curiosity/bindings/panda.yaml"
DT_MS = 20.0
PHYSICS_MS = 1000.0 / 240

CUBE_RUN_SECONDS = 600
PROBES = ("explore", "exploit", "error_time", "ee_moving", "end_of_action", "dmp_created", "selected_dmp", "object_decision")
"""What the closed-loop runs record: the world-facing 0-D/1-D ports (the 2-D ones would be 80 kB a step)."""


def dfc(*args: Any, cwd: Path = ROOT, timeout: float = 900) -> subprocess.CompletedProcess[str]:
    """``dfc ARGS`` as a user runs it (the installed console script), stdout and stderr captured."""
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
    return subprocess.run([str(DFC), *map(str, args)], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)


def cube_run_command(record: Path, duration_s: float, *extra: Any) -> list[Any]:
    """The closed-loop command of the robot issue (baseline preset, the cube, seed 1)."""
    probes = [arg for name in PROBES for arg in ("--probe", name)]
    return ["run", CURIOSITY, "--world", "panda", "--object", "cube", "--preset", BASELINE, "--duration", f"{duration_s}s", "--seed", 1, "--record", record, *probes, *extra]


@dataclass
class Event:
    time_ms: float
    kind: str
    object: str
    goal_angle: float
    field_position: float
    ee: tuple[float, float, float]
    value: float
    detail: str

    def key(self) -> tuple[Any, ...]:
        """The event as a tuple that compares equal when every field is equal (NaN equal to NaN)."""
        number = lambda x: None if math.isnan(x) else x  # noqa: E731
        return (self.time_ms, self.kind, self.object, number(self.goal_angle), number(self.field_position),
                tuple(map(number, self.ee)), number(self.value), self.detail)


def events_of(recording: dict[str, Any]) -> list[Event]:
    text = lambda v: v.decode() if isinstance(v, bytes) else str(v)  # noqa: E731
    field = lambda e, name: float(e[name]) if name in e.dtype.names else math.nan  # noqa: E731  (a world's own fields)
    return [
        Event(float(e["time_ms"]), text(e["kind"]), text(e["object"]), field(e, "goal_angle"), field(e, "field_position"),
              (field(e, "ee_x"), field(e, "ee_y"), field(e, "ee_z")), float(e["value"]), text(e["detail"]))
        for e in recording["events"]
    ]


def step_at(time_ms: float, physics_ms: float = PHYSICS_MS) -> int:
    """Row of /time (and of the probes) whose inputs first show a world event of time ``time_ms``.

    Row k (time (k + 1) dt) holds the step that sensed the world at t = k dt, after the k-th advance. A Panda
    event carries the start time of the physics step (1/240 s) whose control update produced it; the advance
    that runs that step is the one whose end is not earlier than the step's end, so the event is first sensed
    by the row ceil((time_ms + physics_ms) / dt)."""
    return int(math.ceil((time_ms + physics_ms) / DT_MS - 1e-6))


@dataclass
class Run:
    returncode: int
    stderr: str
    wall_seconds: float
    recording: dict[str, Any]
    events: list[Event]

    @property
    def summary(self) -> dict[str, Any]:
        return json.loads(self.recording["attrs"]["summary"])

    def of_kind(self, kind: str) -> list[Event]:
        return [e for e in self.events if e.kind == kind]

    def probe(self, name: str) -> np.ndarray:
        return self.recording["probes"][name]


def load_run(returncode: int, stderr: str, wall_seconds: float, record: Path) -> Run:
    recording = read_recording(record)
    return Run(returncode, stderr, wall_seconds, recording, events_of(recording))
