"""The tonic lock of the fixed-goal protocol (examples/paper/tonic_lock.py, docs/architecture.md §5): dfc's LC and
mid.json's imported `Core` group, driven by the same inputs (the excerpt of seed 6's closed loop around the moment the
object-carried tonic peak collapses, examples/paper/tonic_lock_seed6.npz)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples/paper"))
import tonic_lock

pytestmark = pytest.mark.skipif(not tonic_lock.MID_JSON.is_file(), reason=f"{tonic_lock.MID_JSON} (the paper's Cedar file) is not here")


@pytest.fixture(scope="module")
def lcs(tmp_path_factory):
    return tonic_lock.lcs(tmp_path_factory.mktemp("tonic_lock"))


def test_a_tonic_peak_holds_itself_from_a_lower_boost_in_dfc(lcs):
    """The least boost at which a tonic peak stays without object input: 0.543 in dfc (tonic level -1.0),
    0.643 in mid.json (-1.1); at 0.6 only dfc's holds."""
    assert tonic_lock.sustains(lcs["dfc"], 0.60) and not tonic_lock.sustains(lcs["dfc"], 0.50)
    assert tonic_lock.sustains(lcs["mid"], 0.70) and not tonic_lock.sustains(lcs["mid"], 0.60)


def test_seed_6_locks_dfc_but_not_mid_json(lcs):
    """Same inputs: dfc's tonic NF re-ignites at boost ~0.8 and holds itself after the object has faded (the lock);
    mid.json's phasic NF wins that race (its tonic level is 0.1 lower, its phasic level 0.05 higher)."""
    dfc = tonic_lock.lock(tonic_lock.replay_excerpt(lcs["dfc"]))
    assert dfc["locked"] and dfc["decision"] == "tonic" and 0.75 < dfc["boost"] < 0.85, dfc
    mid = tonic_lock.lock(tonic_lock.replay_excerpt(lcs["mid"]))
    assert not mid["locked"] and mid["decision"] == "phasic" and mid["end"] == "phasic", mid


def test_mid_json_locks_the_same_way_with_dfcs_tonic_level(lcs):
    """The lock is the tonic level's, not a difference of structure: mid.json's Core with -1.0 locks like dfc."""
    mid = tonic_lock.lock(tonic_lock.replay_excerpt(lcs["mid"], overrides=("Core.decision_tonic.resting_level=-1.0",)))
    assert mid["locked"] and mid["decision"] == "tonic", mid


def test_seed_9_locks_mid_json_too(lcs):
    """The paper's own LC locks the same way: with seed 9's inputs (the highest stored error 0.38, so the phasic NF
    needs a higher boost) mid.json's tonic NF re-ignites on the fading object at ~0.87 and holds itself."""
    mid = tonic_lock.lock(tonic_lock.replay_excerpt(lcs["mid"], path=tonic_lock.excerpt_of(9)))
    assert mid["locked"] and mid["decision"] == "tonic" and mid["boost"] > 0.643, mid
