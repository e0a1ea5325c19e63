"""Exceptions no command expected still end without a traceback: out of memory and OS errors on a named file are
the user's (exit 1, with the fix), anything else is a bug (exit 3); a --batch no machine holds is refused at once."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import typer

from dfc.cli.common import unexpected

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize(
    "exc, code, text",
    [
        (MemoryError(), 1, "error: out of memory"),
        (PermissionError(13, "Permission denied", "/x/run.h5"), 1, "/x/run.h5: error: Permission denied"),
        (OSError("no file named"), 3, "internal error: OSError"),
        (RuntimeError("boom"), 3, "internal error: RuntimeError: boom"),
    ],
)
def test_an_unexpected_exception_is_the_users_error_or_a_bug(exc, code, text, capsys):
    outcome = unexpected(exc)
    assert isinstance(outcome, typer.Exit) and outcome.exit_code == code
    assert text in capsys.readouterr().err


def test_a_batch_no_machine_holds_is_refused_before_anything_runs():
    command = [sys.executable, "-m", "dfc.cli.main", "run", str(ROOT / "examples/detection.yaml"), "--duration", "1 s", "--batch", "1000000000"]
    out = subprocess.run(command, capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and "--batch" in out.stderr and "4096" in out.stderr
    assert "Traceback" not in out.stderr
