"""Helpers shared by the CLI commands: diagnostics output, loading with overrides, error exits."""

from __future__ import annotations

import json
import sys
from typing import Callable, Iterable, Optional, TypeVar

import typer

from dfc.lang.diagnostics import Diagnostic, DiagnosticError, Diagnostics

T = TypeVar("T")

OverrideOption = typer.Option(None, "-p", "--param", help="override a parameter or element attribute: -p habituation.tau_build=4s (repeatable)")
PresetOption = typer.Option(None, "--preset", help="a preset file of parameter values, layered over the architecture (repeatable)")


def print_diagnostics(items: Iterable[Diagnostic], stream=None) -> None:
    out = stream or sys.stdout
    for d in items:
        print(d.format(), file=out)


def fail(message: str, code: int = 1) -> "typer.Exit":
    print(f"error: {message}", file=sys.stderr)
    return typer.Exit(code)


def guarded(action: Callable[[Diagnostics], T], diagnostics: Optional[Diagnostics] = None, show_warnings: bool = True) -> T:
    """Run ``action``; diagnostics go to stderr; errors exit 1 (an internal error exits 3, without a traceback)."""
    diag = diagnostics if diagnostics is not None else Diagnostics()
    try:
        result = action(diag)
    except DiagnosticError as exc:
        print_diagnostics(exc.diagnostics.sorted(), sys.stderr)
        raise typer.Exit(1) from None
    except (typer.Exit, KeyboardInterrupt):
        raise
    except Exception as exc:  # noqa: BLE001 - the CLI never shows a traceback to a user
        print(f"internal error: {type(exc).__name__}: {exc}\n    this is a bug in dfc; please report it with the file that caused it", file=sys.stderr)
        raise typer.Exit(3) from None
    if show_warnings:
        print_diagnostics([d for d in diag.sorted() if d.severity == "warning"], sys.stderr)
    return result


def diagnostics_json(items: Iterable[Diagnostic]) -> str:
    return json.dumps([d.as_dict() for d in items], indent=2)
