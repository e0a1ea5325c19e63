"""The report's figures (matplotlib, Agg), one PNG each, in the style of the paper's figures."""

from __future__ import annotations

from pathlib import Path
from typing import Optional, Sequence

import numpy as np

GOAL_COLOURS = {"up": "tab:blue", "left": "tab:orange", "right": "tab:green", "down": "tab:red"}
OBJECT_COLOURS = {"cube": "tab:blue", "cylinder": "goldenrod", "ball": "tab:red"}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def goal_colour(name: str, i: int) -> str:
    return GOAL_COLOURS.get(name, f"C{i % 10}")


def habituation_bars(path: Path, objects: Sequence[str], presets: Sequence[str], means: dict, sds: dict, counts: dict, ylabel: str) -> None:
    """Grouped bars: per object, the mean (+- sd) of each preset (Fig. ``fig:habit``)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 3.6))
    width = 0.8 / max(1, len(presets))
    x = np.arange(len(objects))
    for i, preset in enumerate(presets):
        m = [means.get((o, preset)) or 0.0 for o in objects]
        s = [sds.get((o, preset)) or 0.0 for o in objects]
        bars = ax.bar(x + (i - (len(presets) - 1) / 2) * width, m, width, yerr=s, capsize=3, label=preset)
        for bar, o in zip(bars, objects):
            ax.annotate(f"N={counts.get((o, preset), 0)}", (bar.get_x() + bar.get_width() / 2, 0), xytext=(0, 2),
                        textcoords="offset points", ha="center", fontsize=7, color="white")
    ax.set_xticks(x, objects)
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def lp_panels(path: Path, panels: Sequence[dict], title: str) -> None:
    """One panel per object: the mean +- sd (across runs) of each goal's LP over time; the test interval's end as a
    dashed line. ``panels``: {object, time_s (T,), goals: [(name, mean (T,), sd (T,))], end_s, n}."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, max(1, len(panels)), figsize=(4.2 * max(1, len(panels)), 3.2), squeeze=False)
    for ax, panel in zip(axes[0], panels):
        t = panel["time_s"]
        for i, (name, mean, sd) in enumerate(panel["goals"]):
            colour = goal_colour(name, i)
            ax.plot(t, mean, color=colour, lw=1.2, label=name)
            ax.fill_between(t, mean - sd, mean + sd, color=colour, alpha=0.2, lw=0)
        if panel.get("end_s") is not None:
            ax.axvline(panel["end_s"], color="0.4", ls="--", lw=0.8)
        ax.set_title(f"{panel['object']} (N = {panel['n']})", fontsize=10)
        ax.set_xlabel("time (s)")
        ax.set_ylabel("learning progress")
        ax.legend(fontsize=7, loc="upper right")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def incremental_timecourse(path: Path, runs: Sequence[dict]) -> None:
    """Per run (rows): the LC explore and exploit nodes, the objects' introductions (vertical lines), the goals'
    discoveries (triangles), each goal's LP and the forward-model errors delivered (dots), coloured by object
    (Fig. ``fig:attention``). ``runs``: {id, time_s, explore, exploit, introductions: [(t, obj)],
    discoveries: [(t, obj)], lp: [(obj, (T,))], errors: [(t, obj, value)]}."""
    plt = _pyplot()
    fig, axes = plt.subplots(len(runs), 1, figsize=(9, 2.8 * len(runs)), squeeze=False)
    for ax, run in zip(axes[:, 0], runs):
        t = run["time_s"]
        for name, style in (("explore", "tab:green"), ("exploit", "0.3")):
            if run.get(name) is not None:
                ax.plot(t, run[name], color=style, lw=1.0, label=f"LC {name}")
        for when, obj in (i for i in run["introductions"] if i[0] is not None):
            ax.axvline(when, color=OBJECT_COLOURS.get(obj, "k"), ls="--", lw=1.0)
            ax.annotate(f"{obj} in", (when, 1.02), fontsize=7, color=OBJECT_COLOURS.get(obj, "k"))
        for when, obj in run["discoveries"]:
            ax.plot([when], [-0.06], marker="^", color=OBJECT_COLOURS.get(obj, "k"), ms=5, ls="none")
        ax.set_ylim(-0.12, 1.12)
        ax.set_ylabel("LC node")
        right = ax.twinx()
        for obj, lp in run["lp"]:
            right.plot(t, lp, color=OBJECT_COLOURS.get(obj, "k"), lw=0.7, alpha=0.8)
        errors = run["errors"]
        if errors:
            right.scatter([e[0] for e in errors], [e[2] for e in errors], s=4, c=[OBJECT_COLOURS.get(e[1], "k") for e in errors], alpha=0.5)
        right.set_ylabel("LP (lines), error (dots)")
        ax.set_title(f"{run['id']}", fontsize=9)
        ax.legend(fontsize=7, loc="center right")
    axes[-1, 0].set_xlabel("time (s)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def mean_sd_curves(curves: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray, Optional[int]]:
    """Mean and sample sd (ddof 1; 0 where one run covers the time) across runs of curves of possibly different
    lengths (each time over the runs that reach it)."""
    length = max((len(c) for c in curves), default=0)
    if not length:
        return np.zeros(0), np.zeros(0), None
    stack = np.full((len(curves), length), np.nan)
    for i, c in enumerate(curves):
        stack[i, : len(c)] = c
    count = np.sum(~np.isnan(stack), axis=0)
    mean = np.nanmean(stack, axis=0)
    squares = np.nansum((stack - mean) ** 2, axis=0)
    return mean, np.sqrt(np.where(count > 1, squares / np.maximum(count - 1, 1), 0.0)), length


def goal_histogram(path: Path, positions: dict[str, list[float]], marks: dict[str, float]) -> None:
    """Histogram of the discovered goals' field positions (0..100, 5-unit bins) per object; ``marks``: name ->
    position drawn as dotted lines (the fixed goals)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 3.2))
    bins = np.arange(0, 105, 5)
    for obj, values in positions.items():
        ax.hist(values, bins=bins, alpha=0.6, color=OBJECT_COLOURS.get(obj), label=f"{obj} ({len(values)} goals)")
    for name, x in marks.items():
        ax.axvline(x, color="0.3", ls=":", lw=0.8)
        ax.annotate(name, (x, 1), xycoords=("data", "axes fraction"), xytext=(2, -10), textcoords="offset points", fontsize=7)
    ax.set_xlabel("goal field position (0..100; the goal angle)")
    ax.set_ylabel("goals discovered")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
