"""Parameter and seed sweeps: one spec file, many ``dfc run``s, locally or on Dask, resumable.

    sweep = load_sweep("experiments/smoke.yaml")          # DiagnosticError (file:line) for a bad spec
    result = run_sweep(sweep, Path("out/sweeps/smoke"), workers=2)
    result.failed, result.rows                              # also OUT/summary.csv, OUT/summary.json

A run is one point of the grid (the cartesian product of the ``grid`` axes, first axis slowest) with one
seed; its id is ``p<point>-seed<seed>`` (``p000-seed1``), and ``OUT/manifest.json`` maps ids to values.
Each run writes ``OUT/<id>/run.h5`` (the layout of ``dfc run --record``) and, last and atomically,
``OUT/<id>/done.json`` (or ``failed.json``). A run counts as complete when its ``done.json`` reads, was
written for the same settings and its ``run.h5`` has the size recorded there; everything else is run
(again). ``docs/sweep.md`` describes the spec, the outputs and the metrics.
"""

from dfc.sweep.metrics import compute_metrics
from dfc.sweep.outputs import run_state, summary_rows, write_summary
from dfc.sweep.runner import StaleRuns, SweepResult, plan, run_sweep
from dfc.sweep.spec import Metric, Run, Sweep, SweepSpec, load_sweep, settings_of
from dfc.sweep.task import Task, run_task, task_for

__all__ = [
    "Metric", "Run", "StaleRuns", "Sweep", "SweepResult", "SweepSpec", "Task", "compute_metrics", "load_sweep",
    "plan", "run_state", "run_sweep", "run_task", "settings_of", "summary_rows", "task_for", "write_summary",
]
