"""Plots of recorded probes (matplotlib, Agg): one row per probe.

    figure = plot_probes(run, ["u", "perception", "scene"], kind="auto", at_ms=[12000])
    figure.figure.savefig("fig.png")

``auto`` draws a 0-D probe as a time course, a 1-D probe as a space–time heatmap and a 2-D (or
larger) probe as snapshots at the ``at_ms`` times (default: five evenly spaced times). World events are
marked on the time axes, one colour per kind. With a batch recording a time course has one line per
instance; heatmaps and snapshots show ``instance`` (default 0). ``plot_learning`` draws the world's
learning record: the forward-model error of every goal over time, from its ``error`` events.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Optional, Sequence

import matplotlib

matplotlib.use("Agg")

import numpy as np
from matplotlib import colors
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from dfc.lang.diagnostics import DiagnosticError
from dfc.lang.kinds import default_output
from dfc.viz.run import RecordingError, Run, events_as_rows, network_from_text
from dfc.viz.vocabulary import dims

KINDS = ("auto", "timecourse", "heatmap", "snapshot", "learning")
SNAPSHOTS = 5
WIDTH = 10.0
HEIGHTS = {"timecourse": 2.3, "heatmap": 2.6, "snapshot": 2.6}
MARGINS = {"left": 0.85, "right": 1.9, "bottom": 0.5, "top": 0.35}  # inches around each row's axes
EVENT_PALETTE = ("#1f77b4", "#7f7f7f", "#2ca02c", "#17becf", "#d62728", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#bcbd22")
"""Colours of a world's event kinds, in the order its schema lists them (the adapter's ``failure`` is black)."""
EVENT_STYLES = {"action_start": ":", "action_end": ":", "goal_perceived": "--"}


@dataclass
class RunFigure:
    """A figure and, per probe, the axes drawn for it (tests and the HTML report look at these)."""

    figure: Figure
    panels: dict[str, list[Axes]] = field(default_factory=dict)
    kinds: dict[str, str] = field(default_factory=dict)


def panel_kind(shape: tuple[int, ...], kind: str, name: str) -> str:
    """The panel drawn for a probe of ``shape`` when ``kind`` is asked for."""
    if kind not in KINDS or kind == "learning":
        raise RecordingError(f"unknown plot kind `{kind}`; choose one of {', '.join(k for k in KINDS if k != 'learning')}")
    if kind == "auto":
        return ("timecourse", "heatmap")[len(shape)] if len(shape) < 2 else "snapshot"
    if kind == "heatmap" and len(shape) != 1:
        instead = "timecourse" if not shape else "snapshot or timecourse"
        raise RecordingError(f"`{name}` is {dims(shape)}: a heatmap shows a 1-D probe over time (use {instead})")
    if kind == "snapshot" and not shape:
        raise RecordingError(f"`{name}` is 0-D: a snapshot needs a 1-D or 2-D probe (use timecourse)")
    return kind


def plot_probes(run: Run, probes: Optional[Sequence[str]] = None, kind: str = "auto", at_ms: Sequence[float] = (), instance: Optional[int] = None, width: float = WIDTH) -> RunFigure:
    """One row per probe (all probes when none are given)."""
    names = list(probes) if probes else sorted(run.probes)
    if not names:
        raise RecordingError(f"{run.path.name} holds no probes")
    for name in names:
        run.check_probe(name)
    kinds = {name: panel_kind(run.probes[name], kind, name) for name in names}
    heights = [HEIGHTS[kinds[n]] for n in names]
    figure = Figure(figsize=(width, sum(heights)))
    rows = figure.subfigures(len(names), 1, height_ratios=heights, squeeze=False)[:, 0]
    out = RunFigure(figure, kinds=kinds)
    times = snapshot_steps(run, at_ms)
    for row, name, height in zip(rows, names, heights):
        top = MARGINS["top"] + (0.25 if kinds[name] == "snapshot" else 0.0)
        row.subplots_adjust(left=MARGINS["left"] / width, right=1 - MARGINS["right"] / width, bottom=MARGINS["bottom"] / height, top=1 - top / height, wspace=0.12)
        draw = {"timecourse": _timecourse, "heatmap": _heatmap, "snapshot": _snapshot}[kinds[name]]
        out.panels[name] = draw(row, run, name, instance, times)
    return out


QUANTITIES = {
    ("field", "sigmoid"): "f(u), output",
    ("field", "activation"): "u, activation",
    ("field", "input"): "input to u",
    ("memory_trace", "activation"): "memory trace",
    ("slow_boost", "activation"): "slow boost level",
    ("iterative_boost", "activation"): "boost ramp level",
    ("hebbian", "weights"): "weight",
    ("hebbian", "to_pre"): "output to pre",
    ("hebbian", "to_post"): "output to post",
    ("input_port", "output"): "port value",
    ("output_port", "output"): "port value",
}
"""What a probe of (element kind, output) holds, as the colour bar and the value axis say it."""


def quantity(run: Run, name: str) -> str:
    """What probe ``name`` recorded: ``f(u), output`` for a field's default output (its sigmoid), ``u,
    activation`` for ``u:activation``, … (``value`` when the recorded architecture cannot be read)."""
    element, _, output = name.partition(":")
    kind = _kinds(str(run.attrs.get("architecture") or ""), run.name).get(element)
    if kind is None:
        return "value"
    default = default_output(kind)
    return QUANTITIES.get((kind, output or default), f"{output or default}")


@lru_cache(maxsize=4)
def _kinds(text: str, name: str) -> dict[str, str]:
    """Element path -> kind, of an architecture's YAML text (empty when it cannot be read)."""
    if not text.strip():
        return {}
    try:
        return {path: e.kind for path, e in network_from_text(text, name).architecture.elements.items()}
    except (DiagnosticError, ValueError, OSError):
        return {}


def _colorbar(row: Figure, image: object, axes: list[Axes], label: str) -> None:
    """A colour bar in the right margin, so that the time axes of all rows line up."""
    left = max(ax.get_position().x1 for ax in axes) + 0.012
    bottom = min(ax.get_position().y0 for ax in axes)
    top = max(ax.get_position().y1 for ax in axes)
    row.colorbar(image, cax=row.add_axes((left, bottom, 0.012, top - bottom)), label=label)


def snapshot_steps(run: Run, at_ms: Sequence[float]) -> list[int]:
    """Recorded step indices for the snapshot times (evenly spaced when none are given)."""
    if not run.steps:
        raise RecordingError(f"{run.path.name} holds no steps")
    end = float(run.time_ms[-1])
    for t in at_ms:
        if not 0 <= t <= end + float(run.attrs.get("dt_ms", 0.0)):
            raise RecordingError(f"--at {t / 1000:g} s is outside the recording (0 to {end / 1000:g} s)")
    if at_ms:
        return sorted({run.nearest_step(t) for t in at_ms})
    count = min(SNAPSHOTS, run.steps)
    return sorted({int(i) for i in np.linspace(0, run.steps - 1, count).round()})


# ----------------------------------------------------------------------------------------------
def _title(run: Run, name: str, instance: Optional[int], single: bool) -> str:
    text = f"{name}  ({dims(run.probes[name])})"
    if run.batch > 1 and single:
        text += f"  · instance {instance or 0} of {run.batch}"
    return text


def _one(run: Run, name: str, instance: Optional[int], index: object = slice(None)) -> np.ndarray:
    """Values of one instance (``instance``, or 0 for a batch)."""
    return run.values(name, instance if instance is not None else (0 if run.batch > 1 else None), index)


def _timecourse(row: Figure, run: Run, name: str, instance: Optional[int], _steps: list[int]) -> list[Axes]:
    ax = row.subplots()
    data = run.values(name, instance)
    shape = run.probes[name]
    if run.batch > 1 and instance is None:
        lines = data.reshape(data.shape[0], run.batch, -1).max(axis=2)
        seeds = run.seeds
        for b in range(run.batch):
            label = f"instance {b}" + (f" (seed {seeds[b]})" if b < len(seeds) else "")
            ax.plot(run.time_s, lines[:, b], lw=1.0, label=label if b < 10 else None)
    else:
        ax.plot(run.time_s, data.reshape(data.shape[0], -1).max(axis=1), lw=1.2, color="#1f4e79")
    ax.set_title(_title(run, name, instance, instance is not None), loc="left", fontsize=10)
    ax.set_xlabel("time (s)")
    ax.set_ylabel(quantity(run, name) if not shape else f"max over cells:\n{quantity(run, name)}", fontsize=9)
    ax.grid(alpha=0.3)
    _mark_events(ax, run, events_as_rows(run), lines=True)
    _time_limits(ax, run)
    if run.batch > 1 and instance is None or len(run.events):
        ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8, frameon=False)
    return [ax]


def _norm(values: np.ndarray) -> tuple[str, colors.Normalize]:
    low, high = float(np.nanmin(values)), float(np.nanmax(values))
    if low < 0 < high:
        return "RdBu_r", colors.TwoSlopeNorm(vcenter=0.0, vmin=low, vmax=high)
    if low == high:
        low, high = low - 0.5, high + 0.5
    return "viridis", colors.Normalize(low, high)


def _heatmap(row: Figure, run: Run, name: str, instance: Optional[int], _steps: list[int]) -> list[Axes]:
    ax = row.subplots()
    data = _one(run, name, instance)
    cmap, norm = _norm(data)
    t = run.time_s
    half = (t[1] - t[0]) / 2 if len(t) > 1 else 0.5 * run.attrs.get("dt_ms", 1.0) / 1000.0
    image = ax.imshow(data.T, aspect="auto", origin="lower", cmap=cmap, norm=norm, extent=(t[0] - half, t[-1] + half, -0.5, data.shape[1] - 0.5), interpolation="antialiased")
    _colorbar(row, image, [ax], quantity(run, name))
    ax.set_title(_title(run, name, instance, True), loc="left", fontsize=10)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("cell")
    _mark_events(ax, run, events_as_rows(run), lines=False)
    _time_limits(ax, run)
    return [ax]


def _time_limits(ax: Axes, run: Run) -> None:
    """Every time axis spans the run, from 0 to its last recorded step, so that rows line up."""
    end = float(run.time_s[-1])
    ax.set_xlim(min(0.0, float(run.time_s[0])), end if end > 0 else 1.0)


def _snapshot(row: Figure, run: Run, name: str, instance: Optional[int], steps: list[int]) -> list[Axes]:
    data = _one(run, name, instance, steps)
    shape = run.probes[name]
    if len(shape) == 1:
        ax = row.subplots()
        cmap = matplotlib.colormaps["viridis"]
        for i, (step, profile) in enumerate(zip(steps, data)):
            ax.plot(np.arange(shape[0]), profile, color=cmap(i / max(1, len(steps) - 1)), lw=1.2, label=f"t = {run.time_s[step]:g} s")
        ax.set_title(_title(run, name, instance, True), loc="left", fontsize=10)
        ax.set_xlabel("cell")
        ax.set_ylabel(quantity(run, name), fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8, frameon=False)
        return [ax]
    frames = data.reshape(data.shape[:3] + (-1,)).max(axis=3) if len(shape) > 2 else data
    cmap, norm = _norm(frames)
    aspect = "equal" if max(frames.shape[1:]) <= 3 * min(frames.shape[1:]) else "auto"
    axes = list(row.subplots(1, len(steps), squeeze=False, sharey=True)[0])
    for ax, step, frame in zip(axes, steps, frames):
        image = ax.imshow(frame.T, origin="lower", cmap=cmap, norm=norm, aspect=aspect, interpolation="nearest")
        ax.set_title(f"t = {run.time_s[step]:g} s", fontsize=9)
        ax.set_xlabel("cell (dim 0)")
    axes[0].set_ylabel("cell (dim 1)")
    _colorbar(row, image, axes, quantity(run, name) + (" (max over dims 2+)" if len(shape) > 2 else ""))
    suffix = "  · max over dims 2+" if len(shape) > 2 else ""
    row.suptitle(_title(run, name, instance, True) + suffix, x=MARGINS["left"] / row.get_figure().get_figwidth(), ha="left", fontsize=10)
    return axes


def event_colours(run: Run, rows: list[dict]) -> dict[str, str]:
    """Event kind -> colour: the recorded world's kinds in its schema's order, then any other kind the rows have."""
    kinds = [k for k in run.event_schema.kinds if k != "failure"]
    kinds += [k for k in dict.fromkeys(r["kind"] for r in rows) if k not in kinds and k != "failure"]
    colours = {k: EVENT_PALETTE[i % len(EVENT_PALETTE)] for i, k in enumerate(kinds)}
    return {**colours, "failure": "#000000"}


def _mark_events(ax: Axes, run: Run, rows: list[dict], lines: bool) -> None:
    """World events on a time axis: vertical lines (time courses) or ticks above the axes (heatmaps)."""
    colours = event_colours(run, rows)
    for kind, colour in colours.items():
        times = [r["time_ms"] / 1000.0 for r in rows if r["kind"] == kind]
        if not times:
            continue
        if lines:
            ax.vlines(times, 0, 1, transform=ax.get_xaxis_transform(), colors=colour, linestyles=EVENT_STYLES.get(kind, "-"), lw=1.0, alpha=0.8, label=kind.replace("_", " "), gid=f"events-{kind}")
        else:
            ax.plot(times, [1.0] * len(times), "v", color=colour, ms=5, transform=ax.get_xaxis_transform(), clip_on=False, label=kind.replace("_", " "), gid=f"events-{kind}")


# ----------------------------------------------------------------------------------------------
def plot_learning(run: Run, width: float = WIDTH) -> RunFigure:
    """The forward-model error of every goal over time (``error`` events), discoveries marked; below it,
    when the recording has the 0-D probes ``explore`` and ``exploit`` (the curiosity architecture's LC
    outputs), the exploration and exploitation phases, with the actions marked."""
    rows = events_as_rows(run)
    errors = [r for r in rows if r["kind"] == "error"]
    if not errors:
        raise RecordingError(f"{run.path.name} has no `error` world events: --kind learning plots a world's learning record")
    phases = [name for name in PHASE_PROBES if run.probes.get(name) == ()]
    figure = Figure(figsize=(width, 3.6 + (2.0 if phases else 0.0)), layout="constrained")
    axes = figure.subplots(2 if phases else 1, 1, sharex=True, squeeze=False, height_ratios=[3, 2] if phases else None)[:, 0]
    ax = axes[0]
    goals: dict[tuple[str, float], list[tuple[float, float]]] = {}
    angles: dict[tuple[str, float], float] = {}
    for r in errors:
        goal = (r["object"], round(r.get("field_position", math.nan), 1))
        goals.setdefault(goal, []).append((r["time_ms"] / 1000.0, r["value"]))
        angles.setdefault(goal, r.get("goal_angle", math.nan))
    for goal, points in sorted(goals.items()):
        t, v = zip(*points)
        ax.plot(t, v, marker="o", ms=3, lw=1.2, label=goal_label(*goal, angles[goal]))
    _mark_events(ax, run, [r for r in rows if r["kind"] == "goal_discovered"], lines=True)
    ax.set_title(f"{run.name}: forward-model error per goal", loc="left", fontsize=10)
    ax.set_ylabel("error")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8, frameon=False)
    panels, kinds = {"learning": [ax]}, {"learning": "learning"}
    if phases:
        below = axes[1]
        for name in phases:
            below.plot(run.time_s, run.values(name, instance=0 if run.batch > 1 else None), lw=1.2, label=name, color=PHASE_PROBES[name])
        _mark_events(below, run, [r for r in rows if r["kind"] == "action_start"], lines=True)
        below.set_title("locus coeruleus: explore / exploit", loc="left", fontsize=10)
        below.set_ylabel("output")
        below.grid(alpha=0.3)
        below.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8, frameon=False)
        panels["phase"], kinds["phase"] = [below], "timecourse"
    axes[-1].set_xlabel("time (s)")
    return RunFigure(figure, panels, kinds)


def goal_label(obj: str, position: float, angle: float = math.nan) -> str:
    """``cube, goal at field position 35 (angle -12°)``: which goal a curve is, in the words of the paper
    (the goal's position in the goal field, 0-99; its angle, when the world gave it)."""
    text = f"{obj or 'goal'}, goal at field position {position:g}"
    return text + (f" (angle {math.degrees(angle):.0f}°)" if math.isfinite(angle) else "")


PHASE_PROBES = {"explore": "tab:blue", "exploit": "tab:red"}
"""0-D probes drawn under the learning record when present (colour of each)."""


def events_timeline(run: Run, width: float = WIDTH) -> Optional[RunFigure]:
    """All world events on one time axis, one row per kind (None when there are none)."""
    rows = events_as_rows(run)
    if not rows:
        return None
    colours = event_colours(run, rows)
    kinds = [k for k in colours if any(r["kind"] == k for r in rows)]
    figure = Figure(figsize=(width, 0.5 + 0.32 * len(kinds)), layout="constrained")
    ax = figure.subplots()
    for y, kind in enumerate(kinds):
        times = [r["time_ms"] / 1000.0 for r in rows if r["kind"] == kind]
        ax.plot(times, [y] * len(times), "|", ms=12, mew=1.6, color=colours[kind])
    ax.set_yticks(range(len(kinds)), [k.replace("_", " ") for k in kinds], fontsize=8)
    ax.set_ylim(-0.6, len(kinds) - 0.4)
    end = max([r["time_ms"] / 1000.0 for r in rows] + ([float(run.time_s[-1])] if run.steps else [])) or 1.0
    ax.set_xlim(-0.01 * end, 1.01 * end)
    ax.set_xlabel("time (s)")
    ax.grid(axis="x", alpha=0.3)
    return RunFigure(figure, {"events": [ax]}, {"events": "events"})
