"""Fixtures of the sweep tests."""

from __future__ import annotations

from pathlib import Path

import pytest

import sweep_helpers


@pytest.fixture
def small_spec(tmp_path: Path) -> Path:
    """Two points x two seeds of the habituation example (see ``sweep_helpers.small_spec``)."""
    return sweep_helpers.small_spec(tmp_path / "small.yaml")
