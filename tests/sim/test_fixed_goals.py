"""The fixed-goal protocol (``sim.fixed_goals``): scripted first pushes make the four goals, then discovery is off.

Driven through the real PyBullet world's channels; the pushes the driver asks for point elsewhere (always at the
same corner of the workspace), so every discovered goal comes from the script.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from sim.config import WorkspaceMapping, paper_object
from sim.fixed_goals import DIRECTIONS, FixedGoals, expected_position
from sim.perception import ObjectPercept

FOUR = ["up", "left", "right", "down"]


def test_each_direction_lies_at_its_goal_axis_position():
    assert {name: expected_position(name) for name in FOUR} == pytest.approx(
        {"up": 87.5, "left": 12.5, "right": 62.5, "down": 37.5}, abs=0.05
    )


def test_a_stroke_starts_behind_the_object_and_ends_past_its_centre():
    fixed = FixedGoals(FOUR, {"cube": paper_object("cube")}, WorkspaceMapping())
    cube = ObjectPercept("cube", 24.0, 0.45, 0.0, True)
    for name, (dx, dy) in DIRECTIONS.items():
        first, second = fixed.stroke(cube, name)
        along_first = (first.x - cube.x) * dx + (first.y - cube.y) * dy
        along_second = (second.x - cube.x) * dx + (second.y - cube.y) * dy
        assert along_first == pytest.approx(-(0.025 + 0.03)) and along_second == pytest.approx(0.06)
        assert (first.x - cube.x) * dy - (first.y - cube.y) * dx == pytest.approx(0.0)  # on the push line


def test_unknown_or_repeated_directions_are_refused(open_world):
    with pytest.raises(ValueError, match="fixed_goals"):
        open_world(fixed_goals=["up", "sideways"])
    with pytest.raises(ValueError, match="fixed_goals"):
        open_world(fixed_goals=["up", "up"])


@pytest.mark.slow
@pytest.mark.parametrize("object_name", ["cube", "cylinder", "ball"])
def test_the_first_pushes_make_the_four_goals_then_discovery_is_off(open_world, object_name):
    driver = open_world(objects=[object_name], fixed_goals=FOUR)
    spawn = paper_object(object_name).spawn_xy
    elsewhere = ((0.3, 0.25), (0.32, 0.27))  # far from the object: left alone, this push moves nothing
    for _ in range(12):
        if len(driver.of_kind("goal_discovered")) == 4:
            break
        driver.push(*elsewhere)
    discovered = driver.of_kind("goal_discovered")
    names = [re.search(r"goal (\w+)", e.detail).group(1) for e in discovered]
    assert names == FOUR, f"{object_name}: {[e.detail for e in discovered]}"  # in the listed order
    for event, name in zip(discovered, names):
        assert event.object == object_name
        assert abs(event.field_position - expected_position(name)) <= 8.0
    pulses = [t for t, v in driver.readings("dmp_created") if np.max(v) == 1.0]
    assert len({round(t, -3) for t in pulses}) >= 4, "the architecture got a DMP-created pulse per goal"
    # discovery is off now: more pushes, across the object this time, add no goal and show no unknown goal
    before = len(driver.events)
    for _ in range(2):
        driver.push((spawn[0] + 0.06, spawn[1] - 0.06), (spawn[0] - 0.06, spawn[1] + 0.06))
    later = driver.events[before:]
    assert not [e for e in later if e.kind == "goal_discovered"]
    for seen in (e for e in later if e.kind == "goal_perceived"):
        assert any(abs(seen.field_position - d.field_position) < 3.0 for d in discovered), seen


def test_per_run_model_init_differs_between_runs_and_goals_and_repeats_for_a_seed():
    import torch

    from sim.config import LearningConfig, ModelConfig
    from sim.models import GoalModels
    from sim.skills import SkillLibrary

    def weights(run_seed: int, index: int, per_run: bool = True) -> torch.Tensor:
        config = LearningConfig(models=ModelConfig(init_per_run=per_run))
        seed = SkillLibrary(config, run_seed)._model_seed(index)
        return torch.cat([p.flatten() for p in GoalModels(config.models, seed).forward.parameters()])

    assert torch.equal(weights(1, 0), weights(1, 0))
    assert not torch.equal(weights(1, 0), weights(2, 0)) and not torch.equal(weights(1, 0), weights(1, 1))
    assert torch.equal(weights(1, 0, per_run=False), weights(2, 3, per_run=False))  # the paper's code: seed 12 for all
