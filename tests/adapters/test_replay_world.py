"""The robot-free replay world on its own: what a script makes it deliver, and its events' order."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dfc.adapters.replay import make_world

SCRIPT = Path(__file__).resolve().parents[2] / "examples" / "paper" / "scripts" / "two_goals.yaml"


def _explore(world, seconds: float) -> list:
    """Drive the world as an exploring architecture would (explore on), collecting its events."""
    commands = {name: np.zeros(spec.shape) for name, spec in world.actuators.items()}
    commands["explore"] = np.array(1.0)
    events = []
    for _ in range(int(seconds * 1000 / 20)):
        world.sense()
        world.actuate(commands)
        world.advance(20.0)
        events.extend(world.drain_events())
    return events


def test_events_come_in_time_order_and_every_action_starts():
    world = make_world(SCRIPT)
    world.reset(1)
    events = _explore(world, 30.0)
    times = [e.time_ms for e in events]
    assert times == sorted(times)
    kinds = [e.kind for e in events]
    assert kinds[0] == "action_start"
    assert kinds.count("action_start") >= kinds.count("action_end") >= 5


def test_the_scripted_explorations_discover_their_goals_then_deliver_the_first_errors():
    world = make_world(SCRIPT)
    world.reset(1)
    events = _explore(world, 30.0)
    found = [e for e in events if e.kind == "goal_discovered"]
    errors = [e for e in events if e.kind == "error"]
    assert [e.get("field_position") for e in found] == [87, 37]
    assert [(e.get("field_position"), e.value) for e in errors] == [(87, 0.6), (37, 0.5)]
    for goal, error in zip(found, errors):
        assert goal.time_ms <= error.time_ms < goal.time_ms + 2500.0
