"""``dfc inspect``: what a recording holds, in a few lines."""

from __future__ import annotations

import textwrap

from dfc.viz.run import Run
from dfc.viz.vocabulary import dims

PARAMETER_LINES = 4
LISTED_PROBES = 12


def describe_run(run: Run) -> list[str]:
    """Probes and shapes, steps, duration, dt, seeds, dtype, architecture and hash, parameters, events."""
    attrs = run.attrs
    dt = float(attrs.get("dt_ms", 0.0))
    lines = [f"recording     {run.path} ({run.path.stat().st_size / 1e6:.2f} MB)"]
    lines.append(f"architecture  {run.name}  sha256 {attrs.get('architecture_sha256', '?')}")
    if attrs.get("architecture_file"):
        lines.append(f"  from        {attrs['architecture_file']}  (dfc {attrs.get('dfc_version', '?')})")
    if run.steps:
        every = (run.time_ms[1] - run.time_ms[0]) / dt if run.steps > 1 and dt else 1.0
        lines.append(f"steps         {run.steps} recorded, {run.time_s[0]:g}–{run.time_s[-1]:g} s (dt {dt:g} ms, every {every:g} step(s))")
    else:
        lines.append(f"steps         0 recorded (dt {dt:g} ms)")
    seeds = run.seeds
    seed_text = ", ".join(str(s) for s in seeds) if len(seeds) <= 8 else f"{seeds[0]}…{seeds[-1]} ({len(seeds)} seeds)"
    lines.append(f"seed          {seed_text}   batch {run.batch}   dtype {attrs.get('dtype', '?')}   noise {attrs.get('noise', '?')}")
    parameters = run.parameters
    if parameters:
        text = ", ".join(f"{k}={v}" for k, v in sorted(parameters.items()))
        wrapped = textwrap.wrap(text, 100, break_on_hyphens=False)
        if len(wrapped) > PARAMETER_LINES:
            wrapped = wrapped[:PARAMETER_LINES - 1] + [f"… {len(parameters)} parameters in all"]
        lines.extend(("parameters    " if i == 0 else " " * 14) + line for i, line in enumerate(wrapped))
    if attrs.get("command"):
        lines.append(f"command       {attrs['command']}")
    summary = run.summary
    if summary:
        lines.append("summary       " + ", ".join(f"{k} {v:.3g}" if isinstance(v, float) else f"{k} {v}" for k, v in summary.items()))
    lines.append(f"probes        {len(run.stored)}" + ("" if len(run.stored) <= LISTED_PROBES else ", by shape per step"))
    if len(run.stored) <= LISTED_PROBES:
        width = max((len(n) for n in run.stored), default=0)
        for name, stored in sorted(run.stored.items()):
            lines.append(f"  {name:<{width}}  {str(stored):<16} {dims(run.probes[name])}")
    else:
        groups: dict[tuple[int, ...], list[str]] = {}
        for name in sorted(run.stored):
            groups.setdefault(run.probes[name], []).append(name)
        for shape, names in sorted(groups.items(), key=lambda item: (len(item[0]), item[0])):
            head = f"  {dims(shape)} ({len(names)}):"
            wrapped = textwrap.wrap(", ".join(names), 100 - len(head), break_on_hyphens=False)
            lines.extend((head if i == 0 else " " * len(head)) + " " + line for i, line in enumerate(wrapped))
    counts = run.event_counts()
    events = ", ".join(f"{k} {v}" for k, v in counts.items()) if counts else "none"
    lines.append(f"world events  {sum(counts.values())}: {events}")
    if run.objects:
        lines.append("objects       " + ", ".join(f"{k} {v}" for k, v in sorted(run.objects.items())))
    return lines
