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


def fail(message: str, code: int = 1, where: object = None, hint: str = "") -> "typer.Exit":
    """Print ``[WHERE: ]error: message`` (and the hint) to stderr; return the Exit to raise."""
    print(f"{f'{where}: ' if where else ''}error: {message}" + (f"\n    hint: {hint}" if hint else ""), file=sys.stderr)
    return typer.Exit(code)


def internal_error(exc: BaseException) -> "typer.Exit":
    """A bug in dfc: its type and message (no traceback) and where to report it; exit code 3."""
    print(f"internal error: {type(exc).__name__}: {exc}\n    this is a bug in dfc; please report it with the file that caused it", file=sys.stderr)
    return typer.Exit(3)


def unexpected(exc: BaseException) -> "typer.Exit":
    """The exit for an exception no command expected: running out of memory and an operating-system error on a named
    file are the user's (exit 1, with the fix); anything else is a bug (``internal error``, exit 3)."""
    if isinstance(exc, MemoryError):
        return fail("out of memory", hint="the architecture needs more memory than this machine has: check the shapes (cells per element) and --batch")
    if isinstance(exc, OSError) and exc.filename is not None and exc.strerror:
        return fail(exc.strerror, where=exc.filename, hint="check the path, its permissions and the free disk space")
    return internal_error(exc)


def guarded(action: Callable[[Diagnostics], T], diagnostics: Optional[Diagnostics] = None, show_warnings: bool = True) -> T:
    """Run ``action``; diagnostics go to stderr; errors exit 1 (an internal error exits 3, without a traceback).

    User errors: ``DiagnosticError`` (``FILE:LINE:COL: error: ...``), an operating-system error on a named
    file (``FILE: error: Permission denied``, ``No space left on device``), and running out of memory
    (an architecture larger than the machine). Anything else is a bug: ``internal error``.
    """
    diag = diagnostics if diagnostics is not None else Diagnostics()
    try:
        result = action(diag)
    except DiagnosticError as exc:
        print_diagnostics(exc.diagnostics.sorted(), sys.stderr)
        raise typer.Exit(1) from None
    except (typer.Exit, KeyboardInterrupt):
        raise
    except Exception as exc:  # noqa: BLE001 - the CLI never shows a traceback to a user
        raise unexpected(exc) from None
    if show_warnings:
        print_diagnostics([d for d in diag.sorted() if d.severity == "warning"], sys.stderr)
    return result


def diagnostics_json(items: Iterable[Diagnostic]) -> str:
    return json.dumps([d.as_dict() for d in items], indent=2)
