"""The curiosity architecture closed-loop with the real PyBullet Panda and the cube (no mocks), 600 s simulated.

One run per session (the ``cube_run`` fixture, through the real ``dfc run --record``); every test reads the same
recording: ``/world/events`` (what the world did) and the probes (what the architecture did at those times).
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from adapters_helpers import CUBE_RUN_SECONDS, DT_MS, Event, Run, step_at

pytestmark = pytest.mark.slow

STEPS = int(CUBE_RUN_SECONDS * 1000 / DT_MS)
ON = 0.8


def dmp_index(event: Event) -> int:
    """The DMP (goal) index of a ``goal_discovered`` / ``error`` / exploit ``action_start`` event."""
    found = re.search(r"dmp (\d+)", event.detail)
    assert found, event
    return int(found.group(1))


def exploitations(run: Run) -> list[Event]:
    return [e for e in run.of_kind("action_start") if e.detail.startswith("exploit dmp")]


def test_the_run_lasts_600_s_and_records_every_step_and_the_cube(cube_run: Run):
    time_ms = cube_run.recording["time"]
    assert len(time_ms) == STEPS and np.allclose(time_ms, DT_MS * np.arange(1, STEPS + 1))
    assert cube_run.summary["steps"] == STEPS and cube_run.summary["exit_code"] == 0
    assert all(len(values) == STEPS for values in cube_run.recording["probes"].values())
    cube = cube_run.recording["objects"]["cube"]
    assert cube.shape == (STEPS, 7) and np.isfinite(cube).all()
    assert np.linalg.norm(cube[:, :2] - cube[0, :2], axis=1).max() > 0.05, "the robot never moved the cube 5 cm"
    assert re.search(rf"\b{STEPS} steps \({CUBE_RUN_SECONDS} s simulated\).*goals discovered", cube_run.stderr)
    (introduced,) = cube_run.of_kind("object_introduced")
    assert introduced.object == "cube" and introduced.time_ms == 0.0


def test_it_discovers_goals_by_exploring(cube_run: Run):
    discovered = cube_run.of_kind("goal_discovered")
    assert discovered, f"no goal discovered in {CUBE_RUN_SECONDS} s"
    assert [dmp_index(e) for e in discovered] == list(range(len(discovered)))  # one new DMP per goal
    explore, dmp_created = cube_run.probe("explore"), cube_run.probe("dmp_created")
    starts = cube_run.of_kind("action_start")
    for goal in discovered:
        assert goal.object == "cube" and 0.0 < goal.field_position < 100.0 and 0.0 < goal.value < 1.0
        action = max((s for s in starts if s.time_ms < goal.time_ms), key=lambda s: s.time_ms)
        assert action.detail == "explore", "a goal is discovered by an exploratory push"
        row = step_at(goal.time_ms)
        assert explore[row - 1] > ON, "the LC explore node was on when the outcome came"
        # the architecture got the DMP-created pulse at this goal's index, and its first error
        assert int(np.argmax(dmp_created[row])) == dmp_index(goal) and dmp_created[row].max() == 1.0
        (first_error,) = [e for e in cube_run.of_kind("error") if e.time_ms == goal.time_ms]
        assert first_error.value == goal.value and dmp_index(first_error) == dmp_index(goal)


def test_then_it_exploits_a_discovered_goal(cube_run: Run):
    discovered = {dmp_index(e): e for e in cube_run.of_kind("goal_discovered")}
    exploits = exploitations(cube_run)
    assert exploits, "the robot never exploited (learned) a goal"
    exploit, selected = cube_run.probe("exploit"), cube_run.probe("selected_dmp")
    for action in exploits:
        goal = dmp_index(action)
        assert goal in discovered and discovered[goal].time_ms < action.time_ms
        row = step_at(action.time_ms) - 1  # the commands the world was executing when the action started
        assert exploit[row] > ON, "the LC exploit node was on"
        if selected[row].max() > ON:  # a DMP neuron on picks the DMP (else the world takes current_goal's)
            assert int(np.argmax(selected[row])) == goal
    # and the outcome of an exploitation trains a discovered goal's models (an error sample for that goal)
    trained = [e for e in cube_run.of_kind("error") if "exploitation outcome" in e.detail]
    assert trained, "no exploitation moved the goal's object: nothing was learned"
    assert all(dmp_index(e) in discovered and e.time_ms > exploits[0].time_ms for e in trained)


def test_the_forward_model_error_of_the_exploited_goal_decreases(cube_run: Run):
    """The goal trained most by exploitation: its first error sample (at discovery) and its last one."""
    samples: dict[int, int] = {}
    for e in cube_run.of_kind("error"):
        if "exploitation outcome" in e.detail:
            samples[dmp_index(e)] = samples.get(dmp_index(e), 0) + 1
    assert samples, "no error sample from an exploitation"
    goal = max(samples, key=samples.get)
    errors = [e for e in cube_run.of_kind("error") if dmp_index(e) == goal]
    assert len(errors) == samples[goal] + 1
    assert errors[0].detail.endswith("first error of a new goal")
    assert all("exploitation outcome" in e.detail for e in errors[1:])
    first, last = errors[0].value, errors[-1].value
    assert last < 0.5 * first, f"goal {goal}: error {first:.4f} -> {last:.4f}"
    # every error sample reached the architecture: its error_time input was on for the 1 s pulse
    error_time = cube_run.probe("error_time")
    for e in cube_run.of_kind("error"):
        row = step_at(e.time_ms)
        assert error_time[row] == 1.0 and error_time[row - 1] == 0.0
    on_steps = int(np.sum(error_time == 1.0))
    assert on_steps == pytest.approx(len(cube_run.of_kind("error")) * 1000.0 / DT_MS, abs=len(cube_run.of_kind("error")))


def test_actions_alternate_with_the_end_of_action_signal(cube_run: Run):
    starts, ends = cube_run.of_kind("action_start"), cube_run.of_kind("action_end")
    assert len(ends) in (len(starts), len(starts) - 1)  # the last action may still run at the end
    ee_moving = cube_run.probe("ee_moving")
    end_of_action = cube_run.probe("end_of_action")
    for start, end in zip(starts, ends):
        assert start.time_ms < end.time_ms
        assert ee_moving[step_at(start.time_ms)] == 1.0 and ee_moving[step_at(end.time_ms)] == 0.0
        assert end_of_action[step_at(end.time_ms)] == 1.0
    for later, earlier in zip(starts[1:], ends):
        assert earlier.time_ms < later.time_ms
