"""``dfc live FILE [run options]``: run an architecture and watch it in the browser while it runs.

The run options are ``dfc run``'s own (the same typer options, taken from ``dfc.cli.run.run_command``'s
signature), so a command line moves between the two; the run is ``dfc.app.job``'s ``Job``. Without
``--duration``/``--steps`` the run goes on until the page pauses it or the server is stopped (Ctrl-C).
"""

from __future__ import annotations

import inspect
import shlex
import sys
from typing import Any, Optional

import typer

from dfc.cli.common import fail, guarded
from dfc.cli.run import run_command

LIVE_OPTIONS = {
    "host": (str, typer.Option("127.0.0.1", "--host", help="address to listen on (the page has no login: keep it local)")),
    "port": (int, typer.Option(8765, "--port", min=0, max=65535, help="port to listen on; 0 picks a free one")),
    "refresh": (float, typer.Option(20.0, "--refresh", min=1.0, max=60.0, help="frames per second sent to the page")),
    "speed": (str, typer.Option("1", "--speed", help="simulated time per wall-clock time, e.g. 1 (real time), 0.5, 4, or max")),
    "paused": (bool, typer.Option(False, "--paused", help="start paused (press run in the page)")),
    "open_page": (bool, typer.Option(False, "--open", help="open the page in the default browser")),
}
SKIPPED = ("quiet",)
"""``dfc run`` options that mean nothing here."""


def live_command(**values: Any) -> None:
    """Run an architecture with a live view in the browser: fields as they evolve, parameters as sliders,
    pause/step/reset/speed, the world's counters and events, the diagram. Stop with Ctrl-C."""
    try:
        import aiohttp  # noqa: F401
    except ModuleNotFoundError:
        print("error: dfc live needs aiohttp; install it with: pip install 'dfc[live]'", file=sys.stderr)
        raise typer.Exit(2) from None
    from dfc.live.runner import LiveRun
    from dfc.live.server import LiveServer, serve
    from dfc.app.job import Job, prepare, start

    speed = _speed(values["speed"])
    job = Job(**_job_fields(values))
    prepared = guarded(lambda diag: prepare(job, diag))
    session = guarded(lambda diag: _started(start, job, prepared))
    total = prepared.total if values["steps"] is not None or values["duration"] is not None else None
    live = LiveRun(job, prepared, session, total=total, refresh_hz=values["refresh"], speed=speed, paused=values["paused"])
    server = LiveServer(live, world=values["world"] or "")

    def ready(url: str) -> None:
        print(f"dfc live: {prepared.architecture.name} at {url}  (Ctrl-C to stop)", file=sys.stderr, flush=True)
        if values["open_page"]:
            import webbrowser

            webbrowser.open(url)

    try:
        serve(server, values["host"], values["port"], ready)
    except OSError as exc:
        live.stop()
        print(f"error: cannot listen on {values['host']}:{values['port']}: {exc.strerror or exc}; give another --port (0 picks a free one)", file=sys.stderr)
        raise typer.Exit(1) from None
    status = live.status()
    print(f"dfc live: stopped at step {status['step']} (t = {status['t_ms'] / 1000:g} s)" + (f"; {live.message}" if live.message else ""), file=sys.stderr)


def _started(start: Any, job: Any, prepared: Any) -> Any:
    """``dfc.app.job.start``; a bad probe, world, bindings or checkpoint is an error, not a bug."""
    try:
        return start(job, prepared)
    except (KeyError, ValueError) as exc:
        raise fail(str(exc.args[0] if exc.args else exc)) from None


def _speed(text: str) -> Optional[float]:
    """``max`` -> None (as fast as possible); a positive number -> that many times real time."""
    if text.strip().lower() == "max":
        return None
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if not value > 0:
        print(f"error: --speed {text}: give a positive number (1 = real time) or max", file=sys.stderr)
        raise typer.Exit(2)
    return value


def _job_fields(values: dict[str, Any]) -> dict[str, Any]:
    """``Job``'s fields from ``dfc run``'s options (checked as ``dfc run`` checks them)."""
    if values["duration"] is not None and values["steps"] is not None:
        print("error: give at most one of --duration and --steps", file=sys.stderr)
        raise typer.Exit(2)
    if values["dtype"] not in (None, "float32", "float64"):
        print("error: --dtype must be float32 or float64", file=sys.stderr)
        raise typer.Exit(2)
    if values["objects"] and not values["world"]:
        print("error: --object needs --world", file=sys.stderr)
        raise typer.Exit(2)
    world_options: dict[str, Any] = {}
    for text in values["world_options"] or []:
        key, sep, value = text.partition("=")
        if sep:
            world_options[key] = value
    if values["objects"]:
        world_options["objects"] = [name.strip() for name in values["objects"].split(",") if name.strip()]
    if values["gui"]:
        world_options["gui"] = "true"
    same = ("file", "duration", "dt", "seed", "dtype", "batch", "noise", "reference", "inputs", "record", "every", "world", "bindings", "load_state", "save_state")
    fields = {name: values[name] for name in same}
    steps = values["steps"] if values["steps"] is not None else (None if values["duration"] is not None else 0)
    listed = {name: list(values[name] or []) for name in ("overrides", "presets", "probes")}
    return {**fields, **listed, "steps": steps, "world_options": world_options, "command": shlex.join(["dfc", *sys.argv[1:]])}


def _signature() -> inspect.Signature:
    run = inspect.signature(run_command, eval_str=True).parameters
    kept = [p for name, p in run.items() if name not in SKIPPED]
    live = [inspect.Parameter(name, inspect.Parameter.KEYWORD_ONLY, default=option, annotation=kind) for name, (kind, option) in LIVE_OPTIONS.items()]
    return inspect.Signature([p.replace(kind=inspect.Parameter.KEYWORD_ONLY) for p in kept] + live)


live_command.__signature__ = _signature()  # type: ignore[attr-defined]


def register(app: typer.Typer) -> None:
    app.command("live")(live_command)
