"""``dfc compile``: write the generated step function of an architecture."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Optional

import typer

from dfc.cli.common import OverrideOption, PresetOption, guarded
from dfc.lang.diagnostics import Diagnostics


def compile_command(
    file: Path = typer.Argument(..., help="architecture file"),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="write the generated module here (default: stdout)"),
    dtype: Optional[str] = typer.Option(None, "--dtype", help="float64 (default) or float32"),
    batch: int = typer.Option(1, "--batch", min=1, help="instances stepped together (leading batch axis)"),
    convolution: Optional[str] = typer.Option(None, "--convolution", help="force a convolution method: matrix, banded, taps or fft"),
    native: bool = typer.Option(True, "--native/--no-native", metavar="", help="plan for the native (C) kernels when a C compiler works"),
    c_output: Optional[Path] = typer.Option(None, "--c", help="also write the native kernels' C source here"),
    overrides: Optional[list[str]] = OverrideOption,
    presets: Optional[list[Path]] = PresetOption,
) -> None:
    """Compile an architecture into one NumPy step function and write its readable source."""
    import dfc
    from dfc.graph.network import build_network
    from dfc.lang.loader import load

    if dtype not in (None, "float32", "float64"):
        print("error: --dtype must be float32 or float64", file=sys.stderr)
        raise typer.Exit(2)

    def action(diag: Diagnostics):
        net = build_network(load(file, overrides or [], [str(p) for p in presets or []], diag), diag)
        return dfc.compile(net, dtype=dtype, batch=batch, convolution=convolution, native=None if native else False)

    compiled = guarded(action)
    if c_output:
        if not native:
            print("error: --no-native: no native kernels to write for --c", file=sys.stderr)
            raise typer.Exit(1)
        plan = compiled.native_plan()  # the C backend renders the plan: no compiler and no build needed
        c_output.write_text(plan.c_source, encoding="utf-8")
        print(f"wrote {c_output}: {len(plan.translator.kernels)} kernels replacing {plan.translator.replaced} NumPy statements", file=sys.stderr)
    if output:
        output.write_text(compiled.source, encoding="utf-8")
        print(f"wrote {output}: {compiled.source.count(chr(10))} lines, compiled in {compiled.compile_seconds * 1000:.0f} ms", file=sys.stderr)
        for choice in compiled.convolutions:
            print(f"  {choice.where}: {choice.kernels} on {list(choice.shape)} [{choice.border}] -> {choice.method} (~{choice.estimated_us:.0f} us)", file=sys.stderr)
    else:
        print(compiled.source, end="")


def register(app: typer.Typer) -> None:
    app.command("compile")(compile_command)
