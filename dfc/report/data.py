"""What a report reads: a sweep's runs (raw ``out/sweeps/<name>/`` or compact ``experiments/results/<name>/``).

Both layouts give the same :class:`SweepData`: the manifest, the summary, and per run its status, grid values,
seed, metrics, world events, goals and 1-s series (the learning progress of each goal, the LC explore/exploit
nodes). A raw directory is read from each run's ``done.json`` / ``failed.json`` and ``run.h5``; a compact one
from ``run.json``, ``events.json`` and ``series.npz`` (written by :mod:`dfc.report.compact`).

The learning progress of goal g at time t (:func:`goal_lp`) is the maximum of the recorded LP MT field
(``learning_progress.lp_mt``, 100 x 100, rows = goal field position, columns = colour code, the axes on which
the worlds put a goal's bump) over the window of +-2 cells around (round(field_position), round(colour_code))
of the goal's ``goal_discovered`` event:

    LP_g(t) = max_{|i - r_g| <= 2, |j - c_g| <= 2} lp_mt(t)[i, j]
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Optional

import numpy as np

from dfc.sweep.outputs import _read_json  # a JSON object, or None if unreadable
from dfc.units import parse_duration_ms

LP_PROBE = "learning_progress.lp_mt"
LC_PROBES = {"explore": ("locus_coeruleus.explore_node", "explore"), "exploit": ("locus_coeruleus.exploit_node", "exploit")}
"""Series name -> the probes that give it, first found wins (the LC node, or the architecture's output port)."""
WINDOW = 2
"""Half width (cells) of the window around a goal's bump where its LP is read."""
EVENT_FIELDS = ("time_s", "kind", "object", "goal_angle", "field_position", "value", "detail")
"""The columns of a compact ``events.json``: the Panda world's goal fields (``sim.events``) between the common ones;
a recording of another world leaves them None."""
COMPACT_MARKER = "compact.json"


class ReportInputError(ValueError):
    """A directory that is neither a sweep's output nor compact results (the message says which and how to fix it)."""


@dataclass
class Goal:
    """A goal as the world discovered it: its name (``up`` ... or ``goal 3``), object and place in the fields."""

    name: str
    object: str
    field_position: float
    colour_code: Optional[float]
    discovered_s: float


@dataclass
class RunData:
    """One run of a sweep, whatever its state (``done``, ``failed``, ``pending``)."""

    id: str
    values: dict[str, Any]
    seed: int
    status: str
    duration_s: Optional[float] = None
    metrics: dict[str, Any] = field(default_factory=dict)
    message: str = ""
    objects: list[str] = field(default_factory=list)
    events: list[dict[str, Any]] = field(default_factory=list)
    goals: list[Goal] = field(default_factory=list)
    time_s: Optional[np.ndarray] = None
    """(T,) seconds of simulated time, 1-s resolution."""
    lp: Optional[np.ndarray] = None
    """(T, G) the learning progress of each goal (columns in the order of ``goals``)."""
    lc: dict[str, np.ndarray] = field(default_factory=dict)
    """``explore`` / ``exploit``: (T,) the LC nodes, where recorded."""

    @property
    def setting(self) -> str:
        """The run's preset (the grid's ``preset`` value; a list of presets joined with ``+``)."""
        value = self.values.get("preset", "")
        return "+".join(value) if isinstance(value, list) else str(value)

    @property
    def object(self) -> str:
        """The grid's ``world.objects``, else the spec's ``objects``, else the object of the first goal."""
        value = self.values.get("world.objects")
        if value:
            return str(value[0] if isinstance(value, list) else value).split(",")[0].strip()
        if self.objects:
            return self.objects[0]
        return self.goals[0].object if self.goals else "unknown"


@dataclass
class SweepData:
    """A sweep's runs as a report reads them; ``layout`` is ``raw`` or ``compact``."""

    name: str
    directory: Path
    layout: str
    manifest: dict[str, Any]
    summary: dict[str, Any]
    runs: list[RunData]

    @property
    def done(self) -> list[RunData]:
        return [r for r in self.runs if r.status == "done"]

    def count(self, runs: Optional[list[RunData]] = None) -> str:
        """``N = done/total`` of ``runs`` (default: the whole sweep)."""
        runs = self.runs if runs is None else runs
        return f"{sum(r.status == 'done' for r in runs)}/{len(runs)}"


# ------------------------------------------------------------------------------------------ goals and events
def goals_from_events(events: list[dict[str, Any]]) -> list[Goal]:
    """The ``goal_discovered`` events in order. Name: ``goal <name>`` of the detail (fixed-goal protocol), else
    ``goal k`` in discovery order; colour code: ``colour X`` of the detail (replay world), else the object's."""
    goals = []
    for event in (e for e in events if e["kind"] == "goal_discovered"):
        detail = event.get("detail") or ""
        named = re.search(r"\bgoal ([A-Za-z_]\w*)", detail)
        colour = re.search(r"\bcolour ([-+0-9.eE]+)", detail)
        code = float(colour.group(1)) if colour else object_colour(event.get("object") or "")
        obj = event.get("object") or colour_object(code)
        goals.append(Goal(named.group(1) if named else f"goal {len(goals) + 1}", obj, _num(event.get("field_position")), code, float(event["time_s"])))
    return goals


def object_colour(name: str) -> Optional[float]:
    """The colour code of one of the paper's objects (``sim/config.py``), or None."""
    from sim.config import PAPER_OBJECTS

    return next((o.colour_code for o in PAPER_OBJECTS if o.name == name), None)


def colour_object(code: Optional[float]) -> str:
    """The paper's object of a colour code (within 5 units), or ``colour X``."""
    from sim.config import PAPER_OBJECTS

    if code is None:
        return "unknown"
    return next((o.name for o in PAPER_OBJECTS if abs(o.colour_code - code) <= 5), f"colour {code:g}")


def _num(value: Any) -> float:
    return math.nan if value is None else float(value)


def goal_lp(lp_field: Any, goal: Goal) -> np.ndarray:
    """(T,) the LP of ``goal``: max of the LP MT (an h5py dataset or array (T, [batch,] 100, 100)) over +-2 cells
    around (round(field_position), round(colour_code)); zeros when the goal has no place in the field."""
    steps = lp_field.shape[0]
    if goal.colour_code is None or not math.isfinite(goal.field_position):
        return np.zeros(steps, np.float32)
    rows, cols = lp_field.shape[-2:]
    r, c = int(round(goal.field_position)), int(round(goal.colour_code))
    r0, r1, c0, c1 = max(0, r - WINDOW), min(rows, r + WINDOW + 1), max(0, c - WINDOW), min(cols, c + WINDOW + 1)
    if r0 >= r1 or c0 >= c1:
        return np.zeros(steps, np.float32)
    window = lp_field[:, 0, r0:r1, c0:c1] if len(lp_field.shape) == 4 else lp_field[:, r0:r1, c0:c1]
    return np.asarray(window, dtype=np.float32).reshape(steps, -1).max(axis=1)


def goals_lp(lp_field: Any, goals: list[Goal], block: int = 256) -> np.ndarray:
    """(T, G) :func:`goal_lp` of every goal, reading the field ``block`` steps at a time (each step once)."""
    steps = lp_field.shape[0]
    out = np.zeros((steps, len(goals)), np.float32)
    for start in range(0, steps, block):
        chunk = np.asarray(lp_field[start : start + block])
        for j, goal in enumerate(goals):
            out[start : start + len(chunk), j] = goal_lp(chunk, goal)
    return out


def per_second(time_s: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Series at 1-s resolution: a recording every 1 s or slower is kept as it is; a faster one is reduced to the
    maximum over each second (bin k holds the samples with k - 1 < t <= k, at time k)."""
    time_s = np.asarray(time_s, dtype=np.float64)
    if len(time_s) < 2 or np.min(np.diff(time_s)) >= 1.0 - 1e-9:
        return time_s.astype(np.float32), np.asarray(values, dtype=np.float32)
    bins = np.ceil(time_s - 1e-9).astype(int)
    keys, first = np.unique(bins, return_index=True)
    reduced = np.maximum.reduceat(np.asarray(values, dtype=np.float32), first, axis=0)
    return keys.astype(np.float32), reduced


# ------------------------------------------------------------------------------------------------- reading
def load_sweep_data(directory: Path, progress: Optional[Callable[[str, int, int], None]] = None) -> SweepData:
    """A raw sweep output or a compact results directory; ``progress(run id, i, n)`` after each run read."""
    directory = Path(directory)
    if (directory / COMPACT_MARKER).is_file():
        layout = "compact"
    elif (directory / "manifest.json").is_file():
        layout = "raw"
    else:
        raise ReportInputError(f"{directory}: error: neither a sweep's output (no manifest.json) nor compact results (no {COMPACT_MARKER})\n"
                               "    hint: give a directory `dfc sweep` wrote (out/sweeps/<name>) or one `dfc report --compact` wrote")
    manifest = _read_json(directory / "manifest.json")
    if manifest is None or not isinstance(manifest.get("runs"), dict):
        raise ReportInputError(f"{directory / 'manifest.json'}: error: cannot be read as a sweep manifest\n    hint: run the sweep again (it rewrites it)")
    summary = _read_json(directory / "summary.json") or {"columns": [], "rows": []}
    rows = {row.get("run"): row for row in summary.get("rows", [])}
    runs = []
    for i, (run_id, entry) in enumerate(manifest["runs"].items()):
        read = _compact_run if layout == "compact" else _raw_run
        runs.append(read(directory / run_id, run_id, entry, rows.get(run_id, {})))
        if progress is not None:
            progress(run_id, i + 1, len(manifest["runs"]))
    objects = next((r.objects for r in runs if r.objects), None) or _spec_objects(manifest)
    for run in runs:  # runs not run yet: the spec's objects (the same for every run; a grid axis overrides them)
        run.objects = run.objects or list(objects)
    return SweepData(str(manifest.get("name") or directory.name), directory, layout, manifest, summary, runs)


def _spec_objects(manifest: dict[str, Any]) -> list[str]:
    """The ``objects`` of the spec the manifest names, if that file can be read from here; else none."""
    import yaml

    try:
        spec = yaml.safe_load(Path(str(manifest.get("spec", ""))).read_text())
    except (OSError, ValueError, yaml.YAMLError):
        return []
    objects = spec.get("objects") if isinstance(spec, dict) else None
    if isinstance(objects, str):
        objects = [o.strip() for o in objects.split(",") if o.strip()]
    return [str(o) for o in objects] if isinstance(objects, list) else []


def _metrics_of(row: dict[str, Any], columns: list[str]) -> dict[str, Any]:
    fixed = {"run", "status", "seed", "steps", "wall_s", "message"}
    return {k: v for k, v in row.items() if k not in fixed and k not in columns}


def _raw_run(directory: Path, run_id: str, entry: dict[str, Any], row: dict[str, Any]) -> RunData:
    run = RunData(run_id, dict(entry.get("values", {})), int(entry.get("seed", 0)), "pending")
    done, failed = _read_json(directory / "done.json"), _read_json(directory / "failed.json")
    record = done if done is not None and done.get("status") == "done" else failed
    if record is None:
        return run
    run.status = "done" if record is done else "failed"
    run.message = str(record.get("message") or "")
    settings = record.get("settings") or {}
    run.objects = list(settings.get("objects") or [])
    run.duration_s = _duration_s(settings, record)
    if run.status != "done":
        return run
    run.metrics = dict(record.get("metrics") or {})
    if row.get("status") == "done":  # the summary's metrics may have been recomputed since the run
        run.metrics.update(_metrics_of(row, list(run.values)))
    try:
        _read_recording(run, directory / "run.h5")
    except (OSError, KeyError, ValueError) as exc:
        run.status, run.message = "failed", f"{directory / 'run.h5'}: cannot be read ({exc})"
    return run


def _duration_s(settings: dict[str, Any], record: dict[str, Any]) -> Optional[float]:
    try:
        return parse_duration_ms(str(settings["duration"])) / 1000.0
    except (KeyError, ValueError):
        simulated = record.get("simulated_seconds")
        return float(simulated) if simulated else None


def _read_recording(run: RunData, path: Path) -> None:
    import h5py

    with h5py.File(path, "r") as f:
        raw_time = f["time"][:] / 1000.0
        rows = f["world/events"][:] if "world/events" in f else []
        run.events = [_event(e) for e in rows]
        run.goals = goals_from_events(run.events)
        probes = f["probes"]
        if LP_PROBE in probes:
            lp = goals_lp(probes[LP_PROBE], run.goals)
        else:
            lp = np.zeros((len(raw_time), len(run.goals)), np.float32)
        run.time_s, run.lp = per_second(raw_time, lp)
        for name, candidates in LC_PROBES.items():
            probe = next((p for p in candidates if p in probes), None)
            if probe is not None:
                run.lc[name] = per_second(raw_time, np.asarray(probes[probe][:], np.float32).reshape(len(raw_time), -1)[:, 0])[1]


def _event(row: Any) -> dict[str, Any]:
    def text(value: Any) -> str:
        return value.decode() if isinstance(value, bytes) else str(value)

    def number(value: Any) -> Optional[float]:
        value = float(value)
        return value if math.isfinite(value) else None

    names = row.dtype.names  # the world's own fields, as the recording stored them; a field it lacks is None
    return {"time_s": float(row["time_ms"]) / 1000.0, "kind": text(row["kind"]), "object": text(row["object"]),
            **{name: number(row[name]) if name in names else None for name in EVENT_FIELDS[3:-2]},
            "value": number(row["value"]), "detail": text(row["detail"])}


def _compact_run(directory: Path, run_id: str, entry: dict[str, Any], row: dict[str, Any]) -> RunData:
    info = _read_json(directory / "run.json")
    run = RunData(run_id, dict(entry.get("values", {})), int(entry.get("seed", 0)), "pending")
    if info is None:
        return run
    run.status, run.message = str(info.get("status", "pending")), str(info.get("message") or "")
    run.duration_s, run.metrics, run.objects = info.get("duration_s"), dict(info.get("metrics") or {}), list(info.get("objects") or [])
    if run.status != "done":
        return run
    events = _read_json(directory / "events.json") or {"columns": list(EVENT_FIELDS), "rows": []}
    run.events = [dict(zip(events["columns"], r)) for r in events["rows"]]
    run.goals = [Goal(**g) for g in info.get("goals", [])]
    try:
        with np.load(directory / "series.npz") as series:
            run.time_s, run.lp = series["time_s"], series["lp"].reshape(len(series["time_s"]), len(run.goals))
            run.lc = {k: series[k] for k in LC_PROBES if k in series.files}
    except (OSError, KeyError, ValueError) as exc:
        run.status, run.message = "failed", f"{directory / 'series.npz'}: cannot be read ({exc})"
    return run
