"""The learning-progress section: the four goals' LP over time per object and setting (Figs.
``fig:progress_baseline``, ``fig:progress_inh``), their learning times, Kruskal-Wallis over the four goals and
Mann-Whitney U between consecutive goals in the layout of Table ``table:man-whitney``, the paper's values beside."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np

from dfc.report import stats
from dfc.report.data import RunData, SweepData
from dfc.report.figures import lp_panels, mean_sd_curves
from dfc.report.render import Bullets, Document, Figure, Heading, Para, Table

SETTINGS = ("baseline", "error_inhibition", "persistence")
SETTING_TITLES = {"baseline": "Baseline", "error_inhibition": "Error inhibition", "persistence": "Persistence"}
OBJECTS = ("cube", "cylinder", "ball")
FIXED_GOALS = ("up", "left", "right", "down")
PAPER_INTERVAL_S = {("cube", "baseline"): 1800, ("cube", "error_inhibition"): 2100, ("cylinder", "baseline"): 2250,
                    ("cylinder", "error_inhibition"): 2500, ("ball", "baseline"): 6000, ("ball", "error_inhibition"): 4250}
"""The paper's test intervals [0, T] (s); persistence has none in the paper: its inhibition interval is used."""
PAPER_MWU = {  # Table table:man-whitney: (setting, object) -> p of up->left, left->right, right->down
    ("baseline", "cube"): (3.15e-5, 3.85e-9, 1.18e-9), ("baseline", "cylinder"): (0.03, 1.85e-7, 5.73e-7),
    ("baseline", "ball"): (1.94e-6, 1.94e-6, 2.69e-6), ("error_inhibition", "cube"): (0.1696, 2.21e-4, 2.38e-4),
    ("error_inhibition", "cylinder"): (1.27e-3, 1.27e-3, 1.99e-3), ("error_inhibition", "ball"): (1.1e-4, 1.33e-3, 7.98e-4),
    ("persistence", "cube"): (2.83e-5, 2.83e-5, 3.21e-5), ("persistence", "cylinder"): (3.84e-6, 3.84e-6, 4.3e-6),
    ("persistence", "ball"): (1.21e-5, 2.12e-4, 3.14e-4),  # printed "03.14e-4"
}
PAPER_LEARNING_S = {("baseline", "ball", "right"): 5000, ("baseline", "ball", "down"): 3900,
                    ("error_inhibition", "ball", "right"): 3000, ("error_inhibition", "ball", "down"): 2000}
"""The learning times the paper's text gives (section "Influence of inhibition and persistence")."""
PAPER_RUNS = 20


def interval_s(obj: str, setting: str) -> Optional[float]:
    return PAPER_INTERVAL_S.get((obj, "error_inhibition" if setting == "persistence" else setting))


@dataclass
class Group:
    """The runs of one object and setting, their goals (in the compared order) and what was computed from them."""

    object: str
    setting: str
    runs: list[RunData]
    goals: list[str]
    end_s: Optional[float] = None
    clipped: bool = False
    times: dict[str, list[stats.LearningTime]] = None
    sweeps: tuple[str, ...] = ()

    @property
    def done(self) -> list[RunData]:
        return [r for r in self.runs if r.status == "done"]

    def n(self) -> str:
        return f"{len(self.done)}/{len(self.runs)}"


def goal_order(runs: list[RunData]) -> list[str]:
    """The fixed goals up, left, right, down when the runs name them; else ``goal 1`` ... ``goal 4`` (discovery order)."""
    names = {g.name for r in runs for g in r.goals}
    if set(FIXED_GOALS) <= names:
        return list(FIXED_GOALS)
    numbered = sorted((n for n in names if re.fullmatch(r"goal \d+", n)), key=lambda n: int(n.split()[1]))
    return numbered[:4]


def column(run: RunData, goal: str) -> Optional[np.ndarray]:
    index = next((i for i, g in enumerate(run.goals) if g.name == goal), None)
    return None if index is None or run.lp is None else run.lp[:, index]


def groups_of(sweeps: list[SweepData]) -> list[Group]:
    by_key: dict[tuple[str, str], list[RunData]] = {}
    names: dict[tuple[str, str], dict[str, None]] = {}
    for sweep in sweeps:
        for run in sweep.runs:
            obj = run.object if run.status == "done" else _planned_object(sweep, run)
            by_key.setdefault((obj, run.setting), []).append(run)
            names.setdefault((obj, run.setting), {})[sweep.name] = None
    order = {o: i for i, o in enumerate(OBJECTS)}
    keys = sorted(by_key, key=lambda k: (SETTINGS.index(k[1]) if k[1] in SETTINGS else 9, order.get(k[0], 9), k))
    groups = []
    for obj, setting in keys:
        group = Group(obj, setting, by_key[(obj, setting)], goal_order([r for r in by_key[(obj, setting)] if r.status == "done"]),
                      sweeps=tuple(names[(obj, setting)]))
        durations = [r.duration_s for r in group.done if r.duration_s]
        paper = interval_s(obj, setting)
        run_end = min(durations) if durations else None
        group.end_s = paper if run_end is None or (paper is not None and paper <= run_end) else run_end
        group.clipped = paper is not None and run_end is not None and run_end < paper
        group.times = {g: [stats.learning_time(r.time_s, c, group.end_s) for r in group.done if (c := column(r, g)) is not None] for g in group.goals}
        groups.append(group)
    return groups


def _planned_object(sweep: SweepData, run: RunData) -> str:
    """A run not done yet: the object of a done run of the same sweep (the objects are the spec's)."""
    if run.values.get("world.objects"):
        return run.object
    return next((r.object for r in sweep.done), run.object)


def per_run_sample(group: Group, goal: str) -> list[float]:
    """Reading A's sample: one learning time per run (a censored time enters as the interval's end; a goal whose LP
    never exceeded 0.01 is left out)."""
    return [lt.time_s for lt in group.times[goal] if lt.time_s is not None]


def time_course_sample(group: Group, goal: str) -> np.ndarray:
    """Reading B's sample: the goal's mean LP across the runs at each 1-s time of [0, end]."""
    curves = [c for r in group.done if (c := column(r, goal)) is not None]
    if not curves:
        return np.zeros(0)
    mean, _, _ = mean_sd_curves(curves)
    time_s = max((r.time_s for r in group.done), key=len)
    return mean[: len(time_s)][time_s[: len(mean)] <= (group.end_s or np.inf) + 1e-9]


def tests(group: Group, sample) -> tuple[stats.Test, list[stats.Test]]:
    samples = [sample(group, g) for g in group.goals]
    pairs = [stats.mann_whitney(samples[i], samples[i + 1]) for i in range(len(samples) - 1)]
    return stats.kruskal(samples), pairs


# ------------------------------------------------------------------------------------------------ the section
READINGS = (
    ("A", "per run", per_run_sample, "one learning time per run and goal (the last time t in [0, T] at which the goal's LP "
     "exceeded 0.01; a run still above 0.01 at T enters with T, a run whose LP never exceeded 0.01 is left out): "
     "n = runs per goal"),
    ("B", "time course", time_course_sample, "the goal's mean LP across the runs (the curve of the figure) at every "
     "1-s sample of [0, T]: n = T / 1 s values per goal"),
)


def section(doc: Document, sweeps: list[SweepData], out: Path, findings: list[str]) -> None:
    groups = groups_of(sweeps)
    if not groups:
        return
    doc.add(Heading(1, "Learning progress of the four goals"))
    names = ", ".join(f"`{s.name}` ({s.count()} runs done)" for s in sweeps)
    numbered = any(g.goals and g.goals[0].startswith("goal ") for g in groups)
    doc.add(Para(f"Sweeps: {names}. The LP of a goal is the maximum of the recorded LP MT (`learning_progress.lp_mt`) "
                 "within ±2 cells of the goal's place (goal field position, colour code), at 1-s resolution. "
                 "N = runs done / runs in the spec for that object and setting; only done runs enter any number."
                 + (" These runs do not name their goals (no fixed-goal protocol): the goals compared are the first four "
                    "discovered, `goal 1` … `goal 4` in discovery order, in the places of up, left, right, down." if numbered else "")))
    _figures(doc, groups, out)
    _learning_times(doc, groups, findings)
    _tests(doc, groups, findings)


def _figures(doc: Document, groups: list[Group], out: Path) -> None:
    for setting in dict.fromkeys(g.setting for g in groups):
        panels = []
        for group in (g for g in groups if g.setting == setting and g.done):
            goals = []
            for name in group.goals:
                curves = [c for r in group.done if (c := column(r, name)) is not None]
                mean, sd, _ = mean_sd_curves(curves)
                goals.append((name, mean, sd))
            time_s = max((r.time_s for r in group.done), key=len)
            length = min(len(time_s), *(len(m) for _, m, _ in goals)) if goals else len(time_s)
            panels.append({"object": group.object, "time_s": time_s[:length], "n": group.n(), "end_s": group.end_s,
                           "goals": [(n, m[:length], s[:length]) for n, m, s in goals]})
        if not panels:
            continue
        file = f"lp_{setting}.png"
        title = f"{SETTING_TITLES.get(setting, setting)}: learning progress, mean ± sd across runs"
        lp_panels(out / file, panels, title)
        paper = "fig:progress_baseline" if setting == "baseline" else "fig:progress_inh"
        doc.add(Figure(file, f"{title} (the paper's Fig. `{paper}`); dashed: the end T of the test interval."))


def set_times(group: Group) -> list[stats.LearningTime]:
    """Per run, the time until all its goals are learned: the largest learning time of its goals (censored if that
    one is); runs where no goal's LP exceeded 0.01 are left out."""
    out = []
    for run in group.done:
        times = [stats.learning_time(run.time_s, c, group.end_s) for g in group.goals if (c := column(run, g)) is not None]
        defined = [lt for lt in times if lt.time_s is not None]
        if defined:
            out.append(max(defined, key=lambda lt: lt.time_s))
    return out


CLAIMS = (  # the paper's comparisons of learning times between settings (section "Influence of inhibition and persistence")
    ("cube", "error_inhibition", "baseline", ">", "an increase in the learning time for the cube"),
    ("cylinder", "error_inhibition", "baseline", ">", "an increase for the cylinder (≈ 250 s)"),
    ("ball", "error_inhibition", "baseline", "<", "a shorter learning time for the ball under inhibition"),
    ("ball", "persistence", "baseline", "<", "the ball's learning time reduced by persistence compared to baseline"),
    ("ball", "persistence", "error_inhibition", ">", "but increased compared to inhibition"),
)


def _cell(lts: list[stats.LearningTime]) -> str:
    values = [lt.time_s for lt in lts if lt.time_s is not None]
    censored = sum(lt.censored for lt in lts)
    return f"{stats.mean_sd(values).text(0)} (n = {len(values)}" + (f", {censored} censored)" if censored else ")")


def _learning_times(doc: Document, groups: list[Group], findings: list[str]) -> None:
    doc.add(Heading(2, "Learning times"))
    doc.add(Para("The learning time of a goal in a run: the last time t ≤ T at which its LP exceeds 0.01 (the paper: "
                 "\"the time spent until the activation of the learning progress falls below 0.01\"). Cells: mean ± sd (s) "
                 "over the runs where the LP exceeded 0.01, the count of those runs (n) and, among them, those still above "
                 "0.01 at T (censored: their time is only a lower bound and enters as T). *All goals*: per run the largest "
                 "of its goals' learning times (the time until the set is learned)."))
    goals = max((g.goals for g in groups), key=len)
    rows = []
    for group in groups:
        cells = []
        for name in group.goals:
            paper = PAPER_LEARNING_S.get((group.setting, group.object, name))
            cells.append(_cell(group.times[name]) + (f"; paper ≈ {paper}" if paper else ""))
        cells += ["–"] * (len(goals) - len(cells))
        interval = f"[0, {group.end_s:g}]" + (" (run shorter than the paper's interval)" if group.clipped else "") if group.end_s else "–"
        rows.append([SETTING_TITLES.get(group.setting, group.setting), group.object, group.n(), interval, *cells, _cell(set_times(group)),
                     ", ".join(f"`{n}`" for n in group.sweeps)])
    doc.add(Table(["setting", "object", "N", "interval T (s)", *goals, "all goals", "sweep"], rows))
    mean = {(g.object, g.setting): (stats.mean_sd([lt.time_s for lt in set_times(g)]).mean, g.n(), sum(lt.censored for lt in set_times(g)))
            for g in groups}
    for obj, a, b, relation, text in CLAIMS:
        (ta, na, ca), (tb, nb, cb) = mean.get((obj, a), (None, "0", 0)), mean.get((obj, b), (None, "0", 0))
        if ta is None or tb is None:
            continue
        holds = ta > tb if relation == ">" else ta < tb
        note = f" ({ca + cb} of these runs censored: lower bounds)" if ca + cb else ""
        findings.append(f"Learning time of all goals, {obj}: {SETTING_TITLES[a]} {ta:.0f} s (N = {na}) against "
                        f"{SETTING_TITLES[b]} {tb:.0f} s (N = {nb}){note}; the paper reports {text}: {'agrees' if holds else 'differs'}.")
    for group in groups:
        _plateau(group, findings)
    base = {o: t for (o, s), (t, _, _) in mean.items() if s == "baseline" and t is not None}
    if "ball" in base and ({"cube", "cylinder"} & set(base)):
        others = max(t for o, t in base.items() if o in ("cube", "cylinder"))
        verdict = "agrees" if base["ball"] > others else "differs"
        findings.append(f"Baseline: the paper's ball is the hardest to learn (≈ 6000 s); here all its goals take {base['ball']:.0f} s "
                        f"on average against at most {others:.0f} s for the cube/cylinder: {verdict}.")


def _plateau(group: Group, findings: list[str]) -> None:
    """A finding when goals whose LP exceeded 0.01 are still above it at T (their LP at T: the median)."""
    at_end, never = [], []
    for run in group.done:
        inside = np.flatnonzero(run.time_s <= (group.end_s or np.inf) + 1e-9)
        for goal in group.goals:
            c = column(run, goal)
            if c is None or not len(inside):
                continue
            if (c[inside] > stats.LEARNED_BELOW).any():
                at_end.append(float(c[inside[-1]]))
            else:
                never.append(goal)
    above = [v for v in at_end if v > stats.LEARNED_BELOW]
    where = f"Learning times, {SETTING_TITLES.get(group.setting, group.setting)} {group.object} (N = {group.n()})"
    if above:
        findings.append(f"{where}: {len(above)} of the {len(at_end)} goals whose LP exceeded 0.01 are still above 0.01 at "
                        f"T = {group.end_s:g} s (median LP at T {np.median(above):.3f}), so their learning time is censored; "
                        "the paper reads its learning times within these intervals.")
    if never:
        counts = ", ".join(f"{g} in {never.count(g)}" for g in dict.fromkeys(never))
        findings.append(f"{where}: goals whose LP never exceeded 0.01 within [0, T] (no learning time): {counts} of the "
                        f"{len(group.done)} runs.")


def _tests(doc: Document, groups: list[Group], findings: list[str]) -> None:
    doc.add(Heading(2, "Kruskal–Wallis and Mann–Whitney U: what is compared"))
    n = PAPER_RUNS
    paper_values = [p for ps in PAPER_MWU.values() for p in ps]
    exact = stats.mwu_exact_p_values(n, n)
    matches = [p for p in paper_values if stats.printed_match(p, exact)]
    listed = f" ({', '.join(f'{p:g}' for p in matches)})" if matches else ""
    below = [p for p in paper_values if p < stats.mwu_min_p_normal(n, n)]
    doc.add(Para(
        f"The paper tests \"the distribution\" of each goal \"from t = [0, T]\" over {n} runs per object and setting, and "
        f"prints Mann–Whitney p-values down to {min(paper_values):.3g}. With {n} values per goal (one per run), a two-sided "
        f"Mann–Whitney U test cannot go below {stats.mwu_min_p_normal(n, n):.2g} with the normal approximation "
        f"(complete separation, continuity correction; what `scipy.stats.mannwhitneyu` uses at {n} vs {n}) nor below "
        f"{stats.mwu_min_p_exact(n, n):.2g} exactly (2 / C({2 * n}, {n})). {len(below)} of the paper's {len(paper_values)} values "
        f"are below the first bound, and {len(matches)} of {len(paper_values)}{listed} equal an exact p-value of {n} vs {n} untied values "
        "to their printed digits. So the paper's samples were not 20 untied per-run values per goal: they were larger "
        "(values along time) or heavily tied (ties shrink the variance of U). We therefore report two readings:"))
    doc.add(Bullets([f"**Reading {key} ({label})**: {text}." for key, label, _, text in READINGS]
                    + ["Kruskal–Wallis compares the four goals' samples (H with 3 degrees of freedom; the paper writes H(4)); "
                       "Mann–Whitney U compares consecutive goals (up→left, left→right, right→down), two-sided, "
                       "`scipy.stats` defaults (exact for small untied samples, else normal with tie and continuity corrections)."]))
    doc.add(Para("Reading A is the test of the learning order across runs (each run counts once) and the one we read the "
                 "results by; reading B is our guess at the paper's computation (its sample grows with T, so its p-values "
                 "can go far below the per-run bounds, as the paper's do; but they compare LP levels along time, and "
                 "successive seconds are not independent samples)."))
    rows = []
    for group in groups:
        cells = []
        for key, _, sample, _ in READINGS:
            kw, _ = tests(group, sample)
            sizes = "/".join(map(str, kw.sizes))
            if not group.done:
                cells.append("– (no run done)")
                continue
            cells.append(f"– ({kw.note}; n = {sizes})" if kw.p is None else f"H = {kw.statistic:.2f}, p = {stats.fmt_p(kw.p)} (n = {sizes})")
        rows.append([SETTING_TITLES.get(group.setting, group.setting), group.object, group.n(), *cells, "p < 0.01"])
    doc.add(Heading(2, "Kruskal–Wallis over the four goals"))
    doc.add(Table(["setting", "object", "N", "reading A (per run)", "reading B (time course)", "paper"], rows))
    for key, label, sample, _ in READINGS:
        _mwu_table(doc, groups, key, label, sample, findings)


def _mwu_table(doc: Document, groups: list[Group], key: str, label: str, sample, findings: list[str]) -> None:
    by_key = {(g.setting, g.object): g for g in groups}
    columns = [(s, o) for s in SETTINGS for o in OBJECTS]
    columns += [k for k in by_key if k not in columns]
    results = {k: tests(g, sample)[1] for k, g in by_key.items()}
    rows = []
    for i, pair in enumerate(("up → left", "left → right", "right → down")):
        row = [pair]
        for k in columns:
            ours = results.get(k, [])
            p = ours[i].p if i < len(ours) else None
            paper = PAPER_MWU.get(k, (None,) * 3)[i]
            row.append(f"{stats.fmt_p(p)} ({paper:g})" if paper is not None else stats.fmt_p(p))
        rows.append(row)
    doc.add(Heading(2, f"Mann–Whitney U, reading {key} ({label}): ours (paper)"))
    header = ["goal sequence", *(f"{SETTING_TITLES.get(s, s)} {o} (N = {by_key[(s, o)].n() if (s, o) in by_key else '0'})" for s, o in columns)]
    doc.add(Table(header, rows))
    if key != "A":
        return
    for k, ours in results.items():
        paper = PAPER_MWU.get(k)
        if paper is None:
            continue
        same = [(o.p is not None) and ((o.p < 0.05) == (p < 0.05)) for o, p in zip(ours, paper)]
        defined = sum(o.p is not None for o in ours)
        if defined:
            findings.append(f"Mann–Whitney (reading A), {SETTING_TITLES.get(k[0], k[0])} {k[1]} (N = {by_key[k].n()}): "
                            f"{sum(same)} of {defined} consecutive-goal tests have the paper's significance at 0.05.")
    for group in groups:
        kw, _ = tests(group, sample)
        if kw.p is not None:
            verdict = "agrees" if kw.p < 0.01 else "differs"
            findings.append(f"Kruskal–Wallis (reading A), {SETTING_TITLES.get(group.setting, group.setting)} {group.object} "
                            f"(N = {group.n()}): p = {stats.fmt_p(kw.p)}; the paper has p < 0.01: {verdict}.")
