"""Errors and warnings about architecture files, each pointing at a file, a line and a column.

Every stage that reads user input (YAML parsing, schema validation, reference resolution, shape and
stability checks) reports problems as ``Diagnostic`` objects collected in a ``Diagnostics`` list, so a
single run reports all of them. ``DiagnosticError`` carries the list when a stage cannot go on.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass, field
from typing import Iterable, Literal

Severity = Literal["error", "warning"]


@dataclass(frozen=True)
class Location:
    """A position in a source file: 1-based line and column, as editors count."""

    file: str
    line: int = 0
    column: int = 0

    def __str__(self) -> str:
        if self.line:
            return f"{self.file}:{self.line}:{self.column}"
        return self.file


@dataclass(frozen=True)
class Diagnostic:
    severity: Severity
    message: str
    location: Location
    hint: str = ""
    code: str = ""

    def format(self) -> str:
        """``FILE:LINE:COL: error: message (hint)``, the form compilers and editors understand."""
        text = f"{self.location}: {self.severity}: {self.message}"
        if self.hint:
            text += f"\n    hint: {self.hint}"
        return text

    def as_dict(self) -> dict[str, object]:
        return {
            "severity": self.severity,
            "file": self.location.file,
            "line": self.location.line,
            "column": self.location.column,
            "message": self.message,
            "hint": self.hint,
            "code": self.code,
        }


@dataclass
class Diagnostics:
    """An ordered collection of diagnostics; de-duplicates identical reports."""

    items: list[Diagnostic] = field(default_factory=list)

    def error(self, message: str, location: Location, hint: str = "", code: str = "") -> None:
        self._add(Diagnostic("error", message, location, hint, code))

    def warning(self, message: str, location: Location, hint: str = "", code: str = "") -> None:
        self._add(Diagnostic("warning", message, location, hint, code))

    def _add(self, diagnostic: Diagnostic) -> None:
        if diagnostic not in self.items:
            self.items.append(diagnostic)

    def extend(self, other: Iterable[Diagnostic]) -> None:
        for item in other:
            self._add(item)

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.items if d.severity == "error"]

    @property
    def warnings(self) -> list[Diagnostic]:
        return [d for d in self.items if d.severity == "warning"]

    def has_errors(self) -> bool:
        return any(d.severity == "error" for d in self.items)

    def raise_if_errors(self) -> None:
        if self.has_errors():
            raise DiagnosticError(self)

    def sorted(self) -> list[Diagnostic]:
        return sorted(self.items, key=lambda d: (d.location.file, d.location.line, d.location.column))


class DiagnosticError(Exception):
    """Raised when an architecture cannot be loaded; ``diagnostics`` holds every problem found."""

    def __init__(self, diagnostics: Diagnostics):
        self.diagnostics = diagnostics
        super().__init__("\n".join(d.format() for d in diagnostics.sorted() if d.severity == "error"))


def did_you_mean(word: str, candidates: Iterable[str]) -> str:
    """`` (did you mean `resting_level`?)`` or an empty string."""
    matches = difflib.get_close_matches(word, list(candidates), n=1, cutoff=0.6)
    return f"did you mean `{matches[0]}`?" if matches else ""
