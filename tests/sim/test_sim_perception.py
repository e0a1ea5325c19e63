"""Goal detection rules and the camera colour tracker (real TinyRenderer frames)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.config import world_config
from sim.perception import CameraPerception, GoalDetector, ObjectPercept
from sim.scene import PandaScene


def percept(name: str, x: float, y: float, colour: float = 24.0) -> dict[str, ObjectPercept]:
    return {name: ObjectPercept(name, colour, x, y, True)}


def test_goal_detector_threshold_angle_and_field_position():
    detector = GoalDetector(motion_threshold=0.02)
    detector.latch(percept("cube", 0.45, 0.0))
    assert detector.detect(percept("cube", 0.469, 0.019)) == []  # neither |dx| nor |dy| above 2 cm
    (goal,) = detector.detect(percept("cube", 0.45, 0.021))  # |dy| > 2 cm is enough
    assert goal.angle == pytest.approx(math.pi / 4)
    assert goal.field_position == pytest.approx(62.5, abs=0.05)
    assert (goal.name, goal.colour_code, goal.start_xy) == ("cube", 24.0, (0.45, 0.0))


def test_goal_detector_uses_the_position_before_a_mid_action_respawn():
    detector = GoalDetector(motion_threshold=0.02)
    detector.latch(percept("ball", 0.45, 0.2, 80.0))
    detector.freeze("ball", (0.45, 0.36))  # pushed out of reach (+y), then respawned at (0.40, 0.0)
    (goal,) = detector.detect(percept("ball", 0.40, 0.0, 80.0))
    assert goal.end_xy == (0.45, 0.36)
    assert goal.field_position == pytest.approx(62.5, abs=0.05)


def test_goal_detector_ignores_objects_unseen_at_either_end():
    detector = GoalDetector(motion_threshold=0.02)
    detector.latch({"cube": ObjectPercept("cube", 24.0, math.nan, math.nan, False)})
    assert detector.detect(percept("cube", 0.5, 0.0)) == []
    detector.latch(percept("cube", 0.45, 0.0))
    assert detector.detect({"cube": ObjectPercept("cube", 24.0, math.nan, math.nan, False)}) == []


@pytest.fixture
def scene():
    config = world_config()
    scene = PandaScene(config)
    scene.build({spec.name: spec.spawn_xy for spec in config.objects})
    yield scene
    scene.close()


def test_camera_tracker_finds_every_object_within_1_5_cm(scene):
    config = scene.config
    camera = CameraPerception(scene, config.camera, config.visible_box)
    assert (config.camera.width, config.camera.height) == (1280, 720)
    layouts = [
        {spec.name: spec.spawn_xy for spec in config.objects},
        {"cube": (0.62, 0.22), "cylinder": (0.25, -0.28), "ball": (0.2, 0.3)},
    ]
    for layout in layouts:
        for name, xy in layout.items():
            scene.place(name, xy)
        for _ in range(10):
            scene.step()
        percepts = camera.perceive()
        assert set(percepts) == set(layout)
        for name, seen in percepts.items():
            truth = scene.object_position(name)
            assert seen.visible, name
            assert seen.colour_code == scene.spec(name).colour_code
            error = math.hypot(seen.x - truth[0], seen.y - truth[1])
            assert error < 0.015, f"{name} at {truth[:2]}: tracked {error * 100:.2f} cm off"


def test_camera_reports_an_object_out_of_view_as_not_visible(scene):
    config = scene.config
    scene.place("ball", (1.2, 0.45))  # on the table, outside the camera's view and the visible box
    percepts = CameraPerception(scene, config.camera, config.visible_box).perceive()
    assert not percepts["ball"].visible
    assert percepts["cube"].visible and percepts["cylinder"].visible
    assert np.isfinite([percepts["cube"].x, percepts["cube"].y]).all()
