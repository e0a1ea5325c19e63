"""Your own world: the example of docs/adapters.md (examples/worlds/pointer.py) through ``dfc run``, and what a
world that breaks mid-run gives (``error:``, exit code 1, the recording and the events so far kept)."""

from __future__ import annotations

import json

import h5py
import numpy as np
import pytest

from adapters_helpers import DT_MS, ROOT, dfc, load_run

from dfc.runtime.events import recorded_schema

POINTER = ROOT / "examples/worlds/pointer.yaml"
POINTER_WORLD = ROOT / "examples/worlds/pointer.py"


def test_the_example_world_runs_with_dfc_run(tmp_path):
    record = tmp_path / "pointer.h5"
    # the documented command: a world file, its bindings found next to the architecture (bindings/pointer.yaml)
    result = dfc("run", POINTER.relative_to(ROOT), "--world", f"{POINTER_WORLD.relative_to(ROOT)}:make_world", "--duration", "20s", "--seed", "1", "--record", record)
    assert result.returncode == 0, result.stderr
    assert "1000 steps (20 s simulated)" in result.stderr and "10 jumps, 10 hits" in result.stderr
    run = load_run(result.returncode, result.stderr, 0.0, record)
    assert [e.kind for e in run.events[:3]] == ["object_introduced", "error", "respawn"]
    with h5py.File(record, "r") as f:  # the world's own event schema, stored with its events: its one field, not the Panda's
        schema = recorded_schema(f["world/events"])
    assert [x.name for x in schema.fields] == ["field_position"] and "respawn" in schema.kinds
    errors, jumps = run.of_kind("error"), run.of_kind("respawn")
    assert [e.time_ms for e in errors] == [e.time_ms for e in jumps] == [2000.0 * i for i in range(1, 11)]
    assert all(e.value <= 2.0 for e in errors), [(e.time_ms, e.detail) for e in errors]  # the field found the light
    lights = [run.events[0].field_position] + [e.field_position for e in jumps]
    assert len(set(lights)) > 5, "the light moves to cells drawn from the seed"
    # the architecture's output points at the light: the recorded `pointer` probe peaks at the light's cell
    pointer, light = run.probe("pointer"), run.probe("light")
    for i, cell in enumerate(lights[:-1]):
        row = int(2000.0 * (i + 1) / DT_MS) - 1  # the last step before the jump
        assert abs(int(np.argmax(pointer[row])) - cell) <= 2 and int(np.argmax(light[row])) == cell
    poses = run.recording["objects"]["light"]
    assert poses.shape == (1000, 7) and np.allclose(poses[-1], [lights[-1] / 100, 0, 0, 0, 0, 0, 1])
    assert json.loads(run.recording["attrs"]["summary"])["exit_code"] == 0


BROKEN_WORLDS = {
    "raises": ('''
    def advance(self, dt_ms):
        if self.time_ms >= 3000.0:
            raise RuntimeError("the lamp driver crashed")
        super().advance(dt_ms)
''', "error: the `{world}` world failed in advance() at t = 3 s: RuntimeError: the lamp driver crashed", 151, 150),
    "gives a wrong shape": ('''
    def sense(self):
        return {"light": np.zeros(50) if self.time_ms >= 3000.0 else pointer.bump(self.light)}
''', "error: the `{world}` world's sensor `light` gave a float64 array of shape [50] at t = 3 s; it declares shape [100] of real numbers", 150, 150),
}


@pytest.mark.parametrize("case", list(BROKEN_WORLDS))
def test_a_world_that_breaks_mid_run_stops_it_with_an_error_and_keeps_the_recording(case, tmp_path):
    method, message, steps, poses = BROKEN_WORLDS[case]
    world_file = tmp_path / "broken.py"
    world_file.write_text(f'''
import importlib.util
import h5py
import numpy as np
spec = importlib.util.spec_from_file_location("pointer_example", {str(POINTER_WORLD)!r})
pointer = importlib.util.module_from_spec(spec)
spec.loader.exec_module(pointer)

class Broken(pointer.PointerWorld):
{method}

def make_world(**options):
    return Broken(**options)
''')
    bindings = tmp_path / "broken.yaml"
    bindings.write_text((ROOT / "examples/worlds/bindings/pointer.yaml").read_text().replace("../pointer.py:make_world", "broken.py:make_world"))
    record = tmp_path / "broken.h5"
    world = f"{world_file}:make_world"
    result = dfc("run", POINTER, "--world", world, "--bindings", bindings, "--duration", "10s", "--record", record)
    assert result.returncode == 1, result.stderr
    message = message.format(world="broken.py:make_world")  # the world as its bindings file names it
    assert message in result.stderr.splitlines()
    assert "internal error" not in result.stderr and "Traceback" not in result.stderr
    run = load_run(result.returncode, result.stderr, 0.0, record)
    assert len(run.recording["time"]) == steps and run.summary["steps"] == steps and run.summary["exit_code"] == 1
    assert len(run.recording["objects"]["light"]) == poses
    *before, failure = run.events
    assert [e.kind for e in before] == ["object_introduced", "error", "respawn"]  # the jump at 2 s
    assert failure.kind == "failure" and failure.time_ms == 3000.0 and failure.detail == message.removeprefix("error: ")
