"""HDF5 recordings, written as the run goes.

Layout::

    /time                      (steps,) float64, ms of simulated time after each recorded step
    /probes/<name>             (steps, [batch,] *shape), name = element path, or path:output
    /world/events              compound (time_ms, kind, object, goal_angle, field_position, ee_x, ee_y, ee_z, value, detail)
    /world/objects/<object>    (steps, 7) pose (x, y, z, qx, qy, qz, qw) at the record rate
    attributes of /            architecture (resolved YAML), architecture_sha256, seed, seeds, dt_ms, dtype,
                               dfc_version, parameters (JSON), batch, noise, command, started

Steps are buffered in memory and appended every ``flush_every`` steps (and on ``flush``/``close``), so
an interrupted run keeps every step up to the last flush; the simulator flushes on SIGINT/SIGTERM.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Mapping, Optional, Sequence

import h5py
import numpy as np

EVENT_DTYPE = np.dtype(
    [
        ("time_ms", "f8"),
        ("kind", h5py.string_dtype()),
        ("object", h5py.string_dtype()),
        ("goal_angle", "f8"),
        ("field_position", "f8"),
        ("ee_x", "f8"),
        ("ee_y", "f8"),
        ("ee_z", "f8"),
        ("value", "f8"),
        ("detail", h5py.string_dtype()),
    ]
)


def probe_dataset_name(name: str) -> str:
    """HDF5 names cannot contain '/'; element paths never do, so the probe name is used as is."""
    return name


@dataclass
class _Series:
    """A probe's dataset and the block of steps not yet written (preallocated: recording allocates nothing)."""

    dataset: h5py.Dataset
    block: np.ndarray


class Recorder:
    """Appends probe values (and world data) to an HDF5 file."""

    def __init__(self, path: str | Path, attributes: Mapping[str, Any], probes: Mapping[str, tuple[int, ...]], dtype: Any = np.float64, flush_every: int = 64):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.file = h5py.File(self.path, "w", libver="latest")
        for key, value in attributes.items():
            self.file.attrs[key] = value if not isinstance(value, (dict, list)) else json.dumps(value)
        self.file.attrs["started"] = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
        self.flush_every = flush_every
        self._time: list[float] = []
        self.time = self.file.create_dataset("time", shape=(0,), maxshape=(None,), dtype="f8", chunks=(4096,))
        self.time.attrs["unit"] = "ms"
        group = self.file.create_group("probes")
        self.series: dict[str, _Series] = {}
        for name, shape in probes.items():
            chunk_steps = max(1, min(256, (1 << 20) // max(1, int(np.prod(shape)) * np.dtype(dtype).itemsize)))
            ds = group.create_dataset(probe_dataset_name(name), shape=(0,) + tuple(shape), maxshape=(None,) + tuple(shape), dtype=dtype, chunks=(chunk_steps,) + tuple(shape))
            self.series[name] = _Series(ds, np.empty((flush_every,) + tuple(shape), dtype=dtype))
        world = self.file.create_group("world")
        self.events = world.create_dataset("events", shape=(0,), maxshape=(None,), dtype=EVENT_DTYPE, chunks=(256,))
        self._events: list[tuple] = []
        self.objects = world.create_group("objects")
        self._objects: dict[str, list[np.ndarray]] = {}
        self.file.swmr_mode = True
        self.steps = 0
        self.closed = False

    # ------------------------------------------------------------------------------------------
    def record(self, time_ms: float, values: Mapping[str, np.ndarray]) -> None:
        row = len(self._time)
        for name, series in self.series.items():
            series.block[row] = values[name]  # a copy, cast to the recording's dtype
        self._time.append(time_ms)
        self.steps += 1
        if len(self._time) >= self.flush_every:
            self.flush()

    def world_events(self, events: Iterable[Any]) -> None:
        for e in events:
            ee = tuple(e.ee_position)
            self._events.append((e.time_ms, e.kind, e.object, e.goal_angle, e.field_position, ee[0], ee[1], ee[2], e.value, e.detail))

    def object_poses(self, poses: Mapping[str, np.ndarray]) -> None:
        for name, pose in poses.items():
            self._objects.setdefault(name, []).append(np.asarray(pose, dtype=np.float64).reshape(7))

    def flush(self) -> None:
        if self.closed:
            return
        n = len(self._time)
        if n:
            start = self.time.shape[0]
            self.time.resize((start + n,))
            self.time[start:] = np.asarray(self._time)
            for series in self.series.values():
                ds = series.dataset
                ds.resize((start + n,) + ds.shape[1:])
                ds[start:] = series.block[:n]
            self._time.clear()
        if self._events:
            start = self.events.shape[0]
            self.events.resize((start + len(self._events),))
            self.events[start:] = np.array(self._events, dtype=EVENT_DTYPE)
            self._events.clear()
        for name, rows in self._objects.items():
            if not rows:
                continue
            if name not in self.objects:
                self.objects.create_dataset(name, shape=(0, 7), maxshape=(None, 7), dtype="f8", chunks=(1024, 7))
            ds = self.objects[name]
            start = ds.shape[0]
            ds.resize((start + len(rows), 7))
            ds[start:] = np.stack(rows)
            rows.clear()
        self.file.flush()

    def close(self, summary: Optional[Mapping[str, Any]] = None) -> None:
        if self.closed:
            return
        self.flush()
        if summary:
            self.file.attrs["summary"] = json.dumps(summary)
        self.file.close()
        self.closed = True


def architecture_attributes(architecture: Any, seeds: Sequence[int], dtype: Any, batch: int, noise: str, command: str = "") -> dict[str, Any]:
    import dfc

    text = architecture.to_yaml()
    return {
        "architecture": text,
        "architecture_sha256": hashlib.sha256(text.encode("utf-8")).hexdigest(),
        "architecture_name": architecture.name,
        "architecture_file": architecture.file,
        "seed": int(seeds[0]) if seeds else 0,
        "seeds": json.dumps([int(s) for s in seeds]),
        "dt_ms": float(architecture.dt_ms),
        "dtype": np.dtype(dtype).name,
        "dfc_version": dfc.__version__,
        "parameters": json.dumps(architecture.parameters, default=str),
        "batch": int(batch),
        "noise": noise,
        "command": command,
    }


def read_recording(path: str | Path) -> dict[str, Any]:
    """A recording as plain arrays (for tests, plots and notebooks)."""
    with h5py.File(path, "r", swmr=True) as f:
        out: dict[str, Any] = {"time": f["time"][:], "probes": {k: f["probes"][k][:] for k in f["probes"]}, "attrs": dict(f.attrs)}
        out["events"] = f["world/events"][:] if "world/events" in f else np.zeros(0, EVENT_DTYPE)
        out["objects"] = {k: f["world/objects"][k][:] for k in f["world/objects"]} if "world/objects" in f else {}
    return out
