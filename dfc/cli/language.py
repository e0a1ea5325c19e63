"""``dfc validate``, ``dfc schema``, ``dfc show``: the language commands."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

import typer

from dfc.cli.common import OverrideOption, PresetOption, diagnostics_json, guarded, print_diagnostics, unexpected
from dfc.lang.diagnostics import DiagnosticError, Diagnostics

SCHEMA_ID = "https://dfc.dev/schema/architecture.json"


def validate(
    files: list[Path] = typer.Argument(..., help="architecture files"),
    as_json: bool = typer.Option(False, "--json", metavar="", help="print diagnostics as a JSON list"),
    overrides: Optional[list[str]] = OverrideOption,
    presets: Optional[list[Path]] = PresetOption,
) -> None:
    """Check architecture files: exit 0 when valid, 1 when not (errors as FILE:LINE:COL: error: ...)."""
    from dfc.graph.network import build_network
    from dfc.lang.loader import load

    everything = []
    failed = False
    for file in files:
        diag = Diagnostics()
        summary = ""
        try:
            network = build_network(load(file, overrides or [], [str(p) for p in presets or []], diag), diag)
            summary = f"{file}: valid ({len(network.architecture.elements)} elements, {len(network.architecture.connections)} couplings, {len(network.architecture.modules) - 1} modules)"
        except DiagnosticError:
            failed = True
        except Exception as exc:  # noqa: BLE001 - the CLI never shows a traceback to a user
            raise unexpected(exc) from None
        items = diag.sorted()
        everything.extend(items)
        if not as_json:
            print_diagnostics(items)
            if summary:
                print(summary)
    if as_json:
        print(diagnostics_json(everything))
    raise typer.Exit(1 if failed else 0)


def schema(output: Optional[Path] = typer.Option(None, "-o", "--output", help="write to this file instead of stdout")) -> None:
    """Print the JSON Schema of the architecture file format (for YAML language servers)."""
    from dfc.lang.schema import json_schema

    document = {"$schema": "https://json-schema.org/draft/2020-12/schema", "$id": SCHEMA_ID, **json_schema(), "title": "dfc architecture"}
    text = json.dumps(document, indent=2, ensure_ascii=False)
    if output:
        output.write_text(text + "\n", encoding="utf-8")
    else:
        print(text)


def show(
    file: Path = typer.Argument(..., help="architecture file"),
    overrides: Optional[list[str]] = OverrideOption,
    presets: Optional[list[Path]] = PresetOption,
) -> None:
    """Print the fully resolved architecture (modules expanded, parameters substituted) as YAML."""
    from dfc.graph.network import build_network
    from dfc.lang.loader import load

    def action(diag: Diagnostics) -> str:
        arch = load(file, overrides or [], [str(p) for p in presets or []], diag)
        build_network(arch, diag)
        return arch.to_yaml()

    print(guarded(action), end="")


def register(app: typer.Typer) -> None:
    app.command("validate")(validate)
    app.command("schema")(schema)
    app.command("show")(show)
