"""Metrics from recordings: probe statistics and thresholds, world events (Panda-like and a real replay run)."""

from __future__ import annotations

import json

import numpy as np

from dfc.adapters.world import WorldEvent
from dfc.runtime.recording import Recorder
from dfc.sweep import Metric, compute_metrics, load_sweep, run_sweep
from sim.events import PANDA_EVENTS as PANDA_SCHEMA
from sweep_helpers import CURIOSITY, write

PANDA_EVENTS = [  # what sim/panda.py emits: action_start details say explore / exploit dmp N
    WorldEvent(0.0, "object_introduced", object="cube"),
    WorldEvent(100.0, "action_start", detail="explore"),
    WorldEvent(2400.0, "goal_perceived", object="cube"),
    WorldEvent(2400.0, "goal_discovered", object="cube", value=0.6),
    WorldEvent(2400.0, "error", object="cube", value=0.6),
    WorldEvent(2650.0, "action_end", detail="explore"),
    WorldEvent(3000.0, "action_start", detail="explore"),
    WorldEvent(4200.0, "goal_discovered", object="ball", value=0.4),
    WorldEvent(4500.0, "action_end", detail="explore"),
    WorldEvent(5000.0, "action_start", detail="exploit dmp 0"),
    WorldEvent(6000.0, "respawn", object="ball"),
    WorldEvent(7000.0, "goal_discovered", object="cube", value=0.3),
]


def recording(tmp_path):
    path = tmp_path / "r.h5"
    rec = Recorder(path, {"seed": 1}, {"node": (), "field": (3,)}, events=PANDA_SCHEMA)
    rec.world_events(PANDA_EVENTS)
    for step in range(1, 11):  # node: 0.1 .. 1.0 then back to 0.2 at the last step; field: a bump at cell 1
        node = step / 10 if step < 10 else 0.2
        rec.record(step * 20.0, {"node": np.array(node), "field": np.array([0.0, step, 0.5 * step])})
    rec.close()
    return path


def test_probe_statistics_and_thresholds(tmp_path):
    path = recording(tmp_path)
    metrics = {
        "final": Metric(probe="node", stat="final"), "mean": Metric(probe="node", stat="mean"), "peak": Metric(probe="node", stat="max"),
        "low": Metric(probe="node", stat="min"), "on": Metric(probe="node", above=0.45), "off": Metric(probe="node", last_above=0.45),
        "never": Metric(probe="node", above=5.0), "field_max": Metric(probe="field", stat="max"),
        "field_sum_final": Metric(probe="field", stat="final", cells="sum"), "field_on": Metric(probe="field", above=4.0, cells="mean"),
    }
    values = compute_metrics(path, metrics)
    assert values["final"] == 0.2 and values["peak"] == 0.9 and values["low"] == 0.1
    assert values["mean"] == np.mean([s / 10 for s in range(1, 10)] + [0.2])
    assert values["on"] == 0.1 and values["off"] == 0.18  # first step above: t = 100 ms; last: 180 ms
    assert values["never"] is None
    assert values["field_max"] == 10.0 and values["field_sum_final"] == 15.0
    assert values["field_on"] == 0.18  # mean over cells (1.5 * step / 3 > 4) from step 9


def test_world_metrics_count_events_and_time_the_first_exploitation(tmp_path):
    path = recording(tmp_path)
    metrics = {
        "goals": Metric(world="goals_discovered"), "actions": Metric(world="actions"), "first_goal": Metric(world="first_discovery"),
        "exploit_s": Metric(world="first_exploitation"), "events": Metric(world="events"), "errors": Metric(event="error"),
        "cube_goals": Metric(world="goals_discovered", object="cube"), "ball_first": Metric(world="first_discovery", object="ball"),
        "cylinder_goals": Metric(world="goals_discovered", object="cylinder"),
        "exploring_goals": Metric(world="goals_discovered", until="first_exploitation"), "early_goals": Metric(world="goals_discovered", until="3 s"),
        "early_events": Metric(world="events", until="2.4 s"),
    }
    values = compute_metrics(path, metrics)
    assert values["goals"] == 3 and values["actions"] == 2 and values["errors"] == 1
    assert values["first_goal"] == 2.4 and values["exploit_s"] == 5.0
    assert values["cube_goals"] == 2 and values["ball_first"] == 4.2 and values["cylinder_goals"] == 0
    assert values["exploring_goals"] == 2 and values["early_goals"] == 1  # before 5 s and before 3 s
    assert values["early_events.action_start"] == 1 and values["early_events.goal_discovered"] == 0  # strictly before 2.4 s
    assert {k: values[f"events.{k}"] for k in PANDA_SCHEMA.all_kinds} == {
        "action_start": 3, "action_end": 2, "goal_discovered": 3, "goal_perceived": 1, "error": 1, "respawn": 1, "object_introduced": 1, "failure": 0,
    }


def test_a_replay_world_sweep_summarises_the_world_events(tmp_path):
    """The curiosity architecture on the replay world: two scripted goals found while exploring."""
    script = write(tmp_path / "script.yaml", """
        action_period: 2 s
        action_duration: 1 s
        objects: [{colour: 24}]
        discoveries:
          - {exploration: 1, colour: 24, goal: 87, error: 0.6}
          - {exploration: 2, colour: 24, goal: 37, error: 0.5}
    """)
    spec = write(tmp_path / "replay.yaml", f"""
        architecture: {CURIOSITY}
        presets: [baseline]
        duration: 4 s
        world: replay
        options: {{script: {script.name}}}
        probes: [explore]
        every: 5
    """)
    out = tmp_path / "out"
    (row,) = run_sweep(load_sweep(spec), out, workers=1).rows
    done = json.loads((out / "p000-seed1" / "done.json").read_text())
    assert row["status"] == "done" and row["steps"] == 200
    assert row["goals_discovered"] == done["world"]["goals_discovered"] == 2  # the events agree with the world's counter
    assert row["actions"] == done["world"]["actions"] == 2
    assert row["events.goal_discovered"] == 2 and row["events.error"] == 2 and row["events.action_start"] == 3  # at 0, 2 and 4 s
    assert row["first_exploitation_s"] is None  # the replay world does not tag its actions; see docs/sweep.md
