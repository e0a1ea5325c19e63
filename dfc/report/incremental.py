"""The incremental loop's section (Fig. ``fig:attention``): per object its introduction, its goals' discovery times,
the LC explore/exploit nodes and the learning (LP per goal, the forward-model errors delivered)."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import numpy as np

from dfc.report.data import RunData, SweepData
from dfc.report.figures import incremental_timecourse
from dfc.report.render import Document, Figure, Heading, Para, Table


def introductions(run: RunData) -> list[tuple[Optional[float], str]]:
    """(time s, object) of each object's arrival: its ``object_introduced`` event, else 0 s for an object of the
    spec there from the start; None for an object whose arrival the world does not tell (the replay world's)."""
    arrived = [(e["time_s"], e["object"]) for e in run.events if e["kind"] == "object_introduced"]
    named = {o for _, o in arrived}
    present = [(0.0, o) for o in run.objects if o not in named]
    unknown = [(None, o) for o in dict.fromkeys(g.object for g in run.goals) if o not in named and o not in run.objects]
    return sorted(present + arrived, key=lambda a: a[0]) + unknown


def section(doc: Document, sweeps: list[SweepData], out: Path, findings: list[str]) -> None:
    runs = [r for s in sweeps for r in s.runs]
    done = [r for r in runs if r.status == "done"]
    doc.add(Heading(1, "The incremental loop"))
    doc.add(Para(f"Sweeps: {', '.join(f'`{s.name}` ({s.count()} runs done)' for s in sweeps)}. Per run and object: when it "
                 "was put on the table, the goals discovered with it and when, and the delay from its arrival to its first "
                 "goal (the paper: each newcomer is explored briefly before its goals are learned)."))
    rows = []
    for run in done:
        for when, obj in introductions(run):
            times = [g.discovered_s for g in run.goals if g.object == obj]
            delay = "no goal" if not times else "–" if when is None else f"{times[0] - when:.0f}"
            shown = ", ".join(f"{t:.0f}" for t in times[:8]) + (" …" if len(times) > 8 else "")
            rows.append([run.id, obj, "– (not told by the world)" if when is None else f"{when:.0f}", str(len(times)), shown or "–", delay])
            if when is None:
                continue
            if times:
                findings.append(f"Incremental loop, {run.id}: the {obj} (in at {when:.0f} s) gave its first goal {times[0] - when:.0f} s later.")
            else:
                findings.append(f"Incremental loop, {run.id}: the {obj} (in at {when:.0f} s) gave no goal by the end of the run.")
        exploit = next((e["time_s"] for e in run.events if e["kind"] == "action_start" and (e["detail"] or "").startswith("exploit")), None)
        rows.append([run.id, "first exploitation", "", "", "–" if exploit is None else f"{exploit:.0f}", ""])
    doc.add(Table(["run", "object", "introduced (s)", "goals", "discovery times (s)", "first goal after arrival (s)"], rows))
    doc.add(Para(f"N = {len(done)}/{len(runs)} runs done."))
    if not done:
        return
    panels = []
    for run in done[:4]:
        lp = [(g.object, run.lp[:, i]) for i, g in enumerate(run.goals)] if run.lp is not None else []
        errors = [(e["time_s"], e["object"], e["value"]) for e in run.events if e["kind"] == "error" and e["value"] is not None]
        panels.append({"id": run.id, "time_s": run.time_s if run.time_s is not None else np.zeros(0),
                       "explore": run.lc.get("explore"), "exploit": run.lc.get("exploit"), "introductions": introductions(run),
                       "discoveries": [(g.discovered_s, g.object) for g in run.goals], "lp": lp, "errors": errors})
    file = "incremental.png"
    incremental_timecourse(out / file, panels)
    doc.add(Figure(file, "Time course of the incremental loop (the paper's Fig. `fig:attention`): LC explore (green) and "
                         "exploit (grey), arrivals (dashed), discoveries (triangles), each goal's LP (lines) and the errors "
                         "delivered (dots), coloured by object."))
