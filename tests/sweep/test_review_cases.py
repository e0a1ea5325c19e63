"""Cases a review of the sweep found: each was a wrong number, a wrong place or a traceback before."""

from __future__ import annotations

import json

import h5py
import pytest
from typer.testing import CliRunner

from dfc.cli.main import app
from dfc.lang.diagnostics import DiagnosticError
from dfc.sweep import load_sweep, run_sweep, task_for
from sweep_helpers import HABITUATION, ROOT, small_spec, write


def sweep_cli(*args: object):
    result = CliRunner().invoke(app, ["sweep", *map(str, args)])
    assert result.exception is None or isinstance(result.exception, SystemExit), result.exception
    return result


def test_grid_values_equal_in_python_are_different_runs_with_their_own_place(tmp_path):
    spec = write(tmp_path / "s.yaml", f"""
        architecture: {HABITUATION}
        grid:
          u.tau: [2, 2.0]
          world.flag: [1, true]
        duration: 20 ms
        world: {ROOT / 'examples/worlds/pointer.py'}:make_world
        bindings: {ROOT / 'examples/worlds/bindings/pointer.yaml'}
    """)
    sweep = load_sweep(spec)
    runs = sweep.runs()
    assert [dict(r.positions) for r in runs] == [{"u.tau": 0, "world.flag": 0}, {"u.tau": 0, "world.flag": 1}, {"u.tau": 1, "world.flag": 0}, {"u.tau": 1, "world.flag": 1}]
    tasks = [task_for(sweep, r, tmp_path / "out") for r in runs]
    assert [t.job.world_options["flag"] for t in tasks] == [1, True, 1, True]
    assert [t.job.world_options["flag"] is True for t in tasks] == [False, True, False, True]
    assert [p for t in tasks for p in t.places.values()] == [f"{spec}:3:11", f"{spec}:3:11", f"{spec}:3:14", f"{spec}:3:14"]


def test_a_probe_with_an_unknown_output_fails_at_its_line(tmp_path):
    spec = write(tmp_path / "s.yaml", f"""
        architecture: {HABITUATION}
        duration: 100 ms
        probes: [u, "u:bogus"]
    """)
    (row,) = run_sweep(load_sweep(spec), tmp_path / "out", workers=1).rows
    assert row["status"] == "failed"
    assert f"{spec}:3:13: error: probe `u:bogus`" in row["message"] and "no output `bogus`" in row["message"]


def test_a_field_probe_with_nothing_recorded_gives_an_empty_metric(tmp_path):
    spec = write(tmp_path / "s.yaml", f"""
        architecture: {HABITUATION}
        duration: 100 ms
        every: 50
        probes: [u]
        metrics: {{u_max: {{probe: u, stat: max}}}}
    """)
    (row,) = run_sweep(load_sweep(spec), tmp_path / "out", workers=1).rows
    assert row["status"] == "done" and row["u_max"] is None


def test_a_new_metric_without_its_probe_leaves_the_other_metrics_alone(tmp_path):
    spec = small_spec(tmp_path / "small.yaml")
    out = tmp_path / "out"
    before = run_sweep(load_sweep(spec), out, workers=1).rows
    spec.write_text(spec.read_text() + "  t_max: {probe: trace, stat: max}\n")
    result = sweep_cli(spec, "--out", out, "-j", "1")
    assert result.exit_code == 0
    rows = json.loads((out / "summary.json").read_text())["rows"]
    for old, new in zip(before, rows):
        assert new["u_max"] == old["u_max"] and new["u_on_s"] == old["u_on_s"] and new["t_max"] is None
        assert "probe `trace` is not in the recording" in new["message"] and "--force" in new["message"]
    assert "probe `trace` is not in the recording" in result.output


@pytest.mark.parametrize("name", ["status", "steps", "seed", "message"])
def test_a_metric_named_like_a_column_is_refused(tmp_path, name):
    spec = small_spec(tmp_path / "small.yaml")
    spec.write_text(spec.read_text() + f"  {name}: {{probe: u, stat: max}}\n")
    with pytest.raises(DiagnosticError) as info:
        load_sweep(spec)
    (error,) = info.value.diagnostics.errors
    assert f"metric `{name}` has the name of a summary column" in error.message and error.location.line == 13


def test_an_output_directory_that_is_a_file_is_named_as_such(tmp_path):
    spec = small_spec(tmp_path / "small.yaml")
    (tmp_path / "afile").write_text("")
    result = sweep_cli(spec, "--out", tmp_path / "afile", "-j", "1")
    assert result.exit_code == 1
    assert "cannot write the sweep's outputs" in result.output and "Dask" not in result.output


def test_a_world_whose_close_fails_still_closes_the_recording(tmp_path):
    world = write(tmp_path / "badworld.py", f"""
        import sys
        sys.path.insert(0, {str(ROOT / 'examples/worlds')!r})
        from pointer import PointerWorld
        from dfc.adapters.world import WorldError

        class Bad(PointerWorld):
            def close(self):
                super().close()
                raise WorldError("physics server lost on disconnect")

        def make_world(period_ms=2000.0):
            return Bad(float(period_ms))
    """)
    bindings = (ROOT / "examples/worlds/bindings/pointer.yaml").read_text().replace("../pointer.py:make_world", "badworld.py:make_world")
    (tmp_path / "bindings.yaml").write_text(bindings)
    spec = write(tmp_path / "s.yaml", f"""
        architecture: {ROOT / 'examples/worlds/pointer.yaml'}
        duration: 1 s
        world: {world.name}:make_world
        bindings: bindings.yaml
    """)
    (row,) = run_sweep(load_sweep(spec), tmp_path / "out", workers=1).rows
    assert row["status"] == "failed" and row["steps"] == 50, row
    assert "closing the world failed: WorldError: physics server lost" in row["message"] and "a bug in dfc" not in row["message"]
    with h5py.File(tmp_path / "out" / "p000-seed1" / "run.h5", "r") as f:
        assert json.loads(f.attrs["summary"])["steps"] == 50 and len(f["time"]) == 50
