"""Helpers of the sweep tests: spec files written into tmp_path, pointing at the repository's examples."""

from __future__ import annotations

import os
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
HABITUATION = ROOT / "examples" / "habituation.yaml"
CURIOSITY = ROOT / "architectures" / "curiosity" / "curiosity.yaml"

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def write(path: Path, text: str) -> Path:
    path.write_text(textwrap.dedent(text).lstrip())
    return path



def small_spec(path: Path, axes: tuple[str, ...] = ("trace.tau_build: [1 s, 4 s]",)) -> Path:
    """A sweep of the habituation example, two seeds, 2 s a run (a fraction of a second); ``axes``: grid lines."""
    lines = [
        "name: small", f"architecture: {HABITUATION}", "grid:", *(f"  {axis}" for axis in axes),
        "seeds: [1, 2]", "duration: 2 s", "probes: [u]", "metrics:",
        "  u_max: {probe: u, stat: max}",
        "  u_mean: {probe: u, stat: mean, cells: mean}",
        "  u_on_s: {probe: u, above: 0.5}",
        "  u_last_s: {probe: u, last_above: 0.5}",
    ]
    path.write_text("\n".join(lines) + "\n")
    return path
