"""Flags show no type in ``--help`` (typer alone would print ``<bool>`` beside ``--help`` and every flag)."""

from __future__ import annotations

import subprocess
import sys

import pytest

COMMANDS = ["", "run", "validate", "compile", "render", "plot", "view", "sweep", "report", "live", "export-cosivina", "import-cedar"]


@pytest.mark.parametrize("command", COMMANDS)
def test_no_flag_shows_a_bool_type(command):
    out = subprocess.run([sys.executable, "-m", "dfc.cli.main", *command.split(), "--help"], capture_output=True, text=True,
                         env={"COLUMNS": "120", "PATH": "/usr/bin:/bin"}, timeout=60)
    assert out.returncode == 0, out.stderr
    assert "--help" in out.stdout and "<bool>" not in out.stdout
