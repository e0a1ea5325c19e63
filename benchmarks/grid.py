"""``make bench`` section ``grid``: the paper's whole experiment grid in CPU hours, from one measured run of each spec.

Each spec of experiments/ (but the smoke test) runs its first run once, in this process, exactly as ``dfc sweep``
runs it (``run_task``: its architecture, presets, world, noise, probes and recording, into a scratch directory),
for the spec's whole duration (``--quick``: its first 60 s). The run's CPU time (this process, every thread) times
the spec's number of runs is the spec's CPU hours; the grid's hours on this machine's cores assume a worker per
core, as ``dfc sweep -j <cores>`` runs it. Runs of one spec differ (seeds, presets: some exploit sooner, and an
exploitation is dearer than a sleeping arm), so a spec's figure is one sample, not a bound.
"""

from __future__ import annotations

import os
import tempfile
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
QUICK_SECONDS = 60.0


def specs() -> list[Path]:
    """Every spec of the paper's grid (experiments/*.yaml but the smoke test)."""
    return [p for p in sorted((ROOT / "experiments").glob("*.yaml")) if p.stem != "smoke"]


def measure(path: Path, seconds: float | None = None) -> dict[str, Any]:
    """CPU and wall seconds of the spec's first run (``seconds``: only that much of it), as ``dfc sweep`` runs it."""
    from dfc.sweep.spec import load_sweep
    from dfc.sweep.task import run_task, task_for

    sweep = load_sweep(path)
    run = sweep.runs()[0]
    duration = sweep.spec.duration / 1000.0 if seconds is None else min(seconds, sweep.spec.duration / 1000.0)
    with tempfile.TemporaryDirectory(prefix="dfc-grid-") as scratch:
        task = task_for(sweep, run, Path(scratch))
        task = replace(task, job=replace(task.job, duration=f"{duration:g} s"))
        wall, cpu = time.perf_counter(), time.process_time()
        record = run_task(task)
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    if record["status"] != "done":
        raise RuntimeError(f"{path.name}: run {run.id} ended {record['status']}: {record.get('message', '')}")
    return {"spec": path.stem, "run": run.id, "runs": len(sweep.runs()), "run_s": duration, "spec_duration_s": sweep.spec.duration / 1000.0,
            "cpu_s": cpu, "wall_s": wall, "noise": sweep.spec.noise}


def estimate(measured: list[dict[str, Any]], cores: int) -> dict[str, Any]:
    """The grid from the measured runs: a spec's CPU h = its runs x its run's CPU s, scaled to the spec's duration
    when only a part of the run was measured."""
    rows = []
    for m in measured:
        per_run = m["cpu_s"] * m["spec_duration_s"] / m["run_s"]
        rows.append({**m, "cpu_s_per_run": per_run, "cpu_h": m["runs"] * per_run / 3600.0, "simulated_s": m["runs"] * m["spec_duration_s"]})
    cpu_h = sum(r["cpu_h"] for r in rows)
    return {"rows": rows, "cpu_h": cpu_h, "cores": cores, "hours_on_the_cores": cpu_h / cores, "simulated_s": sum(r["simulated_s"] for r in rows),
            "runs": sum(r["runs"] for r in rows)}


def section_grid(bench: Any, table: Any) -> None:
    seconds = QUICK_SECONDS if bench.quick else None
    measured = [measure(path, seconds) for path in specs()]
    cores = len(os.sched_getaffinity(0))
    grid = estimate(measured, cores)
    rows = [[r["spec"], r["run"], r["run_s"], r["wall_s"], r["run_s"] / r["wall_s"], r["cpu_s"], r["runs"], r["cpu_h"]] for r in grid["rows"]]
    rows.append(["the whole grid", "", "", "", "", "", grid["runs"], grid["cpu_h"]])
    for r in grid["rows"]:
        bench.record("grid", {k: r[k] for k in ("spec", "run", "runs", "run_s", "spec_duration_s", "wall_s", "cpu_s", "cpu_h", "noise")})
    bench.record("grid", {"spec": "the whole grid", "cpu_h": grid["cpu_h"], "cores": cores, "hours_on_the_cores": grid["hours_on_the_cores"],
                          "simulated_s": grid["simulated_s"], "runs": grid["runs"]})
    part = f" (each run's first {seconds:g} s, scaled to its duration)" if seconds else ""
    table(f"the paper's grid from one measured run of each spec{part}, as dfc sweep runs it (recording included): "
          f"{grid['cpu_h']:.1f} CPU h, {grid['hours_on_the_cores']:.1f} h on {cores} cores (target: <= 3 h)",
          ["spec", "measured run", "simulated s", "wall s", "x real time", "CPU s", "runs", "CPU h"], rows)
