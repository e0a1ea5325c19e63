"""What a sweep's output directory holds: atomic JSON records, the state of each run, the manifest and the summary."""

from __future__ import annotations

import csv
import datetime as _dt
import json
import os
from pathlib import Path
from typing import Any, Literal, Mapping, Optional

from dfc.sweep.metrics import compute_metrics
from dfc.sweep.spec import Sweep, settings_of


def write_json(path: Path, data: Mapping[str, Any]) -> dict[str, Any]:
    """Write JSON atomically: a temporary file, then a rename."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=2, default=_json_default) + "\n")
    os.replace(tmp, path)
    return dict(data)


def _json_default(value: Any) -> Any:
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"cannot write {type(value).__name__} as JSON")


def now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")



State = Literal["done", "todo", "failed", "stale"]


def run_state(directory: Path, settings: Mapping[str, Any]) -> tuple[State, Optional[dict[str, Any]]]:
    """``done`` (complete, same settings), ``stale`` (complete, other settings), ``failed`` (its last try
    failed) or ``todo`` (never run, interrupted or damaged); with the record found, if any."""
    record = _read_json(directory / "done.json")
    if record is not None and record.get("status") == "done":
        if not same_settings(record.get("settings"), settings):
            return "stale", record
        h5 = directory / "run.h5"
        expected = record.get("files", {}).get("run.h5", {}).get("bytes")
        if h5.is_file() and h5.stat().st_size == expected:
            return "done", record
        return "todo", None
    failed = _read_json(directory / "failed.json")
    return ("failed", failed) if failed is not None and same_settings(failed.get("settings"), settings) else ("todo", None)


def same_settings(a: Any, b: Any) -> bool:
    """Equal as JSON texts: `1` and `true`, or `2` and `2.0`, are different settings (Python finds them equal)."""
    return json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)


def _read_json(path: Path) -> Optional[dict[str, Any]]:
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None




def write_manifest(sweep: Sweep, out: Path) -> None:
    runs = {run.id: {"point": run.point, "values": dict(run.values), "seed": run.seed} for run in sweep.runs()}
    write_json(out / "manifest.json", {"name": sweep.name, "spec": str(sweep.file), "axes": list(sweep.spec.grid), "seeds": sweep.spec.seeds, "runs": runs})


def summary_columns(sweep: Sweep) -> list[str]:
    metrics = [c for name, m in sweep.metrics.items() for c in m.columns(name)]
    return ["run", "status", *sweep.spec.grid, "seed", "steps", "wall_s", *metrics, "message"]


def summary_rows(sweep: Sweep, out: Path) -> list[dict[str, Any]]:
    """One row per run of the spec, from what ``out`` holds now (``pending``: not run, or interrupted)."""
    metrics = {name: m.model_dump(exclude_none=True) for name, m in sweep.metrics.items()}
    rows = []
    for run in sweep.runs():
        state, record = run_state(out / run.id, settings_of(sweep, run))
        row: dict[str, Any] = {"run": run.id, "status": state if state in ("done", "failed") else "pending", **run.values, "seed": run.seed}
        if record is not None and state in ("done", "failed"):
            row.update(steps=record.get("steps", 0), wall_s=round(float(record.get("wall_seconds", 0.0)), 3))
            values = dict(record.get("metrics", {}))
            problems = [record.get("message", "")] if record.get("message") else []
            if state == "done":  # a metric added or changed since the run: computed now from its recording
                stored = record.get("metric_specs") or {}
                for name, m in sweep.metrics.items():
                    if stored.get(name) == metrics[name]:
                        continue
                    try:
                        values.update(compute_metrics(out / run.id / "run.h5", {name: m}))
                    except (KeyError, OSError) as exc:
                        values.update(dict.fromkeys(m.columns(name)))
                        problems.append(f"metrics: {exc.args[0] if exc.args else exc} (record it: --force redoes the runs)")
            row["message"] = "; ".join(problems)
            row.update(values)
        rows.append(row)
    return rows


def write_summary(sweep: Sweep, out: Path) -> list[dict[str, Any]]:
    """``OUT/summary.csv`` and ``OUT/summary.json``: one row per run."""
    columns = summary_columns(sweep)
    rows = summary_rows(sweep, out)
    table = [{c: row.get(c) for c in columns} for row in rows]
    write_json(out / "summary.json", {"name": sweep.name, "spec": str(sweep.file), "columns": columns, "rows": table})
    tmp = out / "summary.csv.tmp"
    with tmp.open("w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(columns)
        writer.writerows([[_cell(row.get(c)) for c in columns] for row in table])
    os.replace(tmp, out / "summary.csv")
    return table


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, dict)):
        return json.dumps(value)
    return str(value)
