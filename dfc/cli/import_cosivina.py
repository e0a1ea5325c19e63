"""``dfc import-cosivina``: a cosivina_python settings file (JSON) -> one dfc YAML file."""

from __future__ import annotations

import sys
from pathlib import Path

import typer

from dfc.cli.common import unexpected


def import_cosivina(
    source: Path = typer.Argument(..., help="a COSIVINA settings file (the JSON of Simulator.saveSettings)"),
    output: Path = typer.Option(..., "-o", "--output", help="the dfc YAML file to write"),
) -> None:
    """Import a COSIVINA architecture: same kernels, same step order, the mapping printed as a table."""
    from dfc.io.cosivina import CosivinaImportError, GeneratedInvalid, import_file, write_checked

    try:
        imported = import_file(source)
        warnings = write_checked(imported.yaml, output)
    except GeneratedInvalid as exc:
        print(f"internal error: {exc}\n    this is a bug in dfc; please report it with the file that caused it", file=sys.stderr)
        raise typer.Exit(3) from None
    except CosivinaImportError as exc:
        print(f"error: {exc}", file=sys.stderr)
        raise typer.Exit(1) from None
    except Exception as exc:  # noqa: BLE001 - the CLI never shows a traceback to a user
        raise unexpected(exc) from None
    for warning in warnings:
        print(warning, file=sys.stderr)
    width = max(len(f"{r.label} ({r.cls})") for r in imported.rows) if imported.rows else 0
    print(f"{'COSIVINA element':<{width}}  dfc")
    for r in imported.rows:
        print(f"{f'{r.label} ({r.cls})':<{width}}  {', '.join(r.dfc) or '-'}" + (f"  [{'; '.join(r.notes)}]" if r.notes else ""))
    for original, wanted, given in imported.collisions:
        print(f"renamed '{original}' to {given} ({wanted} was taken)")
    for note in imported.notes:
        print(f"note: {note}")
    print(f"wrote {output}: {imported.element_count} elements, {imported.coupling_count} couplings, {len(imported.silent)} silent on step 1")


def register(app: typer.Typer) -> None:
    app.command("import-cosivina")(import_cosivina)
