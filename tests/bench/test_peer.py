"""The peer benchmark's plumbing (benchmarks/peer.py): the preset variants it writes and its worker protocol,
on cosivina_python's plain mode (numba's warm-up is too long for a test; the benchmark itself runs both)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
import peer

pytestmark = pytest.mark.skipif(not peer.PEER.is_dir(), reason="cosivina_python is not beside the repository")


def test_the_variants_switch_the_noise_off_and_the_scene_stimuli_on(tmp_path):
    files = peer.variants(peer.PEER / "presetSceneRepresentation.json", tmp_path)
    assert set(files) == {"noise as in the file", "noise off"}
    as_file, quiet = (json.loads(files[k].read_text())["simulator"]["elements"] for k in ("noise as in the file", "noise off"))
    original = json.loads((peer.PEER / "presetSceneRepresentation.json").read_text())["simulator"]["elements"]
    noise = [e["param"]["amplitude"] for e in as_file if e["class"] == "NormalNoise"]
    assert noise == [e["param"]["amplitude"] for e in original if e["class"] == "NormalNoise"] and any(noise)
    assert all(e["param"]["amplitude"] == 0 for e in quiet if e["class"] == "NormalNoise")
    for elements in (as_file, quiet):
        assert {e["param"]["amplitude"] for e in elements if e["label"] in peer.SCENE_STIMULI} == {6}


def test_a_worker_loads_a_preset_and_times_exact_step_counts(tmp_path):
    files = peer.variants(peer.PEER / "presetThreeLayerField_changeDetection.json", tmp_path)
    worker = peer.PeerWorker("nonumba")
    try:
        assert worker.error == ""
        assert worker.load("three", files["noise off"], 5) > 0
        assert worker.run("three", 50) > 0
        with pytest.raises(RuntimeError, match="KeyError"):
            worker.run("not loaded", 5)
    finally:
        worker.close()
    assert worker.proc.returncode == 0
