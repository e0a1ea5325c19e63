"""Real sweeps for the report tests, run once per session on the robot-free replay world (a few seconds each):
``progress`` (tests/report/specs/persistence.yaml: four scripted goals, baseline and error inhibition, two seeds,
120 s), ``smoke`` (experiments/smoke.yaml: fast and slow habituation, 20 s), ``partial`` (specs/partial.yaml with
only two of its four runs run: one done, one failed, two pending) ``incremental`` (specs/incremental.yaml) and ``other`` (specs/other.yaml, no world)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from dfc.sweep import load_sweep, run_sweep

ROOT = Path(__file__).resolve().parents[2]
SPECS = Path(__file__).resolve().parent / "specs"

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def _sweep(spec: Path, out: Path, only: tuple[str, ...] = ()) -> Path:
    run_sweep(load_sweep(spec), out, workers=1, only=list(only))
    return out


@pytest.fixture(scope="session")
def sweeps(tmp_path_factory) -> dict[str, Path]:
    base = tmp_path_factory.mktemp("sweeps")
    return {
        "progress": _sweep(SPECS / "persistence.yaml", base / "progress"),
        "smoke": _sweep(ROOT / "experiments" / "smoke.yaml", base / "smoke"),
        "partial": _sweep(SPECS / "partial.yaml", base / "partial", ("p000-seed1", "p001-seed1")),
        "incremental": _sweep(SPECS / "incremental.yaml", base / "incremental"),
        "other": _sweep(SPECS / "other.yaml", base / "other"),
    }
