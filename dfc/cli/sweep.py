"""``dfc sweep``: run a grid of parameters x seeds from a spec file, locally or on Dask; re-running resumes."""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Any, Optional

import typer

from dfc.cli.common import fail, guarded


def sweep_command(
    spec: Path = typer.Argument(..., help="a sweep spec (YAML, docs/sweep.md)"),
    workers: int = typer.Option(0, "--workers", "-j", min=0, help="runs at the same time (default: the number of CPUs); 1 runs them in this process"),
    dask: Optional[str] = typer.Option(None, "--dask", help="run on Dask: `local` (a LocalCluster of --workers processes) or a scheduler address tcp://host:port"),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="output directory (default: out/sweeps/<name>)"),
    dry_run: bool = typer.Option(False, "--dry-run", metavar="", help="list the runs and their state; run nothing"),
    force: bool = typer.Option(False, "--force", metavar="", help="redo every run, even the completed ones"),
    only: Optional[list[str]] = typer.Option(None, "--only", help="run only the runs whose id matches (glob, repeatable), e.g. 'p000-*'"),
    quiet: bool = typer.Option(False, "--quiet", "-q", metavar="", help="no progress"),
) -> None:
    """Run every point of a sweep's grid with every seed; completed runs are skipped, interrupted ones redone."""
    from dfc.sweep import StaleRuns, load_sweep, plan, run_sweep
    from dfc.sweep.runner import DaskUnavailable

    sweep = guarded(lambda diag: load_sweep(spec))
    directory = out if out is not None else Path("out") / "sweeps" / sweep.name
    if dry_run:
        _print_plan(sweep, plan(sweep, directory, force, only or []), directory)
        raise typer.Exit(0)
    if dask and dask != "local" and "://" not in dask:
        raise fail(f"--dask takes `local` or a scheduler address such as tcp://host:8786, not `{dask}`", 2)
    progress = _Progress(quiet)
    try:
        result = run_sweep(sweep, directory, workers or os.cpu_count() or 1, dask, force, only or [], report=progress.report, started=progress.start)
    except (StaleRuns, DaskUnavailable) as exc:
        raise fail(str(exc)) from None
    except OSError as exc:
        raise fail(f"cannot write the sweep's outputs in {directory}: {exc}") from None
    finally:
        progress.stop()
    for row in result.failed:
        print(f"{row['run']} failed:\n{_indent(row['message'])}", file=sys.stderr)
    for row in result.rows:
        if row["status"] == "done" and row.get("message"):  # e.g. a new metric whose probe the run did not record
            print(f"{row['run']}: {row['message']}", file=sys.stderr)
    counts = {s: sum(r["status"] == s for r in result.rows) for s in ("done", "failed", "pending")}
    line = f"{sweep.name}: {_runs(len(result.rows))}, {counts['done']} done ({result.skipped} already complete), {counts['failed']} failed"
    if counts["pending"]:
        line += f", {counts['pending']} not run"
    print(f"{line}; summary in {directory / 'summary.csv'}", file=sys.stderr)
    raise typer.Exit(130 if result.interrupted else 1 if counts["failed"] else 0)


def _runs(n: int) -> str:
    return f"{n} run" if n == 1 else f"{n} runs"


def _indent(text: str) -> str:
    return "\n".join("    " + line if not line.startswith("    ") else line for line in text.splitlines())


def _print_plan(sweep: Any, planned: list[Any], directory: Path) -> None:
    """One line per run: id, state, grid values, seed; then the counts."""
    axes = list(sweep.spec.grid)
    header = ["run", "state", *axes, "seed"]
    rows = [[run.id, "retry" if state == "failed" else state, *(_text(run.values[a]) for a in axes), str(run.seed)] for run, state in planned]
    widths = [max(len(h), *(len(r[i]) for r in rows)) if rows else len(h) for i, h in enumerate(header)]
    print(f"sweep {sweep.name} ({sweep.file}) -> {directory}")
    for line in [header, *rows]:
        print("  ".join(cell.ljust(w) for cell, w in zip(line, widths)).rstrip())
    done = sum(state == "done" for _, state in planned)
    stale = sum(state == "stale" for _, state in planned)
    text = f"{_runs(len(planned))}: {done} complete, {len(planned) - done - stale} to run"
    print(text + (f", {stale} recorded with other settings (--force redoes them)" if stale else ""))


def _text(value: Any) -> str:
    return ",".join(map(str, value)) if isinstance(value, list) else str(value)


class _Progress:
    """A rich progress bar on a terminal; otherwise one line per finished run."""

    def __init__(self, quiet: bool):
        self.quiet = quiet
        self.bar: Any = None
        self.done = self.failed = self.total = 0

    def start(self, to_run: int, skipped: int) -> None:
        self.total = to_run
        if self.quiet:
            return
        if skipped:
            print(f"{_runs(skipped)} already complete, skipped", file=sys.stderr)
        if sys.stderr.isatty() and to_run:
            from rich.console import Console
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

            self.bar = Progress(TextColumn("[bold]runs"), BarColumn(), MofNCompleteColumn(), TextColumn("{task.fields[status]}"), TimeElapsedColumn(), TimeRemainingColumn(), console=Console(stderr=True))
            self.task = self.bar.add_task("sweep", total=to_run, status="")
            self.bar.start()

    def report(self, record: dict[str, Any]) -> None:
        self.done += 1
        self.failed += record["status"] == "failed"
        if self.quiet:
            return
        if self.bar is not None:
            self.bar.update(self.task, completed=self.done, status=f"{self.failed} failed" if self.failed else "")
            return
        what = record["status"]
        if what == "failed" and record.get("message"):
            what += ": " + record["message"].splitlines()[0]
        print(f"[{self.done}/{self.total}] {record['run']} {what} ({record.get('steps', 0)} steps, {record.get('wall_seconds', 0.0):.1f} s)", file=sys.stderr)

    def stop(self) -> None:
        if self.bar is not None:
            self.bar.stop()
            self.bar = None


def register(app: typer.Typer) -> None:
    app.command("sweep")(sweep_command)
