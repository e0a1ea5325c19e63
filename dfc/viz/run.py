"""A recording opened for viewing: metadata at once, probe values on demand.

    run = Run.open("r.h5")
    run.probes            # name -> shape per step (without the step and batch axes)
    run.values("u")       # (steps, [batch,] *shape)
    run.network()         # the recorded architecture, resolved again from its YAML text
"""

from __future__ import annotations

import json
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

import h5py
import numpy as np

from dfc.lang.diagnostics import Diagnostics, did_you_mean
from dfc.runtime.events import GENERIC_EVENTS, EventSchema, recorded_schema


class RecordingError(ValueError):
    """The file is not a readable dfc recording, or it lacks what was asked for."""


@dataclass
class Run:
    path: Path
    time_ms: np.ndarray
    attrs: dict[str, Any]
    stored: dict[str, tuple[int, ...]]  # dataset shapes, step axis included
    events: np.ndarray
    objects: dict[str, tuple[int, ...]] = field(default_factory=dict)
    event_schema: EventSchema = GENERIC_EVENTS  # the kinds and fields of the world that made the events

    @classmethod
    def open(cls, path: str | Path) -> "Run":
        path = Path(path)
        if not path.is_file():
            raise RecordingError(f"{path}: no such file")
        try:
            with h5py.File(path, "r", swmr=True) as f:
                if "time" not in f or "probes" not in f:
                    raise RecordingError(f"{path}: not a dfc recording (no /time or /probes)")
                stored = f["world/events"] if "world/events" in f else None
                events = stored[:] if stored is not None else np.zeros(0, GENERIC_EVENTS.dtype())
                objects = {k: tuple(f["world/objects"][k].shape) for k in f["world/objects"]} if "world/objects" in f else {}
                probes = {k: tuple(f["probes"][k].shape) for k in f["probes"]}
                return cls(path, f["time"][:], dict(f.attrs), probes, events, objects, recorded_schema(stored))
        except OSError as exc:
            raise RecordingError(f"{path}: not an HDF5 recording ({exc})") from None

    # ------------------------------------------------------------------------------------------
    @property
    def batch(self) -> int:
        return int(self.attrs.get("batch", 1))

    @property
    def steps(self) -> int:
        return int(self.time_ms.shape[0])

    @property
    def time_s(self) -> np.ndarray:
        return self.time_ms / 1000.0

    @property
    def seeds(self) -> list[int]:
        raw = self.attrs.get("seeds")
        return [int(s) for s in json.loads(raw)] if isinstance(raw, str) else [int(self.attrs.get("seed", 0))]

    @property
    def parameters(self) -> dict[str, Any]:
        raw = self.attrs.get("parameters")
        return json.loads(raw) if isinstance(raw, str) and raw else {}

    @property
    def summary(self) -> dict[str, Any]:
        raw = self.attrs.get("summary")
        return json.loads(raw) if isinstance(raw, str) and raw else {}

    @property
    def name(self) -> str:
        return str(self.attrs.get("architecture_name") or self.path.stem)

    @property
    def probes(self) -> dict[str, tuple[int, ...]]:
        """Probe name -> the shape of one instance at one step."""
        skip = 2 if self.batch > 1 else 1
        return {k: s[skip:] for k, s in self.stored.items()}

    def element_of(self, probe: str) -> str:
        """The element path a probe reads (``u:activation`` reads ``u``)."""
        return probe.split(":", 1)[0]

    def check_probe(self, name: str) -> None:
        if name not in self.stored:
            hint = did_you_mean(name, self.stored) or (f"probes: {', '.join(self.stored)}" if self.stored else "it has no probes")
            raise RecordingError(f"no probe `{name}` in {self.path.name} ({hint})")

    def values(self, name: str, instance: Optional[int] = None, index: Any = slice(None)) -> np.ndarray:
        """Recorded values of a probe at steps ``index``: (steps, [batch,] *shape), or one instance."""
        self.check_probe(name)
        if instance is not None and not 0 <= instance < self.batch:
            raise RecordingError(f"--instance {instance} is out of range: the recording has {self.batch} instance(s)")
        with h5py.File(self.path, "r", swmr=True) as f:
            data = np.asarray(f["probes"][name][index])
        if self.batch > 1 and instance is not None:
            data = data[:, instance] if data.ndim > 1 + len(self.probes[name]) else data[instance]
        return data

    def nearest_step(self, time_ms: float) -> int:
        if not self.steps:
            raise RecordingError(f"{self.path.name} holds no steps")
        return int(np.argmin(np.abs(self.time_ms - time_ms)))

    def event_counts(self) -> dict[str, int]:
        kinds, counts = np.unique(np.asarray([_text(k) for k in self.events["kind"]], dtype=object), return_counts=True) if len(self.events) else ([], [])
        return {str(k): int(c) for k, c in zip(kinds, counts)}

    def network(self) -> Any:
        """The recorded architecture, loaded again from the YAML text stored in the recording."""
        text = self.attrs.get("architecture")
        if not isinstance(text, str) or not text.strip():
            raise RecordingError(f"{self.path.name} does not store its architecture")
        return network_from_text(text, self.name)


def network_from_text(text: str, name: str = "architecture") -> Any:
    """Resolve an architecture given as YAML text (the core loads files, so it goes through a temporary one)."""
    from dfc.graph.network import build_network
    from dfc.lang.loader import load

    with tempfile.TemporaryDirectory(prefix="dfc-viz-") as folder:
        file = Path(folder) / f"{name}.yaml"
        file.write_text(text, encoding="utf-8")
        diag = Diagnostics()
        return build_network(load(file, diagnostics=diag), diag)


def _text(value: Any) -> str:
    return value.decode("utf-8") if isinstance(value, bytes) else str(value)


def events_as_rows(run: Run) -> list[dict[str, Any]]:
    """World events as plain dicts, one key per column the recording has (strings decoded, NaN kept)."""
    names = run.events.dtype.names or ()
    texts = {"kind", "object", "detail"}
    return [{name: _text(event[name]) if name in texts else float(event[name]) for name in names} for event in run.events]
