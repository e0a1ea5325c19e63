"""The Panda world through its channels: pushes, goals, respawn, learning flow, determinism, clock, failures."""

from __future__ import annotations

import math

import numpy as np
import pybullet
import pytest

from dfc.adapters.world import World, WorldError, WorldEvent
from sim.events import PANDA_EVENTS
from sim.channels import gauss1d, gauss2d
from sim.config import paper_object

CUBE = paper_object("cube")
CUBE_XY = CUBE.spawn_xy

# Pushing the cube along each world axis, and where the paper's convention puts the outcome: the angle of the
# displacement relative to the +45 degree diagonal, 100 (angle + 3.14) / 6.28 on the goal axis.
#   +x: -pi/4 -> 37.5 | +y: +pi/4 -> 62.5 | -x: 3pi/4 -> 87.5 | -y: -3pi/4 -> 12.5
DIRECTIONS = {
    "right (+x)": ((1.0, 0.0), 37.5),
    "up (+y)": ((0.0, 1.0), 62.5),
    "left (-x)": ((-1.0, 0.0), 87.5),
    "down (-y)": ((0.0, -1.0), 12.5),
}


def push_through(centre: tuple[float, float], direction: tuple[float, float]) -> tuple[tuple[float, float], ...]:
    """Descend 8 cm before the object, push to 4 cm past its centre."""
    (cx, cy), (ux, uy) = centre, direction
    return (cx - 0.08 * ux, cy - 0.08 * uy), (cx + 0.04 * ux, cy + 0.04 * uy)


def test_panda_world_implements_the_protocol(open_world):
    driver = open_world(objects=["cube"])
    assert isinstance(driver.world, World)
    sensors = driver.world.sense()
    assert set(sensors) == set(driver.world.sensors)
    for name, spec in driver.world.sensors.items():
        assert sensors[name].shape == spec.shape, name
    assert {"motor_command", "exploit", "explore", "object_decision", "current_goal", "dmp_neurons"} == set(
        driver.world.actuators
    )


@pytest.mark.parametrize("direction", list(DIRECTIONS))
def test_pushing_the_cube_along_each_axis_gives_the_expected_goal_bin(open_world, direction):
    unit, expected = DIRECTIONS[direction]
    driver = open_world(objects=["cube"])
    driver.push(*push_through(CUBE_XY, unit))
    driver.idle(1000)  # past the 2 s the goal is held

    (perceived,) = driver.of_kind("goal_perceived")
    assert perceived.object == "cube"
    assert perceived.field_position == pytest.approx(expected, abs=2.0)
    start, end = np.array(CUBE_XY), driver.world.object_poses()["cube"][:2]
    assert float(np.dot(end - start, unit)) > 0.05, "the cube should move at least 5 cm along the push"
    held = [s for _, s in driver.readings("goal_perceived") if s.max() > 0]
    row, col = np.unravel_index(np.argmax(held[0]), held[0].shape)
    assert (row, col) == (int(perceived.field_position), int(CUBE.colour_code))
    assert len(held) * driver.tick_ms == pytest.approx(driver.world.config.goal_hold_ms, abs=2 * driver.tick_ms)


def test_learning_flow_discovery_then_exploitation(open_world):
    driver = open_world(objects=["cube"])
    world = driver.world
    driver.push(*push_through(CUBE_XY, (1.0, 0.0)))

    # Discovery: a DMP, a model pair, the first error, its pulse, the DMP neuron pulse.
    (discovered,) = driver.of_kind("goal_discovered")
    (first_error,) = driver.of_kind("error")
    (learned,) = world.learned_goals
    assert discovered.object == "cube" and discovered.field_position == pytest.approx(37.5, abs=2.0)
    assert first_error.value == discovered.value and 0.0 < first_error.value < 1.0
    assert learned.index == 0 and learned.colour_code == CUBE.colour_code
    assert len(learned.models.memory) == 1

    error_ticks = [(t, s) for t, s in driver.readings("error") if s.max() > 0]
    expected_field = gauss2d((100, 100), discovered.field_position, CUBE.colour_code, first_error.value)
    assert all(np.allclose(s, expected_field) for _, s in error_ticks)
    error_time = [t for t, s in driver.readings("error_time") if float(s) == 1.0]
    assert error_time == [t for t, _ in error_ticks]
    assert len(error_time) * driver.tick_ms == pytest.approx(1000.0, abs=2 * driver.tick_ms)
    dmp_ticks = [s for _, s in driver.readings("dmp_created") if s.max() > 0]
    assert all(np.array_equal(s, np.eye(20)[0]) for s in dmp_ticks)
    assert len(dmp_ticks) * driver.tick_ms == pytest.approx(1000.0, abs=2 * driver.tick_ms)

    # The error comes while the arm is still moving (back home), before end-of-action.
    moving_at_error = dict(driver.readings("ee_moving"))[error_time[0]]
    first_eoa = next(t for t, s in driver.readings("end_of_action") if float(s) == 1.0)
    assert float(moving_at_error) == 1.0 and error_time[0] < first_eoa < error_time[-1]

    # Exploitation of that goal, pushing the cube again to +x: the error of the goal's model, then training.
    weights_before = [p.detach().clone() for p in learned.models.forward.parameters()]
    cube_x, cube_y = world.object_poses()["cube"][:2]
    driver.exploit((cube_x + 0.04, cube_y), goal_cell=(37, 24), dmp_index=0)
    starts = driver.of_kind("action_start")
    assert starts[-1].detail == "exploit dmp 0"
    errors = driver.of_kind("error")
    assert len(errors) == 2 and errors[-1].field_position == learned.field_position
    assert len(learned.models.memory) == 2
    assert any(not np.array_equal(a, b.detach()) for a, b in zip(weights_before, learned.models.forward.parameters()))
    pulse = [s for t, s in driver.readings("error") if t > starts[-1].time_ms and s.max() > 0]
    assert np.allclose(pulse[0], gauss2d((100, 100), learned.field_position, CUBE.colour_code, errors[-1].value))

    # An exploitation that leaves the object where it is: no error, no training.
    driver.exploit((0.3, -0.25), goal_cell=(37, 24), dmp_index=0)
    assert len(driver.of_kind("error")) == 2 and len(learned.models.memory) == 2
    assert world.status().counters["exploitations"] == 2


def test_an_exploitation_between_goals_trains_the_nearest_within_the_exploit_tolerance(open_world):
    """Two goals a few cells apart merge into one peak midway in the architecture's fields: that peak, 4.5 cells
    from the learned goal (beyond the 3-cell match tolerance), still designates it; 7.5 cells away does not."""
    driver = open_world(objects=["cube"])
    driver.push(*push_through(CUBE_XY, (1.0, 0.0)))
    (learned,) = driver.world.learned_goals
    assert learned.field_position == pytest.approx(37.5, abs=1.0)
    cube_x, cube_y = driver.world.object_poses()["cube"][:2]
    driver.exploit((cube_x + 0.04, cube_y), goal_cell=(round(learned.field_position) - 5, 24), dmp_index=None)
    assert driver.of_kind("action_start")[-1].detail == "exploit dmp 0"
    driver.standing.update(current_goal=gauss2d((100, 100), round(learned.field_position) - 8, 24))
    driver.tick(motor_command=driver.motor_bump(cube_x + 0.04, cube_y))
    driver.idle(200)
    assert driver.world.status().counters["rejected_poses"] == 1


def test_an_exploit_pose_without_a_learned_goal_is_rejected(open_world):
    driver = open_world(objects=["cube"])
    driver.standing.update(exploit=np.array(1.0))
    driver.tick(motor_command=driver.motor_bump(0.45, 0.1))
    driver.idle(200)
    assert not driver.of_kind("action_start")
    assert driver.world.status().counters["rejected_poses"] == 1


def test_motor_peaks_in_row_or_column_zero_are_never_sent(open_world):
    driver = open_world(objects=["cube"])
    driver.standing.update(explore=np.array(1.0))
    for row, col in ((0, 40), (40, 0), (0, 60), (60, 0)):
        driver.tick(motor_command=gauss2d((100, 100), row, col))
        driver.tick()
    driver.idle(200)
    assert not driver.of_kind("action_start")


def test_the_ball_respawns_at_any_time(open_world):
    driver = open_world(objects=["ball"])
    driver.world.scene.place("ball", (0.8, 0.1))
    driver.tick()
    (respawn,) = driver.of_kind("respawn")
    assert respawn.object == "ball"
    rule = paper_object("ball").respawn
    assert driver.world.object_poses()["ball"][:2] == pytest.approx(rule.respawn_xy, abs=1e-3)
    assert driver.world.status().counters["respawns"] == 1


def test_the_cube_respawns_only_after_an_action(open_world):
    driver = open_world(objects=["cube"])
    driver.world.scene.place("cube", (0.65, 0.1))
    driver.idle(500)
    assert not driver.of_kind("respawn")
    assert driver.world.object_poses()["cube"][:2] == pytest.approx((0.65, 0.1), abs=1e-3)

    driver.push((0.3, -0.2), (0.4, -0.2))  # in empty space
    (end,) = driver.of_kind("action_end")
    (respawn,) = driver.of_kind("respawn")
    assert end.time_ms <= respawn.time_ms < end.time_ms + driver.world.config.end_of_action_ms
    assert driver.world.object_poses()["cube"][:2] == pytest.approx(CUBE.respawn.respawn_xy, abs=1e-3)


def test_objects_appear_on_their_introduction_schedule(open_world):
    driver = open_world(objects=["cube", "ball"], introductions=[(400.0, "ball")])
    assert np.isnan(driver.world.object_poses()["ball"]).all()
    assert np.allclose(driver.world.sense()["visible_objects"], gauss1d(100, 24))
    driver.idle(600)
    (introduced,) = [e for e in driver.of_kind("object_introduced") if e.object == "ball"]
    assert introduced.time_ms == pytest.approx(400.0, abs=1000.0 / 60)
    assert driver.world.object_poses()["ball"][:2] == pytest.approx(paper_object("ball").spawn_xy, abs=1e-3)
    assert np.allclose(driver.world.sense()["visible_objects"], gauss1d(100, 24) + gauss1d(100, 80))


def test_object_position_follows_the_object_decision(open_world):
    driver = open_world(objects=["cube"])
    driver.tick(object_decision=gauss1d(100, 24))
    field = driver.world.sense()["object_position"]
    x, y = driver.world.object_poses()["cube"][:2]  # resting near (0.45, 0.0), i.e. row 50, col 50
    row, col = driver.world.config.workspace.cell(x, y)
    assert np.unravel_index(np.argmax(field), field.shape) == (int(row), int(col))  # truncated, as PosToField
    assert field.max() == pytest.approx(1.0)
    driver.tick(object_decision=np.zeros(100))  # no decision -> midpoint 50 -> selects colours 40..60: none here
    assert not driver.world.sense()["object_position"].any()


def assert_same_events(a: list[WorldEvent], b: list[WorldEvent]) -> None:
    """Same kinds and objects, numbers equal to 1e-6."""
    assert [(e.kind, e.object) for e in a] == [(e.kind, e.object) for e in b]
    for x, y in zip(a, b):
        assert set(x.fields) == set(y.fields) and set(x.fields) <= set(PANDA_EVENTS.field_names), (x, y)
        numbers_x = [x.time_ms, *(x.get(n) for n in PANDA_EVENTS.field_names), x.value]
        numbers_y = [y.time_ms, *(y.get(n) for n in PANDA_EVENTS.field_names), y.value]
        assert np.allclose(numbers_x, numbers_y, atol=1e-6, equal_nan=True), (x, y)


def scripted_push(open_world, seed: int, tick_ms: float = 20.0, **options):
    driver = open_world(seed=seed, tick_ms=tick_ms, **options)
    driver.push(*push_through(CUBE_XY, (0.0, 1.0)))
    driver.idle_until(8000.0)
    return driver.events, driver.world.object_poses()


def test_the_same_seed_gives_the_same_run(open_world):
    events_a, poses_a = scripted_push(open_world, seed=7, spawn_jitter=0.01)
    events_b, poses_b = scripted_push(open_world, seed=7, spawn_jitter=0.01)
    assert "goal_discovered" in [e.kind for e in events_a]
    assert_same_events(events_a, events_b)
    for name in poses_a:
        assert np.allclose(poses_a[name], poses_b[name], atol=1e-6)
    _, poses_c = scripted_push(open_world, seed=8, spawn_jitter=0.01)
    assert not np.allclose(poses_a["ball"], poses_c["ball"], atol=1e-4), "the seed should jitter the spawn poses"


def test_how_time_is_chopped_into_ticks_does_not_change_the_run(open_world):
    """The same commands at the same times with 20 ms or 10 ms ticks: the same run (the world owns the remainder)."""
    events_20, poses_20 = scripted_push(open_world, seed=0, tick_ms=20.0, objects=["cube"])
    events_10, poses_10 = scripted_push(open_world, seed=0, tick_ms=10.0, objects=["cube"])
    assert_same_events(events_20, events_10)
    assert np.allclose(poses_20["cube"], poses_10["cube"], atol=1e-6)


def test_a_physics_failure_raises_world_error(open_world):
    driver = open_world(objects=["cube"])
    driver.idle(100)
    pybullet.disconnect(physicsClientId=driver.world.scene.client.id)
    with pytest.raises(WorldError, match="disconnected"):
        driver.world.advance(20.0)
    assert [e.kind for e in driver.world.drain_events()] == ["failure"]
    with pytest.raises(WorldError):
        driver.world.sense()
    driver.world.close()
    driver.world.close()


def test_scene_state_can_be_saved_and_restored(open_world):
    driver = open_world(objects=["cube"])
    scene = driver.world.scene
    state = scene.save_state()
    before = driver.world.object_poses()["cube"]
    scene.place("cube", (0.3, 0.2))
    scene.restore_state(state, present=["cube"])
    assert np.allclose(driver.world.object_poses()["cube"], before)


def test_camera_perception_gives_the_same_goal_as_ground_truth(open_world):
    driver = open_world(objects=["cube"], perception="camera", camera={"width": 640, "height": 360})
    driver.push(*push_through(CUBE_XY, (1.0, 0.0)))
    (perceived,) = driver.of_kind("goal_perceived")
    assert perceived.field_position == pytest.approx(37.5, abs=2.0)
    assert math.isclose(driver.world.status().counters["goals_discovered"], 1.0)


def _counting_steps(world) -> list[int]:
    count = [0]
    step = world.scene.step

    def counted() -> None:
        count[0] += 1
        step()

    world.scene.step = counted
    return count


def test_a_world_at_rest_sleeps_and_an_introduction_wakes_it(open_world):
    driver = open_world(objects=["cube", "ball"], introductions=[(3000.0, "ball")])
    steps = _counting_steps(driver.world)
    driver.idle(2000)
    awake = steps[0]
    assert awake < 0.75 * 2.0 * driver.world.config.physics_hz  # asleep after rest_ms (1 s) at rest
    cube = driver.world.object_poses()["cube"].copy()
    driver.idle(900)
    assert steps[0] == awake  # asleep: no physics step, nothing moves
    assert np.array_equal(driver.world.object_poses()["cube"], cube)
    driver.idle(600)  # the ball arrives at 3 s: the world wakes and the ball settles on the table
    assert steps[0] > awake
    assert driver.world.object_poses()["ball"][2] == pytest.approx(paper_object("ball").dimensions[0], abs=0.005)  # on the table


def test_a_sleeping_world_keeps_the_awake_worlds_clock(open_world):
    """Asleep, ``advance`` skips whole ticks at once: the introduction lands on the same control update as in a world
    that never sleeps, and the next tick's physics starts on the same step, whatever the tick length."""
    seen = set()
    for sleep in (True, False):
        for tick_ms in (20.0, 7.0):
            driver = open_world(objects=["cube", "ball"], introductions=[(3001.0, "ball")], sleep_at_rest=sleep, tick_ms=tick_ms)
            steps = _counting_steps(driver.world)
            driver.idle(3500)
            (introduced,) = [e for e in driver.events if e.kind == "object_introduced" and e.object == "ball"]
            seen.add((introduced.time_ms, driver.world._step))
            if sleep:
                assert steps[0] < 3500 * 240 / 1000 - 100  # it did sleep before the ball came
    assert len(seen) == 1, seen
    ((time_ms, step),) = seen
    assert time_ms == pytest.approx(724 * 1000.0 / 240) and step == 3500 * 240 // 1000  # the first control update after 3001 ms: step 724


def test_an_action_wakes_a_sleeping_world_and_pushes_as_an_awake_one(open_world):
    results = []
    for sleep in (True, False):
        driver = open_world(objects=["cube"], sleep_at_rest=sleep)
        steps = _counting_steps(driver.world)
        driver.idle(3000)  # long enough to fall asleep
        before = steps[0]
        for pose in push_through(paper_object("cube").spawn_xy, (1.0, 0.0)):
            driver.tick(motor_command=driver.motor_bump(*pose), explore=np.array(1.0), exploit=np.array(0.0))
        driver.until(lambda s: float(s["ee_moving"]) == 0.0 and driver.world._action is None)
        results.append((driver.world.object_poses()["cube"][:2].copy(), steps[0] - before, before))
    (slept_xy, slept_pushing, slept_idle), (awake_xy, awake_pushing, awake_idle) = results
    assert slept_idle < awake_idle == round(3000 * 240 / 1000)  # the sleeping world skipped idle physics
    assert slept_pushing > 0  # and woke to push
    assert slept_xy == pytest.approx(awake_xy, abs=0.01)  # to the same place (the cube had settled either way)
