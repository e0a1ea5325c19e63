"""HDF5 recordings, written as the run goes.

Layout::

    /time                      (steps,) float64, ms of simulated time after each recorded step
    /probes/<name>             (steps, [batch,] *shape), name = element path, or path:output
    /world/events              compound (time_ms, kind, object, <the world's fields>, value, detail); attributes
                               kinds and fields (JSON): the world's EventSchema (dfc.runtime.events)
    /world/objects/<object>    (steps, 7) pose (x, y, z, qx, qy, qz, qw) at the record rate
    attributes of /            architecture (resolved YAML), architecture_sha256, seed, seeds, dt_ms, dtype,
                               dfc_version, parameters (JSON), batch, noise, command, started

Steps are buffered in memory and appended every ``flush_every`` steps (and on ``flush``/``close``), so
an interrupted run keeps every step up to the last flush; the simulator flushes on SIGINT/SIGTERM. A
killed writer leaves a file that opens with ``h5py.File(path, "r", swmr=True)`` (or after ``h5clear -s``).

Faults: the recording is locked (``FILE.lock``, a second writer is refused before it steps); the disk
space a flush will use is allocated before HDF5 writes (a full disk stops the recording with every
flushed step intact, instead of failing inside HDF5, whose close then crashes); the first non-finite
value of a probe is noted (attributes ``first_non_finite_step`` and ``first_non_finite``).
"""

from __future__ import annotations

import ctypes
import datetime as _dt
import hashlib
import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Mapping, Optional, Sequence

import h5py
import numpy as np

from dfc.runtime.events import GENERIC_EVENTS, EventSchema
from dfc.runtime.files import WRITABLE_HINT, FileError, OutputLock, check_writable, os_reason, reserve, trim_hdf5

class OutputError(FileError):
    """The recording cannot be written (no room, no permission, another writer): the run stops; every
    step flushed before is in the file."""


METADATA_BYTES = 64 * 1024
"""Disk space allocated past what a flush's chunks need: HDF5's chunk index, object headers, attributes."""

AHEAD_BYTES = 4 << 20
"""Disk space allocated at once when a flush needs more (less if the disk has less): most flushes then
need no allocation of their own."""

def event_disk_bytes(schema: EventSchema) -> int:
    """An upper bound of one world event's bytes in its chunk (three variable-length strings, the floats)."""
    return 2 * (3 * 16 + (2 + len(schema.fields)) * 8)

FULL_HINT = "free space on that disk, or record elsewhere (--record PATH); fewer probes (--probe) or --every N record less"

_ABANDONED: list[Any] = []
"""h5py objects of recordings whose write failed inside HDF5: never closed or freed (HDF5 crashes when a
dataset whose flush failed is closed a second time, as freeing the object would do)."""


@dataclass
class _Series:
    """A probe's dataset and the block of steps not yet written (preallocated: recording allocates nothing)."""

    dataset: h5py.Dataset
    block: np.ndarray


def _new_chunk_bytes(chunk_rows: int, chunk_bytes: int, start: int, rows: int) -> int:
    """Disk bytes the chunks first touched by rows [start, start + rows) take (a chunk is allocated whole,
    once: rows c * (k - 1) + 1 .. c * k fill chunk k)."""
    return (math.ceil((start + rows) / chunk_rows) - math.ceil(start / chunk_rows)) * chunk_bytes if rows > 0 else 0


def _geometry(dataset: h5py.Dataset, itemsize: int) -> tuple[int, int]:
    """(rows per chunk, bytes per chunk) of a dataset."""
    return dataset.chunks[0], int(np.prod(dataset.chunks)) * itemsize


def _first_non_finite_row(block: np.ndarray) -> Optional[int]:
    """The first row (step) holding a NaN or an infinity: per-row sums are tested (one pass), a sum that
    overflowed only sends the row to the exact test."""
    if block.dtype.kind != "f" or not len(block):
        return None
    with np.errstate(all="ignore"):
        if np.isfinite(np.add.reduce(block, axis=None)):
            return None
        sums = np.add.reduce(block.reshape(len(block), -1), axis=1)
    for row in np.flatnonzero(~np.isfinite(sums)):
        if not np.isfinite(block[row]).all():
            return int(row)
    return None


def _h5_reason(exc: BaseException) -> str:
    """An h5py error in words: HDF5 puts the OS error inside its message (``errno = 28, ...``)."""
    text = str(exc)
    found = re.search(r"errno = (\d+)", text)
    if found:
        number = int(found.group(1))
        if number == 11:
            return "the file is open in another program (HDF5 file lock)"
        return os_reason(OSError(number, ""))
    return text.splitlines()[0] if text else type(exc).__name__


class Recorder:
    """Appends probe values (and world data) to an HDF5 file."""

    def __init__(self, path: str | Path, attributes: Mapping[str, Any], probes: Mapping[str, tuple[int, ...]], dtype: Any = np.float64, flush_every: int = 64,
                 events: EventSchema = GENERIC_EVENTS):
        self.path = Path(path)
        self.event_schema = events
        self.flush_every = flush_every
        self.steps = 0
        self.rows = 0
        """Steps in the file (flushed)."""
        self.closed = False
        self.failure: Optional[OutputError] = None
        self.first_non_finite: Optional[dict[str, Any]] = None
        self.reserved_short = 0
        """The most bytes a flush wrote past the space estimated for it (≤ 0: the estimate held)."""
        self._reserved_end = 0
        self._broken = False
        self._dt_ms = float(attributes.get("dt_ms", 0.0) or 0.0)
        check_writable(self.path, "recording")
        self.lock = OutputLock(self.path, "recording")
        try:
            self._create(attributes, probes, dtype)
        except BaseException:
            self.lock.release()
            raise

    def _create(self, attributes: Mapping[str, Any], probes: Mapping[str, tuple[int, ...]], dtype: Any) -> None:
        try:
            self.file = h5py.File(self.path, "w", libver="latest")
        except OSError as exc:
            raise OutputError(f"cannot write the recording: {_h5_reason(exc)}", self.path, WRITABLE_HINT) from None
        self._fd = self.file.id.get_vfd_handle()
        self._reserved_end = METADATA_BYTES * (1 + len(probes) // 16)
        problem = reserve(self._fd, 0, self._reserved_end, self.path.parent)
        if problem is not None:
            if self._abandon_empty():
                self.path.unlink(missing_ok=True)
            raise OutputError(f"{os_reason(problem)}: no room to start the recording", self.path, FULL_HINT)
        try:
            self._layout(attributes, probes, dtype)
            self.file.swmr_mode = True  # flushes
        except (OSError, RuntimeError) as exc:
            self._write_failed(exc)

    def _layout(self, attributes: Mapping[str, Any], probes: Mapping[str, tuple[int, ...]], dtype: Any) -> None:
        for key, value in attributes.items():
            self.file.attrs[key] = value if not isinstance(value, (dict, list)) else json.dumps(value)
        self.file.attrs["started"] = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
        self._time: list[float] = []
        self.time = self.file.create_dataset("time", shape=(0,), maxshape=(None,), dtype="f8", chunks=(4096,))
        self.time.attrs["unit"] = "ms"
        group = self.file.create_group("probes")
        self.series: dict[str, _Series] = {}
        for name, shape in probes.items():
            chunk_steps = max(1, min(256, (1 << 20) // max(1, int(np.prod(shape)) * np.dtype(dtype).itemsize)))
            # element paths never contain "/": a probe's name is its dataset's name
            ds = group.create_dataset(name, shape=(0,) + tuple(shape), maxshape=(None,) + tuple(shape), dtype=dtype, chunks=(chunk_steps,) + tuple(shape))
            self.series[name] = _Series(ds, np.empty((self.flush_every,) + tuple(shape), dtype=dtype))
        self._chunks = [_geometry(self.time, 8)] + [_geometry(s.dataset, np.dtype(dtype).itemsize) for s in self.series.values()]
        world = self.file.create_group("world")
        self.events = world.create_dataset("events", shape=(0,), maxshape=(None,), dtype=self.event_schema.dtype(), chunks=(256,))
        self.events.attrs.update(self.event_schema.attributes())
        self._events: list[tuple] = []
        self._event_rows = 0
        self.objects = world.create_group("objects")
        self._objects: dict[str, list[np.ndarray]] = {}
        self._object_rows: dict[str, int] = {}

    # ------------------------------------------------------------------------------------------
    def record(self, time_ms: float, values: Mapping[str, np.ndarray]) -> None:
        if self.failure is not None:
            return
        row = len(self._time)
        for name, series in self.series.items():
            series.block[row] = values[name]  # a copy, cast to the recording's dtype
        self._time.append(time_ms)
        self.steps += 1
        if len(self._time) >= self.flush_every:
            self.flush()

    def world_events(self, events: Iterable[Any]) -> None:
        if self.failure is not None:
            return
        for e in events:
            self._events.append(self.event_schema.row(e))

    def object_poses(self, poses: Mapping[str, np.ndarray]) -> None:
        if self.failure is not None:
            return
        for name, pose in poses.items():
            self._objects.setdefault(name, []).append(np.asarray(pose, dtype=np.float64).reshape(7))

    def note_non_finite(self, step: int, time_ms: float, where: str) -> None:
        """Keep the earliest step at which a non-finite value was seen (written as attributes at close)."""
        if self.first_non_finite is None or step < self.first_non_finite["step"]:
            self.first_non_finite = {"step": int(step), "time_ms": float(time_ms), "where": where}

    def _scan(self, n: int) -> None:
        """Note the first recorded step whose probe value is not finite (until one is found)."""
        if self.first_non_finite is not None:
            return
        found = [(row, name) for name, s in self.series.items() if (row := _first_non_finite_row(s.block[:n])) is not None]
        if found:
            row, name = min(found)
            time_ms = self._time[row]
            step = int(round(time_ms / self._dt_ms)) if self._dt_ms else self.rows + row + 1
            self.note_non_finite(step, time_ms, f"probe `{name}`")

    def _bytes_needed(self, n: int) -> int:
        """An upper bound of the disk space the next flush takes: new chunks, world events, metadata."""
        need = METADATA_BYTES + 4096 * len(self._chunks)
        need += sum(_new_chunk_bytes(rows, size, self.rows, n) for rows, size in self._chunks)
        if self._events:
            strings = sum(len(str(e[1])) + len(str(e[2])) + len(str(e[-1])) for e in self._events)  # kind, object, detail
            need += _new_chunk_bytes(256, 256 * event_disk_bytes(self.event_schema), self._event_rows, len(self._events)) + 2 * strings + 4096 + 48 * len(self._events)
        for name, rows in self._objects.items():
            need += _new_chunk_bytes(1024, 1024 * 7 * 8, self._object_rows.get(name, 0), len(rows)) + 4096
        return need

    def _reserve(self, used: int, need: int) -> Optional[OSError]:
        """Make sure [used, used + need) is allocated: ``AHEAD_BYTES`` at once when it is not (or just
        ``need`` if the disk has less); the error if not even that fits."""
        if used + need <= self._reserved_end:
            return None
        for size in (max(need, AHEAD_BYTES), need):
            problem = reserve(self._fd, used, size, self.path.parent)
            if problem is None:
                self._reserved_end = used + size
                return None
        return problem

    def flush(self) -> None:
        """Append what is buffered: the disk space is allocated first; no room stops the recording
        (``OutputError``, this block is not written, every earlier one is intact)."""
        if self.closed or self.failure is not None:
            return
        n = len(self._time)
        self._scan(n)
        used = self.file.id.get_filesize()
        need = self._bytes_needed(n)
        problem = self._reserve(used, need)
        if problem is not None:
            self._stop(f"{os_reason(problem)}: the recording stopped at t = {self._time[0] / 1000 if n else 0:g} s ({self.rows} steps recorded, readable; {n} step(s) after them not written)", FULL_HINT)
        before = self.rows
        try:
            self._write(n)
            self.file.flush()
        except (OSError, RuntimeError) as exc:
            self.rows = before
            self._write_failed(exc)
        self.reserved_short = max(self.reserved_short, self.file.id.get_filesize() - used - need)

    def _write(self, n: int) -> None:
        if n:
            start = self.rows
            self.time.resize((start + n,))
            self.time[start:] = np.asarray(self._time)
            for series in self.series.values():
                ds = series.dataset
                ds.resize((start + n,) + ds.shape[1:])
                ds[start:] = series.block[:n]
            self._time.clear()
        if self._events:
            start = self._event_rows
            self.events.resize((start + len(self._events),))
            self.events[start:] = np.array(self._events, dtype=self.events.dtype)
            self._event_rows += len(self._events)
            self._events.clear()
        for name, rows in self._objects.items():
            if not rows:
                continue
            if name not in self.objects:
                self.objects.create_dataset(name, shape=(0, 7), maxshape=(None, 7), dtype="f8", chunks=(1024, 7))
            ds = self.objects[name]
            start = self._object_rows.get(name, 0)
            ds.resize((start + len(rows), 7))
            ds[start:] = np.stack(rows)
            self._object_rows[name] = start + len(rows)
            rows.clear()
        self.rows += n

    def _stop(self, message: str, hint: str) -> None:
        """Stop recording: drop what is buffered, keep the first failure, raise it."""
        self._time.clear()
        self._events.clear()
        self._objects.clear()
        self.failure = OutputError(message, self.path, hint)
        raise self.failure

    def _write_failed(self, exc: BaseException) -> None:
        """A write failed inside HDF5 (the space estimate fell short, or an I/O error): HDF5 cannot close
        this file safely any more, so its objects are abandoned (the file stays as the last flush left it)."""
        self._broken = True
        _ABANDONED.append(self.file)
        for obj in (self.file, self.file.id, *(s.dataset for s in getattr(self, "series", {}).values())):
            ctypes.pythonapi.Py_IncRef(ctypes.py_object(obj))  # never freed, so never closed again
        self._stop(f"writing the recording failed: {_h5_reason(exc)} ({self.rows} steps recorded before it, readable with h5py.File(path, 'r', swmr=True); the block being written may read as zeros)", FULL_HINT)

    def _abandon_empty(self) -> bool:
        """Close a file that has nothing in it yet (True), or abandon it if even that fails."""
        try:
            self.file.close()
            return True
        except (OSError, RuntimeError):
            _ABANDONED.append(self.file)
            ctypes.pythonapi.Py_IncRef(ctypes.py_object(self.file))
            return False

    def close(self, summary: Optional[Mapping[str, Any]] = None) -> None:
        """Flush, write ``summary`` (and the first non-finite step) as attributes, close, unlock. A flush
        that fails here raises its ``OutputError`` after the file is closed; an earlier failure is not
        raised again (the caller had it), but goes into the summary."""
        if self.closed:
            return
        late: Optional[OutputError] = None
        try:
            if self.failure is None:
                try:
                    self.flush()
                except OutputError as exc:
                    late = exc
            if not self._broken:
                self._finish(summary)
        finally:
            self.closed = True
            self.lock.release()
        if late is not None:
            raise late

    def _finish(self, summary: Optional[Mapping[str, Any]]) -> None:
        """The closing attributes (if there is room for them), then close the file and trim what was
        allocated past its end."""
        attrs: dict[str, str | int] = {}
        if summary:
            done = dict(summary)
            if self.failure is not None:
                done.update(exit_code=done.get("exit_code") or 1, recorded_steps=self.rows, error=self.failure.message)
            attrs["summary"] = json.dumps(done)
        if self.first_non_finite is not None:
            attrs["first_non_finite"] = json.dumps(self.first_non_finite)
            attrs["first_non_finite_step"] = self.first_non_finite["step"]
        try:
            if attrs and reserve(self._fd, self.file.id.get_filesize(), METADATA_BYTES, self.path.parent) is None:
                for key, value in attrs.items():
                    self.file.attrs[key] = value
            self.file.close()
        except (OSError, RuntimeError) as exc:
            try:
                self._write_failed(exc)
            except OutputError:
                pass
            return
        trim_hdf5(self.path)


def architecture_attributes(architecture: Any, seeds: Sequence[int], dtype: Any, batch: int, noise: str, command: str = "") -> dict[str, Any]:
    from dfc.version import __version__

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
        "dfc_version": __version__,
        "parameters": json.dumps(architecture.parameters, default=str),
        "batch": int(batch),
        "noise": noise,
        "command": command,
    }


def read_recording(path: str | Path) -> dict[str, Any]:
    """A recording as plain arrays (for tests, plots and notebooks)."""
    with h5py.File(path, "r", swmr=True) as f:
        out: dict[str, Any] = {"time": f["time"][:], "probes": {k: f["probes"][k][:] for k in f["probes"]}, "attrs": dict(f.attrs)}
        out["events"] = f["world/events"][:] if "world/events" in f else np.zeros(0, GENERIC_EVENTS.dtype())
        out["objects"] = {k: f["world/objects"][k][:] for k in f["world/objects"]} if "world/objects" in f else {}
    return out
