"""Reports of sweeps beside the paper: statistics, figures, Markdown and HTML (``dfc report``, docs/report.md).

    build_report([Path("experiments/results/habituation"), ...], Path("out/report"))   # report.md, report.html, PNGs
    compact(Path("out/sweeps/persistence"), Path("experiments/results/persistence"))  # what the report needs, no run.h5
    load_sweep_data(Path(...))                                                         # raw or compact, the same data

Modules: ``data`` (reading runs, the per-goal LP), ``compact`` (the compact layout), ``stats`` (mean ± sd, learning
times, Kruskal-Wallis, Mann-Whitney U), ``habituation`` / ``progress`` / ``incremental`` (the sections),
``figures`` (matplotlib), ``render`` (Markdown and HTML), ``build`` (the whole report).
"""

from dfc.report.build import build_report, kind
from dfc.report.compact import compact
from dfc.report.data import Goal, ReportInputError, RunData, SweepData, goal_lp, goals_from_events, load_sweep_data

__all__ = ["Goal", "ReportInputError", "RunData", "SweepData", "build_report", "compact", "goal_lp", "goals_from_events", "kind", "load_sweep_data"]
