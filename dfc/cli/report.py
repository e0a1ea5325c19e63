"""``dfc report``: sweeps (their output directories or compact results) -> report.md, report.html and figures;
``dfc report --compact``: a sweep's output -> compact results (no run.h5) under experiments/results/<name>/."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Optional

import typer

from dfc.cli.common import fail


class _Progress:
    """One line while the runs are read: rewritten in place on a terminal, one line per sweep otherwise."""

    def __init__(self, quiet: bool) -> None:
        self.quiet, self.tty = quiet, sys.stderr.isatty()

    def __call__(self, directory: str, run: str, i: int, n: int) -> None:
        if self.quiet:
            return
        if self.tty:
            print(f"\rreading {directory}: run {i}/{n} ({run})\033[K", end="" if i < n else "\n", file=sys.stderr, flush=True)
        elif i == n:
            print(f"read {directory}: {n} runs", file=sys.stderr)


def report_command(
    sweeps: list[Path] = typer.Argument(..., help="sweep output directories (out/sweeps/<name>) or compact results (experiments/results/<name>)"),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="report directory (default out/report); with --compact the parent of the compact results (default experiments/results)"),
    compact: bool = typer.Option(False, "--compact", help="write each sweep's compact results into OUT/<name>/ instead of a report"),
    markdown: Optional[Path] = typer.Option(None, "--markdown", help="write the Markdown here instead of OUT/report.md (figure links relative to it), e.g. docs/results.md"),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress line"),
) -> None:
    """Write report.md, report.html and PNG figures beside the paper's Results from sweeps (raw or compact)."""
    from dfc.report import ReportInputError, build_report
    from dfc.report.compact import compact as write_compact
    from dfc.report.data import load_sweep_data

    progress = _Progress(quiet)
    if compact:
        parent = out if out is not None else Path("experiments") / "results"
        for source in sweeps:
            try:
                name = load_sweep_data(source).name
                sweep = write_compact(source, parent / name, lambda run, i, n, d=source: progress(str(d), run, i, n))
            except ReportInputError as exc:
                raise fail(str(exc).removeprefix("error: ")) from None
            except OSError as exc:
                raise fail(f"cannot write {parent / name}: {exc}") from None
            size = sum(p.stat().st_size for p in (parent / name).rglob("*") if p.is_file())
            print(f"{parent / name}: {len(sweep.done)}/{len(sweep.runs)} runs done, {size / 1e6:.2f} MB", file=sys.stderr)
        raise typer.Exit(0)
    target = out if out is not None else Path("out") / "report"
    try:
        path = build_report(sweeps, target, progress, warn=lambda text: print(text, file=sys.stderr), markdown_path=markdown)
    except ReportInputError as exc:
        print(str(exc), file=sys.stderr)
        raise typer.Exit(1) from None
    except OSError as exc:
        raise fail(f"cannot write the report in {target}: {exc}") from None
    print(f"report: {path} and {target / 'report.html'}", file=sys.stderr)


def register(app: typer.Typer) -> None:
    app.command("report")(report_command)
