"""Sweep metrics, computed from a run's recording (so they can be recomputed without running anything)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping, Optional

from dfc.runtime.events import recorded_schema
from dfc.sweep.spec import Metric
from dfc.units import parse_duration_ms


def compute_metrics(recording: Path, metrics: Mapping[str, Metric]) -> dict[str, Any]:
    """Each metric's value (``None`` where undefined, e.g. a threshold never crossed). Times in seconds."""
    import h5py
    import numpy as np

    out: dict[str, Any] = {}
    with h5py.File(recording, "r") as f:
        time_s = f["time"][:] / 1000.0
        events = f["world/events"][:] if "world/events" in f else np.zeros(0)
        kinds = recorded_schema(f["world/events"] if "world/events" in f else None).all_kinds
        rows = [(float(e["time_ms"]) / 1000.0, _text(e["kind"]), _text(e["object"]), _text(e["detail"])) for e in events]

        for name, m in metrics.items():
            if m.probe is not None:
                if m.probe not in f["probes"]:
                    raise KeyError(f"metric `{name}`: probe `{m.probe}` is not in the recording")
                data = f["probes"][m.probe][:]
                if not len(data):  # nothing recorded (a run shorter than `every`)
                    out[name] = None
                    continue
                values = getattr(np, m.cells)(data.reshape(len(data), -1), axis=1) if data.ndim > 1 else data
                out[name] = _probe_value(values, time_s, m)
            else:
                out.update(_world_value(name, m, _selected(m, rows), kinds))
    return out


def _selected(m: Metric, events: list[tuple[float, str, str, str]]) -> list[tuple[float, str, str, str]]:
    """The events a world metric looks at: of its ``object``, before its ``until`` (if any)."""
    end = math.inf
    if m.until == "first_exploitation":
        first = _first_exploitation(events)
        end = math.inf if first is None else first
    elif m.until is not None:
        end = parse_duration_ms(m.until) / 1000.0
    return [e for e in events if (m.object is None or e[2] == m.object) and e[0] < end]


def _first_exploitation(events: list[tuple[float, str, str, str]]) -> Optional[float]:
    return next((t for t, k, _, d in events if k == "action_start" and d.startswith("exploit")), None)


def _text(value: Any) -> str:
    return value.decode() if isinstance(value, bytes) else str(value)


def _world_value(name: str, m: Metric, events: list[tuple[float, str, str, str]], kinds: tuple[str, ...]) -> dict[str, Any]:
    """A world metric from the (time s, kind, object, detail) of the run's events; ``kinds``: the world's."""
    seen = [e[1] for e in events]
    if m.event is not None:
        return {name: seen.count(m.event)}
    if m.world == "events":
        return {f"{name}.{kind}": seen.count(kind) for kind in kinds}
    if m.world in ("goals_discovered", "actions"):
        return {name: seen.count("goal_discovered" if m.world == "goals_discovered" else "action_end")}
    if m.world == "first_discovery":
        return {name: next((t for t, k, _, _ in events if k == "goal_discovered"), None)}
    return {name: _first_exploitation(events)}


def _probe_value(values: Any, time_s: Any, m: Metric) -> Optional[float]:
    import numpy as np

    if len(values) == 0:
        return None
    threshold = m.above if m.above is not None else m.last_above
    if threshold is not None:
        hits = np.flatnonzero(values > threshold)
        return float(time_s[hits[0] if m.above is not None else hits[-1]]) if len(hits) else None
    value = float(values[-1] if m.stat == "final" else getattr(np, m.stat)(values))
    return value if math.isfinite(value) else None
