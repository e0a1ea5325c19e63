"""The habituation section (Fig. ``fig:habit``): goals explored with fast and slow habituation, per object, and the
ratio R_avg = S_avg / F_avg beside the paper's."""

from __future__ import annotations

from pathlib import Path

from dfc.report import stats
from dfc.report.data import RunData, SweepData
from dfc.report.figures import habituation_bars
from dfc.report.render import Document, Figure, Heading, Para, Table

PRESETS = ("fast_habituation", "slow_habituation")
PAPER_RATIO = {"cube": 1.53, "cylinder": 2.04, "ball": 1.69}
OBJECT_ORDER = ("cube", "cylinder", "ball")


def quantity(runs: list[RunData]) -> str:
    """``goals_explored`` (goals discovered before the first exploitation) when the runs have it, else
    ``goals_discovered``."""
    done = [r for r in runs if r.status == "done"]
    return "goals_explored" if any("goals_explored" in r.metrics for r in done) or not done else "goals_discovered"


def section(doc: Document, sweeps: list[SweepData], out: Path, findings: list[str]) -> None:
    """One table and figure per sweep (a replay-world smoke test is not pooled with the Panda runs)."""
    doc.add(Heading(1, "Habituation"))
    doc.add(Para("Fast habituation is the visual memory's τ+ = 2 s, slow τ+ = 4 s. Cells: mean ± sd over the done runs, "
                 "N = runs done / runs in the spec; the ratio R_avg = S_avg / F_avg of the means."))
    for sweep in sweeps:
        _sweep_table(doc, sweep, out, findings, len(sweeps) > 1)


def _sweep_table(doc: Document, sweep: SweepData, out: Path, findings: list[str], several: bool) -> None:
    runs = sweep.runs
    metric = quantity(runs)
    objects = sorted({_object(sweep, r) for r in runs}, key=lambda o: (OBJECT_ORDER.index(o) if o in OBJECT_ORDER else 9, o))
    presets = [p for p in PRESETS if any(r.setting == p for r in runs)]
    what = ("goals discovered before the first exploitation (metric `goals_explored`; the whole run when it never exploits)"
            if metric == "goals_explored" else "goals discovered in the whole run (metric `goals_discovered`: these runs have no `goals_explored`)")
    if several:
        doc.add(Heading(2, f"`{sweep.name}`"))
    doc.add(Para(f"Sweep `{sweep.name}` ({sweep.count()} runs done). Quantity: {what}."))
    means, sds, counts, rows = {}, {}, {}, []
    for obj in objects:
        cells = []
        for preset in presets:
            group = [r for r in runs if _object(sweep, r) == obj and r.setting == preset]
            value = stats.mean_sd([r.metrics.get(metric) for r in group if r.status == "done"])
            means[(obj, preset)], sds[(obj, preset)], counts[(obj, preset)] = value.mean, value.sd, value.n
            done = sum(r.status == "done" for r in group)
            defined = "" if value.n == done else f"defined in {value.n}, "
            cells.append(f"{value.text(2)} ({defined}N = {done}/{len(group)})")
        r = stats.ratio(means.get((obj, "slow_habituation")), means.get((obj, "fast_habituation")))
        paper = PAPER_RATIO.get(obj)
        rows.append([obj, *cells, "–" if r is None else f"{r:.2f}", "–" if paper is None else f"{paper:.2f}"])
        if r is not None and paper is not None:
            verdict = "agrees" if (r > 1) == (paper > 1) and abs(r - paper) <= 0.25 * paper else ("agrees in direction" if r > 1 else "differs")
            findings.append(f"Habituation (`{sweep.name}`), {obj}: S_avg/F_avg = {r:.2f} (N = {counts[(obj, 'slow_habituation')]} slow, "
                            f"{counts[(obj, 'fast_habituation')]} fast) against the paper's {paper:.2f}: {verdict}.")
    doc.add(Table(["object", *(f"{p} ({metric})" for p in presets), "ratio S_avg/F_avg", "paper"], rows))
    file = "habituation.png" if not several else f"habituation_{sweep.name}.png"
    habituation_bars(out / file, objects, presets, means, sds, counts, metric.replace("_", " "))
    doc.add(Figure(file, f"`{sweep.name}`: mean ± sd of {metric} per object, fast vs slow habituation (the paper's Fig. `fig:habit`)."))


def _object(sweep: SweepData, run: RunData) -> str:
    if run.status == "done" or run.values.get("world.objects"):
        return run.object
    return next((r.object for r in sweep.done), run.object)
