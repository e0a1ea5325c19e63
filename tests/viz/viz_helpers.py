"""Shared by the viz tests: where architectures are, the real CLI in a subprocess, crafted world events."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import yaml

from sim.events import PANDA_EVENTS, panda_event

ROOT = Path(__file__).resolve().parents[2]
DATA = Path(__file__).parent / "data"
PAPER = ROOT / "architectures" / "curiosity" / "curiosity.yaml"


def is_architecture(path: Path) -> bool:
    """A YAML file with a top-level ``dt`` (schedules, presets and module files have none)."""
    try:
        document = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError:
        return True  # a broken architecture must fail its test, not vanish from the list
    return isinstance(document, dict) and "dt" in document


def architecture_files() -> list[Path]:
    """Every architecture under examples/ (recursively), the paper's, and this folder's fixtures."""
    found = sorted(p for p in (ROOT / "examples").rglob("*.yaml") if is_architecture(p))
    if PAPER.exists():
        found.append(PAPER)
    found += sorted(p for p in DATA.glob("*.yaml") if is_architecture(p))
    return found


def dfc_cli(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    """The real ``dfc`` command line, in a subprocess."""
    return subprocess.run([sys.executable, "-m", "dfc.cli.main", *args], cwd=cwd, capture_output=True, text=True, timeout=120)


EVENTS = (
    panda_event(100.0, "object_introduced", object="cube"),
    panda_event(300.0, "action_start", ee_position=(0.4, 0.1, 0.02), detail="explore"),
    panda_event(700.0, "action_end", ee_position=(0.5, 0.0, 0.02), detail="explore"),
    panda_event(720.0, "goal_discovered", object="cube", goal_angle=0.3, field_position=40.0, value=0.9, detail="dmp 0"),
    panda_event(720.0, "error", object="cube", goal_angle=0.3, field_position=40.0, value=0.9, detail="dmp 0: first error"),
    panda_event(1300.0, "error", object="cube", goal_angle=0.3, field_position=40.0, value=0.5, detail="dmp 0: practice"),
    panda_event(1500.0, "goal_discovered", object="cube", goal_angle=-1.0, field_position=75.0, value=0.8, detail="dmp 1"),
    panda_event(1500.0, "error", object="cube", goal_angle=-1.0, field_position=75.0, value=0.8, detail="dmp 1: first error <b>"),
)
EVENT_SCHEMA = PANDA_EVENTS
