"""A real PyBullet failure in the middle of a closed-loop run: ``error:``, exit code 1, the recording kept.

The world is the real Panda world whose physics server is disconnected during the first action
(``panda_losing_server.py``); the run is the session's 600 s cube run (same preset, seed and probes) up to
there, so the kept recording must be exactly that run's first steps and events.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from adapters_helpers import DT_MS, PANDA_BINDINGS, ROOT, Run, cube_run_command, dfc, load_run, step_at

pytestmark = pytest.mark.slow

LOSING_WORLD = Path(__file__).with_name("panda_losing_server.py")


@pytest.fixture(scope="module")
def failed_run(cube_run: Run, tmp_path_factory: pytest.TempPathFactory) -> tuple[Run, int]:
    """The cube run again, with the physics server gone 1 s into its first action; returns (run, failing step)."""
    first_action = cube_run.of_kind("action_start")[0]
    disconnect_at_ms = DT_MS * math.ceil((first_action.time_ms + 1000.0) / DT_MS)
    tmp = tmp_path_factory.mktemp("failure")
    bindings = tmp / "losing.yaml"
    world = f"{LOSING_WORLD.relative_to(ROOT)}:make_world"
    bindings.write_text(PANDA_BINDINGS.read_text().replace("world: panda", f"world: {LOSING_WORLD}:make_world"))
    record = tmp / "failed.h5"
    command = cube_run_command(record, disconnect_at_ms / 1000.0 + 10.0, "--bindings", bindings, "--world-option", f"disconnect_at_ms={disconnect_at_ms:g}")
    command[command.index("panda")] = world
    result = dfc(*command)
    return load_run(result.returncode, result.stderr, 0.0, record), round(disconnect_at_ms / DT_MS)


def test_the_run_stops_with_a_clear_error_and_exit_code_1(failed_run):
    run, failing = failed_run
    assert run.returncode == 1, run.stderr
    lines = run.stderr.splitlines()
    (message,) = [line for line in lines if line.startswith("error:")]
    assert message.startswith(f"error: the physics simulation (PyBullet) failed during advance() at t = {failing * DT_MS / 1000:g} s (physics server disconnected)")
    assert "Not connected to physics server" in message
    assert "internal error" not in run.stderr and "Traceback" not in run.stderr
    assert f"{failing + 1} steps" in lines[-1], "the summary line reports the steps run"


def test_every_step_up_to_the_failure_is_recorded(failed_run, cube_run: Run):
    run, failing = failed_run
    # steps 1 .. failing+1 ran (the last one's world advance failed): all of them recorded, as the full run did
    time_ms = run.recording["time"]
    assert len(time_ms) == failing + 1 and np.allclose(time_ms, DT_MS * np.arange(1, failing + 2))
    assert run.summary == {"steps": failing + 1, "wall_seconds": run.summary["wall_seconds"], "exit_code": 1}
    for name, values in run.recording["probes"].items():
        np.testing.assert_array_equal(values, cube_run.probe(name)[: failing + 1], err_msg=name)
    cube = run.recording["objects"]["cube"]  # one pose after each completed advance
    np.testing.assert_array_equal(cube, cube_run.recording["objects"]["cube"][:failing])


def test_the_world_events_so_far_and_the_failure_are_recorded(failed_run, cube_run: Run):
    run, failing = failed_run
    *before, failure = run.events
    expected = [e for e in cube_run.events if step_at(e.time_ms) <= failing]
    assert [e.key() for e in before] == [e.key() for e in expected]
    assert [e.kind for e in before][:2] == ["object_introduced", "action_start"]
    assert failure.kind == "failure" and failure.time_ms == failing * DT_MS
    assert "physics server disconnected" in failure.detail
