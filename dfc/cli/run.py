"""``dfc run``: simulate an architecture headless, optionally driven by a schedule or a world."""

from __future__ import annotations

import shlex
import sys
import time
from pathlib import Path
from typing import Any, Optional

import typer

from dfc.cli.common import OverrideOption, PresetOption, guarded, print_diagnostics
from dfc.lang.diagnostics import DiagnosticError, Diagnostics


def default_probes(network: Any) -> list[str]:
    """Without --probe: every 0-D and 1-D dynamic element and every top-level port (2-D fields are big)."""
    names = []
    for node in network.nodes.values():
        if node.element is None or len(node.shape) > 1:
            continue
        if node.dynamic and node.kind != "hebbian" or (node.kind in ("input_port", "output_port") and not node.element.module):
            names.append(node.id)
    return names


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
    batch: int = typer.Option(1, "--batch", min=1, help="independent instances stepped together"),
    noise: str = typer.Option("numpy", "--noise", help="noise generator: numpy, torch or pool (docs/semantics.md)"),
    reference: bool = typer.Option(False, "--reference", help="use the reference interpreter instead of the compiled step"),
    load_state: Optional[Path] = typer.Option(None, "--load-state", help="start from a checkpoint (written by --save-state)"),
    save_state: Optional[Path] = typer.Option(None, "--save-state", help="write a checkpoint at the end"),
    world: Optional[str] = typer.Option(None, "--world", help="drive the architecture with a world, e.g. panda"),
    objects: Optional[str] = typer.Option(None, "--object", help="panda world: cube, cylinder, ball or a list such as cube,cylinder,ball"),
    world_options: Optional[list[str]] = typer.Option(None, "--world-option", help="a world option key=value (repeatable), e.g. perception=camera"),
    bindings: Optional[Path] = typer.Option(None, "--bindings", help="world bindings file (default: bindings/<world>.yaml next to the architecture)"),
    gui: bool = typer.Option(False, "--gui", help="show the world's GUI (needs a display)"),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress bar"),
) -> None:
    """Run an architecture headless: progress bar with simulated time, steps/s and real-time factor."""
    import dfc
    from dfc.graph.network import build_network
    from dfc.lang.loader import load
    from dfc.runtime.recording import Recorder, architecture_attributes
    from dfc.runtime.schedule import load_schedule
    from dfc.runtime.simulator import RunInterrupted, SimulationError, Simulator
    from dfc.units import parse_duration_ms

    if (duration is None) == (steps is None):
        print("error: give exactly one of --duration and --steps", file=sys.stderr)
        raise typer.Exit(2)
    if dtype not in (None, "float32", "float64"):
        print("error: --dtype must be float32 or float64", file=sys.stderr)
        raise typer.Exit(2)
    if objects and not world:
        print("error: --object needs --world", file=sys.stderr)
        raise typer.Exit(2)

    def prepare(diag: Diagnostics) -> tuple[Any, Any, Any, Any, int]:
        arch = load(file, overrides or [], [str(p) for p in presets or []], diag)
        if dt is not None:
            arch.dt_ms = parse_duration_ms(dt)
        net = build_network(arch, diag)
        stepper = dfc.ReferenceInterpreter(net, dtype=dtype, batch=batch, seed=seed, noise=noise) if reference else dfc.compile(net, dtype=dtype, batch=batch, seed=seed, noise=noise)
        ports = {p: (tuple(n.shape), float(n.spec.default)) for p, n in stepper.input_ports.items()}
        schedule = load_schedule(inputs, ports) if inputs else None
        total = steps if steps is not None else int(round(parse_duration_ms(duration) / arch.dt_ms))  # type: ignore[arg-type]
        return arch, net, stepper, schedule, total

    arch, net, stepper, schedule, total = guarded(prepare)
    probe_names = list(probes) if probes else (default_probes(net) if record else [])
    attached = None
    try:
        sim = Simulator(stepper, schedule=schedule, probes=probe_names, every=every)
        if world:
            from dfc.adapters.binding import attach_world

            options = dict(kv.split("=", 1) for kv in world_options or [] if "=" in kv)
            if objects:
                options["objects"] = [name.strip() for name in objects.split(",") if name.strip()]
            if gui:
                options["gui"] = "true"
            attached = attach_world(sim, world, options, bindings, arch)
        if load_state:
            sim.load_state(load_state)
    except DiagnosticError as exc:
        print_diagnostics(exc.diagnostics.sorted(), sys.stderr)
        raise typer.Exit(1) from None
    except (KeyError, ValueError) as exc:
        print(f"error: {exc.args[0] if exc.args else exc}", file=sys.stderr)
        raise typer.Exit(1) from None
    recorder = None
    if record:
        attributes = architecture_attributes(arch, stepper.noise.seeds, stepper.dtype, batch, noise, command=shlex.join(["dfc", *sys.argv[1:]]))
        recorder = Recorder(record, attributes, sim.probe_shapes(), dtype=stepper.dtype)
        sim.recorder = recorder
        if attached is not None:
            attached.recorder = recorder

    dt_ms = arch.dt_ms
    started = time.perf_counter()
    progress = _progress(total, dt_ms, attached) if not quiet and sys.stderr.isatty() else None
    code = 0
    message = ""
    try:
        if progress is not None:
            progress.start()
        sim.run(
            steps=total,
            callback=(lambda s: progress.update(s, attached)) if progress is not None else None,
            callback_every=max(1, int(round(200.0 / dt_ms))),
            before_step=attached.before_step if attached is not None else None,
            after_step=attached.after_step if attached is not None else None,
        )
    except RunInterrupted as exc:
        code = 130 if exc.signum == 2 else 143
        message = str(exc)
    except SimulationError as exc:
        code = 1
        message = f"error: {exc}"
    except Exception as exc:  # noqa: BLE001 - e.g. a world failure: end cleanly, keep the recording
        from dfc.adapters.world import WorldError

        code = 1
        message = f"error: {exc}" if isinstance(exc, WorldError) else f"internal error: {type(exc).__name__}: {exc} (a bug in dfc; please report it)"
    finally:
        if progress is not None:
            progress.stop()
        elapsed = time.perf_counter() - started
        done = sim.step_index
        if attached is not None:
            attached.close()
        if recorder is not None:
            recorder.close(summary={"steps": done, "wall_seconds": elapsed, "exit_code": code})
        if save_state and code == 0:
            sim.save_state(save_state)
    simulated = done * dt_ms / 1000.0
    rate = done / elapsed if elapsed > 0 else float("inf")
    line = f"{done} steps ({simulated:g} s simulated) in {elapsed:.2f} s: {rate:,.0f} steps/s, {simulated / elapsed if elapsed else float('inf'):,.1f}x real time"
    if attached is not None:
        line += "; " + attached.summary()
    if recorder is not None:
        line += f"; recorded {len(probe_names)} probe(s) to {record}"
    if message:
        print(message, file=sys.stderr)
    print(line, file=sys.stderr)
    raise typer.Exit(code)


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
