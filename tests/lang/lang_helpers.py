"""Helpers of the language-layer tests: write small file trees, run the CLI in-process, parse
``FILE:LINE:COL: error: message`` diagnostics (and their ``hint:`` lines) out of its output."""

from __future__ import annotations

import os
import re
import textwrap
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterator, Optional, Union

from typer.testing import CliRunner

from dfc.cli.main import app

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "examples"
EXAMPLE_FILES = sorted(EXAMPLES.glob("*.yaml"))
MODULE_FILES = sorted((EXAMPLES / "modules").glob("*.yaml"))

FileContent = Union[str, bytes, Callable[[Path], None]]

_LOCATED = re.compile(r"^(?P<file>.+?):(?P<line>\d+):(?P<column>\d+): (?P<severity>error|warning): (?P<message>.*)$")
_UNLOCATED = re.compile(r"^(?P<file>.+?): (?P<severity>error|warning): (?P<message>.*)$")


@dataclass
class Reported:
    """One diagnostic as printed by ``dfc validate``."""

    file: str
    line: Optional[int]
    column: Optional[int]
    severity: str
    message: str
    hint: str = ""

    def __str__(self) -> str:
        where = f"{self.file}:{self.line}:{self.column}" if self.line is not None else self.file
        return f"{where}: {self.severity}: {self.message}" + (f" (hint: {self.hint})" if self.hint else "")


def parse_diagnostics(output: str) -> list[Reported]:
    """Every diagnostic in the text output of ``dfc validate``, with the hint that follows it."""
    found: list[Reported] = []
    for raw in output.splitlines():
        if raw.startswith("    hint: ") and found:
            found[-1].hint = raw[len("    hint: "):]
            continue
        m = _LOCATED.match(raw)
        if m:
            found.append(Reported(m["file"], int(m["line"]), int(m["column"]), m["severity"], m["message"]))
            continue
        m = _UNLOCATED.match(raw)
        if m:
            found.append(Reported(m["file"], None, None, m["severity"], m["message"]))
    return found


def write_tree(root: Path, files: dict[str, FileContent]) -> None:
    """Write ``files`` (relative paths -> dedented text, bytes, or a writer function) below ``root``."""
    for name, content in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if callable(content):
            content(path)
        elif isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(textwrap.dedent(content), encoding="utf-8")


@contextmanager
def working_directory(path: Path) -> Iterator[None]:
    old = Path.cwd()
    os.chdir(path)
    try:
        yield
    finally:
        os.chdir(old)


_RUNNER = CliRunner()


def invoke(args: list[str], cwd: Path):
    """Run ``dfc ARGS`` in-process with ``cwd`` as the working directory (file names print relative to it)."""
    with working_directory(cwd):
        return _RUNNER.invoke(app, [str(a) for a in args], catch_exceptions=True)


def same_file(reported: str, expected: Path, cwd: Path) -> bool:
    path = Path(reported)
    path = path if path.is_absolute() else cwd / path
    return path.resolve() == expected.resolve()


def assert_clean_exit(result, expected_code: int) -> None:
    """Exit code as expected, and no Python traceback or internal error anywhere in the output."""
    output = result.output
    assert result.exit_code == expected_code, f"exit code {result.exit_code}, expected {expected_code}; output:\n{output}\nexception: {result.exception!r}"
    assert "Traceback" not in output, output
    assert "internal error" not in output, output
    if result.exception is not None:
        assert isinstance(result.exception, SystemExit), f"uncaught {result.exception!r}"
