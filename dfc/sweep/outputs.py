"""What a sweep's output directory holds: atomic JSON records, the state of each run, the manifest and the summary."""

from __future__ import annotations

import csv
import datetime as _dt
import io
import json
from pathlib import Path
from typing import Any, Literal, Mapping, Optional

from dfc.runtime.files import file_digest, replace_atomically
from dfc.sweep.metrics import compute_metrics
from dfc.sweep.spec import Sweep, settings_of


def write_json(path: Path, data: Mapping[str, Any]) -> dict[str, Any]:
    """Write JSON atomically: a temporary file (synced), then a rename; ``OSError`` on a full disk."""
    text = (json.dumps(data, indent=2, default=_json_default) + "\n").encode()
    replace_atomically(path, lambda stream: stream.write(text))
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
        if not same_settings(_with_old_defaults(record.get("settings")), settings):
            return "stale", record
        return ("done", record) if recording_intact(directory / "run.h5", record) else ("todo", None)
    failed = _read_json(directory / "failed.json")
    return ("failed", failed) if failed is not None and same_settings(_with_old_defaults(failed.get("settings")), settings) else ("todo", None)


def _with_old_defaults(settings: Any) -> Any:
    """A run's recorded settings; one recorded before the logistic's form was a setting (stop 17) computed it as tanh,
    a philox run recorded before the transform's version was one drew version 1's numbers."""
    if not isinstance(settings, dict):
        return settings
    settings = {"sigmoid_form": "tanh", **settings}
    if settings.get("noise") == "philox":
        settings = {"philox_version": 1, **settings}
    return settings


def recording_record(path: Path) -> dict[str, Any]:
    """What ``done.json`` keeps of a run's recording: its size and checksum."""
    return {"bytes": path.stat().st_size, "checksum": _digest(path)}


def recording_intact(path: Path, record: Mapping[str, Any]) -> bool:
    """The recording is the one ``done.json`` describes: same size and checksum (records written before
    checksums were kept: same size)."""
    files = record.get("files")
    expected = files.get("run.h5") if isinstance(files, dict) else None
    if not isinstance(expected, dict):
        return False
    try:
        if path.stat().st_size != expected.get("bytes"):
            return False
        return "checksum" not in expected or _digest(path) == expected["checksum"]
    except OSError:
        return False


_DIGESTS: dict[tuple[str, int, int, int], str] = {}
"""Checksums computed by this process, by (path, inode, size, mtime): a sweep checks each run twice."""


def _digest(path: Path) -> str:
    stat = path.stat()
    key = (str(path.resolve()), stat.st_ino, stat.st_size, stat.st_mtime_ns)
    if key not in _DIGESTS:
        _DIGESTS[key] = file_digest(path)
    return _DIGESTS[key]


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
    metrics = [c for name, m in sweep.metrics.items() for c in m.columns(name, sweep.event_kinds)]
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
                        values.update(dict.fromkeys(m.columns(name, sweep.event_kinds)))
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
    text = io.StringIO(newline="")
    writer = csv.writer(text)
    writer.writerow(columns)
    writer.writerows([[_cell(row.get(c)) for c in columns] for row in table])
    replace_atomically(out / "summary.csv", lambda stream: stream.write(text.getvalue().encode()))
    return table


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, dict)):
        return json.dumps(value)
    return str(value)
