"""``dfc run``: simulate an architecture headless, optionally driven by a schedule or a world."""

from __future__ import annotations

import shlex
import sys
import time
from pathlib import Path
from typing import Any, Optional

import typer

from dfc.cli.common import OverrideOption, PresetOption, fail, guarded, print_diagnostics, unexpected
from dfc.lang.diagnostics import DiagnosticError

MAX_BATCH = 4096
"""More instances than any machine holds for an architecture of some size; a larger --batch is refused at once."""


def run_command(
    file: Path = typer.Argument(..., help="architecture file"),
    duration: Optional[str] = typer.Option(None, "--duration", help="simulated time, e.g. 10s or 600 s"),
    steps: Optional[int] = typer.Option(None, "--steps", min=0, help="number of steps (instead of --duration)"),
    dt: Optional[str] = typer.Option(None, "--dt", help="override the architecture's Euler step, e.g. 10 ms"),
    seed: Optional[int] = typer.Option(None, "--seed", help="run seed (noise; batch instance b uses seed + b)"),
    overrides: Optional[list[str]] = OverrideOption,
    presets: Optional[list[Path]] = PresetOption,
    inputs: Optional[Path] = typer.Option(None, "--inputs", help="an input schedule (YAML or CSV) driving input ports"),
    record: Optional[Path] = typer.Option(None, "--record", help="write an HDF5 recording here"),
    probes: Optional[list[str]] = typer.Option(None, "--probe", help="element[:output] to record (repeatable; default: 0-D/1-D elements)"),
    every: int = typer.Option(1, "--every", min=1, help="record every N steps"),
    dtype: Optional[str] = typer.Option(None, "--dtype", help="float64 (default) or float32"),
    batch: int = typer.Option(1, "--batch", min=1, max=MAX_BATCH, help=f"independent instances stepped together (at most {MAX_BATCH})"),
    noise: str = typer.Option("philox", "--noise", help="noise generator: philox, numpy, torch or pool (docs/semantics.md)"),
    reference: bool = typer.Option(False, "--reference", metavar="", help="use the reference interpreter instead of the compiled step"),
    load_state: Optional[Path] = typer.Option(None, "--load-state", help="start from a checkpoint (written by --save-state)"),
    save_state: Optional[Path] = typer.Option(None, "--save-state", help="write a checkpoint at the end"),
    world: Optional[str] = typer.Option(None, "--world", help="drive the architecture with a world, e.g. panda"),
    objects: Optional[str] = typer.Option(None, "--object", help="panda world: cube, cylinder, ball or a list such as cube,cylinder,ball"),
    world_options: Optional[list[str]] = typer.Option(None, "--world-option", help="a world option key=value (repeatable), e.g. perception=camera"),
    bindings: Optional[Path] = typer.Option(None, "--bindings", help="world bindings file (default: bindings/<world>.yaml next to the architecture)"),
    gui: bool = typer.Option(False, "--gui", metavar="", help="show the world's GUI (needs a display)"),
    quiet: bool = typer.Option(False, "--quiet", "-q", metavar="", help="no progress bar"),
) -> None:
    """Run an architecture headless: progress bar with simulated time, steps/s and real-time factor."""
    from dfc.app.job import Job, execute, prepare, start

    for option, value, unit in (("--duration", duration, "s"), ("--dt", dt, "ms")):
        time_option(option, value, unit)
    if (duration is None) == (steps is None):
        print("error: give exactly one of --duration and --steps", file=sys.stderr)
        raise typer.Exit(2)
    if dtype not in (None, "float32", "float64"):
        print("error: --dtype must be float32 or float64", file=sys.stderr)
        raise typer.Exit(2)
    if objects and not world:
        print("error: --object needs --world", file=sys.stderr)
        raise typer.Exit(2)

    options: dict[str, Any] = dict(kv.split("=", 1) for kv in world_options or [] if "=" in kv)
    if objects:
        options["objects"] = [name.strip() for name in objects.split(",") if name.strip()]
    if gui:
        options["gui"] = "true"
    job = Job(
        file, duration=duration, steps=steps, overrides=overrides or [], presets=presets or [], dt=dt, seed=seed, dtype=dtype,
        batch=batch, noise=noise, reference=reference, inputs=inputs, record=record, probes=probes or [], every=every,
        world=world, world_options=options, bindings=bindings, load_state=load_state, save_state=save_state,
        command=shlex.join(["dfc", *sys.argv[1:]]),
    )
    prepared = guarded(lambda diag: prepare(job, diag))
    for probe in probes or []:
        unknown_probe(probe, prepared.network.nodes)
    try:
        session = start(job, prepared)
    except DiagnosticError as exc:
        print_diagnostics(exc.diagnostics.sorted(), sys.stderr)
        raise typer.Exit(1) from None
    except (KeyError, ValueError) as exc:
        print(f"error: {exc.args[0] if exc.args else exc}", file=sys.stderr)
        raise typer.Exit(1) from None
    except Exception as exc:  # noqa: BLE001 - the CLI never shows a traceback to a user
        raise unexpected(exc) from None

    attached = session.attached
    dt_ms = session.dt_ms
    progress = (lambda: _progress(prepared.total, dt_ms, attached)) if not quiet and sys.stderr.isatty() else None
    outcome = execute(session, prepared.total, progress)
    done, elapsed = outcome.steps, outcome.wall_seconds
    simulated = done * dt_ms / 1000.0
    rate = done / elapsed if elapsed > 0 else float("inf")
    line = f"{done} steps ({simulated:g} s simulated) in {elapsed:.2f} s: {rate:,.0f} steps/s, {simulated / elapsed if elapsed else float('inf'):,.1f}x real time"
    if attached is not None:
        line += "; " + attached.summary()
    if session.recorder is not None:
        line += f"; recorded {len(session.probes)} probe(s) to {record}"
    if outcome.message:
        print(outcome.message, file=sys.stderr)
    print(line, file=sys.stderr)
    raise typer.Exit(outcome.code)


def unknown_probe(probe: str, nodes: dict[str, Any]) -> None:
    """A user error (exit 1) if ``probe`` (``element[:output]``) names no node of the network; it lists the
    close element names (difflib), matched on whole paths and on their last part (``memory`` finds
    ``habituation.memory``)."""
    import difflib

    element = probe.partition(":")[0]
    if element in nodes:
        return
    names = [name for name, node in nodes.items() if node.element is not None]
    leaves: dict[str, list[str]] = {}
    for name in names:
        leaves.setdefault(name.rsplit(".", 1)[-1], []).append(name)
    close = difflib.get_close_matches(element, names, n=5, cutoff=0.6)
    close += [n for leaf in difflib.get_close_matches(element.rsplit(".", 1)[-1], list(leaves), n=5, cutoff=0.6) for n in leaves[leaf]]
    close = list(dict.fromkeys(close))[:5]
    if close:
        hint = "did you mean " + " or ".join(f"`{n}`" for n in close) + "?"
    else:
        shown = ", ".join(f"`{n}`" for n in names[:12]) + (f" and {len(names) - 12} more" if len(names) > 12 else "")
        hint = f"its elements are {shown}"
    raise fail(f"--probe {probe}: the architecture has no element `{element}`; {hint}")


def time_option(option: str, value: Optional[str], unit: str, code: int = 2) -> Optional[float]:
    """The time an option gives, in ms (None if not given); a user error (exit ``code``) with the fix if it
    has no unit.

    ``unit`` is what a bare number most likely meant (s for a run's duration, ms for dt), so that
    ``--duration 2`` is answered with "write `2 s` or `2000 ms`"."""
    from dfc.units import UnitError, parse_duration_ms

    if value is None:
        return None
    try:
        return parse_duration_ms(value)
    except UnitError as exc:
        try:
            number = float(value)
        except ValueError:
            raise fail(f"{option} {value}: {exc}", code) from None
        other = f"{number * 1000:g} ms" if unit == "s" else f"{number / 1000:g} s"
        raise fail(f"{option} {value}: a time needs its unit: write `{number:g} {unit}` or `{other}`", code) from None


class _progress:
    """A rich progress bar: simulated time, steps/s, real-time factor, world counters."""

    def __init__(self, total: int, dt_ms: float, attached: Any):
        from rich.console import Console
        from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

        self.dt_ms = dt_ms
        self.started = time.perf_counter()
        self.progress = Progress(
            TextColumn("[bold]{task.fields[sim]}"),
            BarColumn(),
            TextColumn("{task.fields[rate]}"),
            TextColumn("{task.fields[world]}"),
            TimeRemainingColumn(),
            console=Console(stderr=True),
            transient=False,
        )
        self.task = self.progress.add_task("run", total=total, sim="", rate="", world="")
        self.total = total

    def start(self) -> None:
        self.progress.start()

    def update(self, sim: Any, attached: Any) -> None:
        done = sim.step_index
        wall = time.perf_counter() - self.started
        t = done * self.dt_ms / 1000.0
        rate = done / wall if wall > 0 else 0.0
        world = attached.status_text() if attached is not None else ""
        self.progress.update(self.task, completed=done, sim=f"{t:8.1f}/{self.total * self.dt_ms / 1000:g} s", rate=f"{rate:7,.0f} steps/s  x{t / wall if wall else 0:5.1f} real time", world=world)

    def stop(self) -> None:
        self.progress.stop()


def register(app: typer.Typer) -> None:
    app.command("run")(run_command)
