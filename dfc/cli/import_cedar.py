"""``dfc import-cedar``: a Cedar architecture file -> dfc module files (see docs/import-cedar.md)."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Optional

import typer


def import_cedar(
    source: Path = typer.Argument(..., help="the Cedar architecture file (JSON, format 1)"),
    output: Path = typer.Option(..., "-o", "--output", help="the directory to create (main.yaml + one module per Cedar group)"),
    with_data: bool = typer.Option(False, "--with-data", help="start from the state saved in SOURCE.data (Cedar's data file)"),
    dt: Optional[str] = typer.Option(None, "--dt", help="the Euler step, e.g. '20 ms' (default: the triggers' fixed step size)"),
    force: bool = typer.Option(False, "--force", help="replace OUTPUT if it exists"),
    quiet: bool = typer.Option(False, "-q", "--quiet", help="print only the summary, not the table"),
) -> None:
    """Import a Cedar architecture: print what every Cedar step became, write OUTPUT/main.yaml."""
    from dfc.io.cedar import CedarImportError, import_cedar as run_import

    try:
        report = run_import(source, output, with_data=with_data, dt=dt, force=force)
    except CedarImportError as exc:
        print(f"error: {exc}", file=sys.stderr)
        raise typer.Exit(1) from None
    except Exception as exc:  # noqa: BLE001 - the CLI never shows a traceback to a user
        print(f"internal error: {type(exc).__name__}: {exc}\n    this is a bug in dfc; please report it with the file that caused it", file=sys.stderr)
        raise typer.Exit(3) from None
    if quiet:
        print("\n".join(report.notes))
    else:
        print(report.table(), end="")
    print(f"wrote {output}/main.yaml ({len(report.files)} files, {len(report.rows)} Cedar steps; the table is in {output}/import-report.md)")


def register(app: typer.Typer) -> None:
    app.command("import-cedar")(import_cedar)
