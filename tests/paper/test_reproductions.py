"""The paper's appendix simulations (examples/paper/): the qualitative outcome the paper states, not a
snapshot of numbers. Each test runs its scenario once (float32, pool noise, seed 1)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples/paper"))
import figures  # noqa: E402
import lc_race  # noqa: E402
import scenarios  # noqa: E402

from dfc.runtime.recording import read_recording  # noqa: E402

CUBE, BALL, PUSH_UP, PULL_DOWN = 24, 80, 87, 37


def run(name: str, tmp_path: Path, variant: str = "") -> tuple[np.ndarray, dict]:
    r = read_recording(scenarios.run(name, tmp_path / f"{name}{variant}.h5", variant=variant))
    return r["time"] / 1000.0, r["probes"]


def at(t: np.ndarray, seconds: float) -> int:
    return min(int(np.searchsorted(t, seconds)), len(t) - 1)


def first(t: np.ndarray, mask: np.ndarray, after: float) -> float:
    """The first time after ``after`` at which ``mask`` holds (fails if it never does)."""
    hits = np.flatnonzero(mask & (t > after))
    assert hits.size, f"never after {after} s"
    return float(t[hits[0]])


def selections(t: np.ndarray, p: dict) -> list[tuple[int, float, float]]:
    """(goal row, start, end) of every stretch with one current goal."""
    current, start, out = None, 0.0, []
    for i, field in enumerate(p["error.current_goal_nf"]):
        goal = int(np.unravel_index(field.argmax(), field.shape)[0]) if field.max() > 0.8 else None
        goal = PUSH_UP if goal is not None and abs(goal - PUSH_UP) < 6 else PULL_DOWN if goal is not None and abs(goal - PULL_DOWN) < 6 else None
        if goal != current:
            if current is not None and t[i] - start > 3:
                out.append((current, start, t[i]))
            current, start = goal, t[i]
    return out


def test_habituation_cube_alone(tmp_path):
    t, p = run("habituation_cube", tmp_path)
    selection, memory, wm = p["habituation.object_selection_nf"], p["habituation.visual_memory"], p["habituation.wm_colours"]
    assert selection[at(t, 3)][CUBE] > 0.9  # the cube is selected
    habituated = first(t, selection.max(axis=1) < 0.5, after=3)
    assert 15 < habituated < 60 and selection[at(t, habituated + 5) :].max() < 0.5  # until the visual memory suppresses it
    steps = [memory[at(t, s + 1.5)][CUBE] for s in range(5, 30, 5)]
    assert all(b > a for a, b in zip(steps, steps[1:]))  # it builds at every end of action
    assert wm[at(t, 2) :, CUBE].min() > 0.9  # WM colours holds the cube throughout


def test_habituation_new_goal(tmp_path):
    t, p = run("habituation_new_goal", tmp_path)
    selection, memory, wm = p["habituation.object_selection_nf"], p["habituation.visual_memory"], p["habituation.wm_colours"]
    before = memory[at(t, 29.9)][CUBE]
    assert selection[at(t, 29.9)].max() < 0.5  # habituated before the new goal
    assert wm[at(t, 31), CUBE] < 0.1  # a complete drop of WM colours
    assert 0.05 < memory[at(t, 33), CUBE] < 0.7 * before  # a more moderate drop of the memory trace
    assert selection[at(t, 33)][CUBE] > 0.9  # exploration again
    assert selection[at(t, 89)].max() < 0.5  # and habituated again


def test_habituation_cube_and_ball(tmp_path):
    t, p = run("habituation_cube_ball", tmp_path)
    selection = p["habituation.object_selection_nf"]
    assert selection[at(t, 3)][BALL] > 0.9 and selection[at(t, 3)][CUBE] < 0.1  # the ball first
    ball_gone = first(t, selection[:, BALL] < 0.5, after=3)
    cube_on = first(t, selection[:, CUBE] > 0.9, after=3)
    assert ball_gone > 8 and ball_gone - 1.0 <= cube_on <= ball_gone + 5.0  # the cube once the ball has habituated
    assert selection[at(t, 89)].max() < 0.5  # then the cube habituates too


def test_learning_progress_nodes_fire_only_beyond_0_025(tmp_path):
    t, p = run("learning_progress", tmp_path)
    rise, low, lp = p["lp.rise_node"], p["lp.low_node"], p["lp.lp_mt"][:, 50, CUBE]
    checked = 0
    for k in range(7):
        window = (t >= 5 + 10 * k) & (t < 6.0 + 10 * k)
        both = window & (p["error_module.previous_error"] > 0.05) & (p["error_module.updated_error"] > 0.05)
        diff = (p["error_module.updated_error"] - p["error_module.previous_error"])[both]
        if k == 0:
            continue  # the first error has no previous value
        if diff.max() > 0.03:
            assert rise[window].max() > 0.5, k
        elif diff.max() < 0.02:
            assert rise[window].max() < 0.5, k
        if diff.min() < -0.03:
            assert low[window].max() > 0.5, k
            assert lp[at(t, 9 + 10 * k)] > 0.1  # a significant fall of the error is learning progress
        elif diff.min() > -0.02:
            assert low[window].max() < 0.5, k
        checked += 1
    assert checked == 6 and rise.max() > 0.5 and low.max() > 0.5


def test_winner_inhibits_similar_goals(tmp_path):
    kept = {}
    for variant in ("sigma2", "sigma3", "sigma5"):
        t, p = run("similar_goals", tmp_path, variant)
        e = p["error_module.errors_mt"]
        stored = e[at(t, 22)][60, CUBE]  # goal B's error once both are stored
        kept[variant] = e[-1][60, CUBE] / stored
        assert e[-1][50, CUBE] > 0.4  # goal A, the one learned, keeps its error
    assert kept["sigma5"] < kept["sigma3"] < kept["sigma2"]  # the effect grows with the inhibition's sigma
    assert kept["sigma3"] < 0.5  # with the architecture's sigma B loses most of its error


def test_lc_tonic_then_phasic_then_tonic_again(tmp_path):
    t, p = run("lc", tmp_path)
    explore, exploit = p["locus_coeruleus.explore_node"] > 0.5, p["locus_coeruleus.exploit_node"] > 0.5
    assert explore[at(t, 5)] and not exploit[at(t, 5)]  # tonic while the cube is new
    first_exploit = t[np.argmax(exploit)]
    assert p["habituation.object_selection_nf"][at(t, first_exploit)].max() < 0.5  # phasic after habituation
    assert selections(t, p)[0][0] == PUSH_UP  # the goal with the highest error (no LP yet)
    errors = p["error.errors_mt"]
    learned = t[np.argmax((errors[:, PUSH_UP, CUBE] < 0.05) & (errors[:, PULL_DOWN, CUBE] < 0.05) & (t > first_exploit))]
    back = t[np.argmax(explore & (t > learned))]
    assert back > learned and explore[at(t, back + 10)] and not exploit[at(t, back + 10)]  # back to tonic


def test_lc_race_moves_the_papers_criterion(tmp_path):
    """No object, one goal with input P = 0.4 x its error. The paper: "LC can see a peak in tonic NF when cumulative
    learning progress and error are below 0.05". With the tonic level -1.0 (that sentence read statically) the tonic
    NF still wins at P = 0.07, the race's lag moving the criterion to ~0.085; with -1.035 it lies near 0.05."""
    assert lc_race.races(-1.0, 0.175, count=20, tmp=tmp_path).count("T") >= 17  # P = 0.07
    assert lc_race.races(-1.0, 0.25, count=20, tmp=tmp_path).count("P") >= 17  # P = 0.10
    assert lc_race.races(-1.035, 0.075, count=20, tmp=tmp_path).count("T") >= 17  # P = 0.03
    assert lc_race.races(-1.035, 0.175, count=20, tmp=tmp_path).count("P") >= 17  # P = 0.07


def test_persistence_with_and_without_error_inhibition(tmp_path):
    results = {}
    for name in ("persistence", "persistence_inhibition"):
        t, p = run(name, tmp_path)
        sel = selections(t, p)
        assert sel[0][0] == PUSH_UP and sel[0][2] < 60  # highest error first, given up after a few trials
        assert any(g == PULL_DOWN for g, _, _ in sel[:3])  # the LC turns to the other goal
        lp, errors = p["learning_progress.lp_mt"], p["error.errors_mt"]
        learned = [g for g in (PUSH_UP, PULL_DOWN) if errors[-1][g, CUBE] < 0.05 and lp[:, g, CUBE].max() > 0.1]
        assert learned, name  # a goal whose error falls gains LP and is learned
        attempts = p["persistence.attempts_mt"]
        results[name] = np.mean((attempts[:, PUSH_UP, CUBE] > 0.05) & (attempts[:, PULL_DOWN, CUBE] > 0.05))
    assert results["persistence"] < 0.01  # without error inhibition only the last goal given up is inhibited
    assert results["persistence_inhibition"] > 0.05  # with it, the inhibition of both goals lasts


def test_long_persistence(tmp_path):
    t_short, p_short = run("persistence", tmp_path)
    t, p = run("long_persistence", tmp_path)
    short = np.mean([e - s for _, s, e in selections(t_short, p_short)])
    long = np.mean([e - s for _, s, e in selections(t, p)])
    assert long > 1.2 * short  # more attempts per goal before the LC disengages
    threshold, trace = p["persistence.threshold_node:input"], p["persistence.transient_action_mt"]
    stored = p["error.errors_mt"][:, PULL_DOWN, CUBE]
    rises = np.flatnonzero((t > 60) & (np.r_[0.0, np.diff(stored)] > 0.02))
    assert rises.size  # pull down's replayed error rises at its fourth sample (when depends on the selections)
    rise = float(t[rises[0]])
    assert any(g == PULL_DOWN and s < rise < e for g, s, e in selections(t, p))  # it arrives while pull down is tried
    # the threshold node's input without the transient action's 2.1 v: its resting level minus the local error
    inhibition = threshold - 2.1 * trace
    assert inhibition[at(t, rise + 2)] < inhibition[at(t, rise - 2)] - 0.1  # the higher error inhibits the threshold node


def test_figures_are_drawn(tmp_path):
    png = figures.habituation(tmp_path)
    assert png.stat().st_size > 20_000


def test_scenario_commands_run_as_printed(tmp_path):
    command = scenarios.command("habituation_cube", str(tmp_path / "cli.h5"))
    args = command.split()
    result = subprocess.run([sys.executable, "-m", "dfc.cli.main", *args[1:]], cwd=scenarios.ROOT, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    p = read_recording(tmp_path / "cli.h5")["probes"]
    assert p["habituation.visual_memory"][-1][CUBE] > 0.5
