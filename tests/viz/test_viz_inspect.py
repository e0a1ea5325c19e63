"""``dfc inspect``: probes and shapes, steps, seeds, hash, events, in a few lines."""

from __future__ import annotations

import hashlib
from pathlib import Path

import h5py
import numpy as np
from typer.testing import CliRunner

import dfc
from dfc.cli.main import app
from dfc.runtime.recording import Recorder, architecture_attributes
from viz_helpers import DATA

runner = CliRunner()


def lines_of(path: Path) -> list[str]:
    result = runner.invoke(app, ["inspect", str(path)])
    assert result.exit_code == 0, result.output
    return result.stdout.splitlines()


def test_inspect_lists_probes_shapes_seed_and_hash(recording: Path):
    with h5py.File(recording) as f:
        text = f.attrs["architecture"]
        shapes = {name: f["probes"][name].shape for name in f["probes"]}
    lines = lines_of(recording)
    output = "\n".join(lines)
    assert len(lines) < 25
    assert f"sha256 {hashlib.sha256(text.encode()).hexdigest()}" in output
    assert "architecture  every_kind" in output
    assert "steps         150 recorded, 0.01–1.5 s (dt 10 ms, every 1 step(s))" in output
    assert "seed          3   batch 1   dtype float64" in output
    assert "probes        6" in output
    for name, shape in shapes.items():
        (line,) = [entry for entry in lines if entry.split()[:1] == [name]]
        assert str(shape) in line
    assert [entry for entry in lines if entry.split()[:1] == ["space"]][0].endswith("2-D 60×40")
    assert "world events  0: none" in output


def test_inspect_counts_world_events_and_batches(world_recording: Path, batch_recording: Path):
    output = "\n".join(lines_of(world_recording))
    assert "world events  8: action_end 1, action_start 1, error 3, goal_discovered 2, object_introduced 1" in output
    assert "seed          7" in output and "objects       cube (100, 7)" in output
    assert "command       crafted by tests/viz" in output
    batch = "\n".join(lines_of(batch_recording))
    assert "seed          3, 4, 5   batch 3" in batch
    assert "(50, 3, 60)" in batch


def test_inspect_refuses_a_missing_file(tmp_path: Path):
    result = runner.invoke(app, ["inspect", str(tmp_path / "none.h5")])
    assert result.exit_code == 1 and "no such file" in result.stderr


def test_many_probes_are_grouped_by_shape(tmp_path: Path):
    arch = dfc.load(DATA / "every_kind.yaml")
    probes = {f"node_{i:02d}": () for i in range(14)} | {"row": (60,), "plane": (60, 40)}
    out = tmp_path / "many.h5"
    recorder = Recorder(out, architecture_attributes(arch, [1], np.float64, 1, "numpy"), probes)
    recorder.record(10.0, {name: np.zeros(shape) for name, shape in probes.items()})
    recorder.close()
    lines = lines_of(out)
    assert "probes        16, by shape per step" in lines
    zero_d = [line for line in lines if line.startswith("  0-D (14): node_00, node_01")]
    assert zero_d and any("node_13" in line for line in lines)
    assert "  1-D 60 (1): row" in lines and "  2-D 60×40 (1): plane" in lines
    assert len(lines) < 16
