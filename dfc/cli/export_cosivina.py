"""``dfc export-cosivina``: a dfc architecture -> a cosivina_python settings file (JSON)."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Optional

import typer

from dfc.cli.common import OverrideOption, PresetOption, fail, guarded


def export_cosivina(
    source: Path = typer.Argument(..., help="the dfc architecture (YAML) to export"),
    output: Path = typer.Option(..., "-o", "--output", help="the COSIVINA settings file (JSON) to write"),
    param: Optional[list[str]] = OverrideOption,
    preset: Optional[list[str]] = PresetOption,
) -> None:
    """Export an architecture to COSIVINA (fields, Gauss kernels, stimuli, noise, sums and projections)."""
    from dfc.graph.network import load_network
    from dfc.io.cosivina_export import export_network

    exported = guarded(lambda diag: export_network(load_network(str(source), param or [], preset or [], diag)))
    try:
        handle, name = tempfile.mkstemp(prefix=f".{output.name}.", dir=output.parent)
        with os.fdopen(handle, "w", encoding="utf-8") as stream:
            stream.write(exported.json + "\n")
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(name, 0o666 & ~umask)
        os.replace(name, output)
    except OSError as exc:
        raise fail(f"cannot write {output}: {exc.strerror or exc}") from None
    width = max((len(name) for name, _ in exported.rows), default=0)
    lines = [f"{'dfc':<{width}}  COSIVINA"] + [f"{name:<{width}}  {', '.join(labels)}" for name, labels in exported.rows]
    lines += [f"note: {note}" for note in exported.notes]
    lines.append(f"wrote {output}: {exported.element_count} COSIVINA elements (deltaT = dt in ms; open it with Simulator(file=...))")
    print("\n".join(lines))


def register(app: typer.Typer) -> None:
    app.command("export-cosivina")(export_cosivina)
