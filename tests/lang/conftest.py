"""Fixtures of the language-layer tests (helpers live in ``lang_helpers``)."""

from __future__ import annotations

from pathlib import Path

import pytest

from lang_helpers import FileContent, invoke, parse_diagnostics, write_tree


@pytest.fixture
def run_validate(tmp_path: Path):
    """``run_validate(files, *args)``: write ``files`` into tmp_path and run ``dfc validate main.yaml ARGS`` there."""

    def run(files: dict[str, FileContent], *args: str, main: str = "main.yaml"):
        write_tree(tmp_path, files)
        result = invoke(["validate", main, *args], cwd=tmp_path)
        return result, parse_diagnostics(result.output)

    return run
