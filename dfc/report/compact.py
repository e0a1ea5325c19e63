"""Compact results: what a report needs from a sweep, a few MB, without the ``run.h5`` recordings.

    RESULTS/compact.json            {format, version, source, runs, done}
    RESULTS/manifest.json           the sweep's, as it is
    RESULTS/summary.json            the sweep's, as it is (also summary.csv when there is one)
    RESULTS/<run>/run.json          grid values, seed, status, duration_s, metrics, message, objects, goals
    RESULTS/<run>/events.json       the world events: {columns: [time_s, kind, object, goal_angle,
                                    field_position, value, detail], rows: [...]}
    RESULTS/<run>/series.npz        float32, 1-s resolution: time_s (T,), lp (T, G) the learning progress of
                                    each goal (columns in the order of run.json's goals), goal_names (G,),
                                    explore / exploit (T,) the LC nodes where recorded

Runs not done have only ``run.json`` (their status and message). ``dfc report`` reads this directory exactly as
it reads the sweep's own output (:func:`dfc.report.data.load_sweep_data`).
"""

from __future__ import annotations

import dataclasses
import json
import shutil
from pathlib import Path
from typing import Any, Callable, Optional

import numpy as np

from dfc.report.data import COMPACT_MARKER, EVENT_FIELDS, SweepData, load_sweep_data

FORMAT = "dfc-report-compact"
VERSION = 1


def compact(source: Path, target: Path, progress: Optional[Callable[[str, int, int], None]] = None) -> SweepData:
    """Write the compact results of the sweep output ``source`` into ``target`` (created; files replaced)."""
    sweep = load_sweep_data(source, progress)
    target.mkdir(parents=True, exist_ok=True)
    for name in ("manifest.json", "summary.json", "summary.csv"):
        if (sweep.directory / name).is_file() and sweep.directory.resolve() != target.resolve():
            shutil.copyfile(sweep.directory / name, target / name)
    ids = {run.id for run in sweep.runs}
    for old in target.iterdir():  # runs of an earlier spec with other ids: not this sweep's any more
        if old.is_dir() and old.name not in ids and (old / "run.json").is_file():
            shutil.rmtree(old)
    for run in sweep.runs:
        directory = target / run.id
        directory.mkdir(exist_ok=True)
        for stale in ("events.json", "series.npz"):
            (directory / stale).unlink(missing_ok=True)
        info = {"run": run.id, "values": run.values, "seed": run.seed, "status": run.status, "duration_s": run.duration_s,
                "metrics": run.metrics, "message": run.message, "objects": run.objects,
                "goals": [dataclasses.asdict(g) for g in run.goals]}
        _write(directory / "run.json", info)
        if run.status != "done":
            continue
        rows = [[_round(e.get(k)) for k in EVENT_FIELDS] for e in run.events]
        _write(directory / "events.json", {"columns": list(EVENT_FIELDS), "rows": rows}, compact_rows=True)
        arrays = {"time_s": run.time_s.astype(np.float32), "lp": run.lp.astype(np.float32), "goal_names": np.array([g.name for g in run.goals], dtype=str)}
        arrays.update({k: v.astype(np.float32) for k, v in run.lc.items()})
        np.savez_compressed(directory / "series.npz", **arrays)
    _write(target / COMPACT_MARKER, {"format": FORMAT, "version": VERSION, "name": sweep.name, "source": str(source),
                                     "runs": len(sweep.runs), "done": len(sweep.done)})
    return sweep


def _round(value: Any) -> Any:
    """Floats to 7 significant digits (event times up to 9999.999 s stay exact to the ms)."""
    return float(f"{value:.7g}") if isinstance(value, float) else value


def _write(path: Path, data: Any, compact_rows: bool = False) -> None:
    text = json.dumps(data, separators=(",", ":")) if compact_rows else json.dumps(data, indent=1)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text + "\n")
    tmp.replace(path)
