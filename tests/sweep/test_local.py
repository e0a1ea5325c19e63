"""Local sweeps (in-process and a process pool): outputs, the same recording as `dfc run`, resumption,
failures, --dry-run and a real SIGINT."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from typer.testing import CliRunner

from dfc.cli.main import app
from dfc.runtime.recording import read_recording
from dfc.sweep import StaleRuns, load_sweep, run_sweep
from sweep_helpers import HABITUATION, ROOT, write

DFC = [sys.executable, "-m", "dfc.cli.main"]


def sweep_cli(*args: object):
    """`dfc sweep ...` in this process (the command, not a library call)."""
    result = CliRunner().invoke(app, ["sweep", *map(str, args)])
    assert result.exception is None or isinstance(result.exception, SystemExit), result.exception
    return result


def dfc(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    result = subprocess.run(DFC + [str(a) for a in args], capture_output=True, text=True, cwd=cwd)
    assert "Traceback" not in result.stderr, result.stderr
    return result


def mtimes(out: Path) -> dict[str, int]:
    return {str(p.relative_to(out)): p.stat().st_mtime_ns for p in sorted(out.glob("p*/*"))}


def without_wall(rows: list[dict]) -> list[dict]:
    return [{k: v for k, v in row.items() if k != "wall_s"} for row in rows]


def test_a_local_sweep_writes_every_run_and_the_summary(small_spec, tmp_path):
    out = tmp_path / "out"
    result = run_sweep(load_sweep(small_spec), out, workers=2)
    ids = ["p000-seed1", "p000-seed2", "p001-seed1", "p001-seed2"]
    assert result.ran == 4 and result.skipped == 0 and not result.failed
    assert sorted(p.name for p in out.iterdir()) == sorted(ids + ["manifest.json", "summary.csv", "summary.json"])
    for run_id in ids:
        done = json.loads((out / run_id / "done.json").read_text())
        assert done["status"] == "done" and done["steps"] == 100 and done["run"] == run_id
        assert done["worker"].split(":")[1] != str(os.getpid())  # ran in a worker process
        recording = read_recording(out / run_id / "run.h5")
        u, t = recording["probes"]["u"], recording["time"] / 1000.0
        assert done["metrics"]["u_max"] == pytest.approx(float(u.max()), rel=0, abs=0)
        assert done["metrics"]["u_mean"] == float(np.mean(u.mean(axis=1)))
        assert done["metrics"]["u_on_s"] == float(t[np.argmax(u.max(axis=1) > 0.5)])
        assert done["metrics"]["u_last_s"] == float(t[np.flatnonzero(u.max(axis=1) > 0.5)[-1]])
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["runs"]["p001-seed2"] == {"point": 1, "values": {"trace.tau_build": "4 s"}, "seed": 2}
    with (out / "summary.csv").open() as stream:
        table = list(csv.DictReader(stream))
    assert [r["run"] for r in table] == ids and [r["trace.tau_build"] for r in table] == ["1 s", "1 s", "4 s", "4 s"]
    assert list(table[0]) == ["run", "status", "trace.tau_build", "seed", "steps", "wall_s", "u_max", "u_mean", "u_on_s", "u_last_s", "message"]
    rows = json.loads((out / "summary.json").read_text())["rows"]
    assert [float(r["u_max"]) for r in table] == [r["u_max"] for r in rows] == [r["u_max"] for r in result.rows]
    # a faster habituation (tau_build 1 s) ends the peak earlier than a slow one (4 s)
    assert rows[0]["u_last_s"] < rows[2]["u_last_s"]


def test_a_run_records_what_dfc_run_records(small_spec, tmp_path):
    out = tmp_path / "out"
    run_sweep(load_sweep(small_spec), out, workers=1, only=["p000-seed1"])
    reference = tmp_path / "run.h5"
    done = dfc("run", HABITUATION, "-p", "trace.tau_build=1 s", "--seed", "1", "--duration", "2s", "--probe", "u", "--record", reference, "-q")
    assert done.returncode == 0, done.stderr
    ours, theirs = read_recording(out / "p000-seed1" / "run.h5"), read_recording(reference)
    assert np.array_equal(ours["probes"]["u"], theirs["probes"]["u"]) and np.array_equal(ours["time"], theirs["time"])
    assert set(ours["attrs"]) == set(theirs["attrs"])
    for key in ("architecture_sha256", "seed", "seeds", "dt_ms", "dtype", "parameters"):
        assert ours["attrs"][key] == theirs["attrs"][key], key
    with h5py.File(out / "p000-seed1" / "run.h5") as f:
        assert set(f) == {"time", "probes", "world"} and json.loads(f.attrs["summary"])["exit_code"] == 0


def test_rerunning_skips_complete_runs_and_redoes_interrupted_ones(small_spec, tmp_path):
    out = tmp_path / "out"
    sweep = load_sweep(small_spec)
    first = run_sweep(sweep, out, workers=1)
    before = mtimes(out)
    again = run_sweep(sweep, out, workers=1)
    assert again.ran == 0 and again.skipped == 4 and mtimes(out) == before
    assert again.rows == first.rows
    (out / "p000-seed2" / "done.json").unlink()  # killed before done.json
    with (out / "p001-seed1" / "run.h5").open("r+b") as f:  # killed while writing the recording
        f.truncate(1000)
    text = (out / "p001-seed2" / "done.json").read_text()
    (out / "p001-seed2" / "done.json").write_text(text[: len(text) // 2])  # a torn done.json
    time.sleep(0.01)
    resumed = run_sweep(sweep, out, workers=1)
    assert resumed.ran == 3 and resumed.skipped == 1
    after = mtimes(out)
    assert {k: v for k, v in after.items() if k.startswith("p000-seed1/")} == {k: v for k, v in before.items() if k.startswith("p000-seed1/")}
    assert all(after[k] != before[k] for k in before if not k.startswith("p000-seed1/"))
    assert without_wall(resumed.rows) == without_wall(first.rows)  # the same seeds, the same numbers


def test_other_settings_in_the_output_are_refused_unless_forced(small_spec, tmp_path):
    out = tmp_path / "out"
    run_sweep(load_sweep(small_spec), out, workers=1)
    small_spec.write_text(small_spec.read_text().replace("duration: 2 s", "duration: 1 s"))
    changed = load_sweep(small_spec)
    before = mtimes(out)
    with pytest.raises(StaleRuns, match=r"holds run\(s\) p000-seed1, p000-seed2, p001-seed1, p001-seed2 recorded with other settings .* use --force"):
        run_sweep(changed, out, workers=1)
    assert mtimes(out) == before  # nothing recorded is lost
    forced = run_sweep(changed, out, workers=1, force=True)
    assert forced.ran == 4 and {r["steps"] for r in forced.rows} == {50}


def test_the_logistics_form_is_a_setting_and_old_runs_count_as_tanh(small_spec, tmp_path, monkeypatch):
    """Runs made with one form of the logistic are stale for a sweep in the other (their numbers differ at the
    rounding level); a record without the key (made before it was a setting) was made with tanh."""
    out = tmp_path / "out"
    monkeypatch.delenv("DFC_SIGMOID", raising=False)
    sweep = load_sweep(small_spec)
    run_sweep(sweep, out, workers=1)
    with pytest.raises(StaleRuns, match="recorded with other settings"):
        monkeypatch.setenv("DFC_SIGMOID", "tanh")
        run_sweep(load_sweep(small_spec), out, workers=1)
    monkeypatch.delenv("DFC_SIGMOID")
    for done in out.glob("*/done.json"):  # as a run recorded before stop 17 reads
        record = json.loads(done.read_text())
        assert record["settings"].pop("sigmoid_form") == "exp"
        done.write_text(json.dumps(record))
    with pytest.raises(StaleRuns):
        run_sweep(load_sweep(small_spec), out, workers=1)
    monkeypatch.setenv("DFC_SIGMOID", "tanh")
    assert run_sweep(load_sweep(small_spec), out, workers=1).ran == 0  # tanh: the old runs are this sweep's


def test_the_philox_transforms_version_is_a_setting_and_old_philox_runs_count_as_version_1(small_spec, tmp_path):
    """philox's numbers changed with its transform (dfc/semantics/philox.py VERSION): a philox run recorded
    without the version drew version 1's numbers and is stale for this sweep; a pool sweep carries no version."""
    from dfc.semantics import philox

    out = tmp_path / "out"
    run_sweep(load_sweep(small_spec), out, workers=1)
    for done in out.glob("*/done.json"):
        record = json.loads(done.read_text())
        assert record["settings"]["philox_version"] == philox.VERSION == 2
        with h5py.File(done.parent / "run.h5", "r") as f:
            assert f.attrs["philox_version"] == philox.VERSION
        record["settings"].pop("philox_version")  # as a run recorded before the version was a setting reads
        done.write_text(json.dumps(record))
    with pytest.raises(StaleRuns, match="recorded with other settings"):
        run_sweep(load_sweep(small_spec), out, workers=1)
    pool = small_spec.with_name("pool.yaml")
    pool.write_text(small_spec.read_text() + "noise: pool\n")
    run_sweep(load_sweep(pool), tmp_path / "pool", workers=1)
    assert all("philox_version" not in json.loads(d.read_text())["settings"] for d in (tmp_path / "pool").glob("*/done.json"))


def test_new_metrics_are_computed_from_the_recordings_without_rerunning(small_spec, tmp_path):
    out = tmp_path / "out"
    run_sweep(load_sweep(small_spec), out, workers=1)
    before = mtimes(out)
    small_spec.write_text(small_spec.read_text() + "  u_final: {probe: u, stat: final, cells: sum}\n")
    result = run_sweep(load_sweep(small_spec), out, workers=1)
    assert result.ran == 0 and mtimes(out) == before
    u = read_recording(out / "p001-seed2" / "run.h5")["probes"]["u"]
    assert result.rows[3]["u_final"] == float(u[-1].sum())


def test_a_failing_run_is_reported_and_the_others_complete(tmp_path):
    arch = write(tmp_path / "boom.yaml", """
        name: boom
        dt: 20 ms
        elements:
          runaway: {kind: field, shape: [5], tau: 100 ms, resting_level: 1, sigmoid: {kind: linear, factor: 30}}
        couplings: [{from: runaway, to: runaway}]
    """)
    spec = write(tmp_path / "boom_sweep.yaml", f"""
        architecture: {arch.name}
        grid:
          runaway.sigmoid.factor: [0.5, 30, fast]
        duration: 20 s
    """)
    out = tmp_path / "out"
    result = sweep_cli(spec, "--out", out, "-j", "1")
    assert result.exit_code == 1
    failure = result.stderr.split("p001-seed1 failed:\n    ")[1].splitlines()[0]
    assert failure.startswith(f"{arch.resolve()}: error: non-finite value in `runaway"), failure  # the architecture's error
    assert f"p002-seed1 failed:\n    {spec}:3:37: error: element `runaway`: `factor`: must be a valid number" in result.stderr
    assert "boom_sweep: 3 runs, 1 done (0 already complete), 2 failed" in result.stderr
    rows = json.loads((out / "summary.json").read_text())["rows"]
    assert [r["status"] for r in rows] == ["done", "failed", "failed"]
    assert rows[0]["steps"] == 1000 and 0 < rows[1]["steps"] < 1000 and rows[2]["steps"] == 0
    assert "non-finite" in json.loads((out / "p001-seed1" / "failed.json").read_text())["message"]
    assert len(read_recording(out / "p001-seed1" / "run.h5")["time"]) > 0  # what was recorded before is kept
    again = sweep_cli(spec, "--out", out, "-j", "1")  # failed runs are tried again, the done one is not
    assert again.exit_code == 1 and "1 run already complete, skipped" in again.stderr
    assert "[2/2] p002-seed1 failed" in again.stderr


def test_dry_run_lists_the_runs_and_runs_nothing(small_spec, tmp_path):
    out = tmp_path / "out"
    listed = sweep_cli(small_spec, "--out", out, "--dry-run")
    assert listed.exit_code == 0 and not out.exists()
    lines = listed.stdout.splitlines()
    assert lines[1].split() == ["run", "state", "trace.tau_build", "seed"]
    assert [line.split()[:2] for line in lines[2:6]] == [["p000-seed1", "todo"], ["p000-seed2", "todo"], ["p001-seed1", "todo"], ["p001-seed2", "todo"]]
    assert lines[-1] == "4 runs: 0 complete, 4 to run"
    run_sweep(load_sweep(small_spec), out, workers=1, only=["p001-*"])
    listed = sweep_cli(small_spec, "--out", out, "--dry-run")
    assert [line.split()[1] for line in listed.stdout.splitlines()[2:6]] == ["todo", "todo", "done", "done"]
    assert listed.stdout.splitlines()[-1] == "4 runs: 2 complete, 2 to run"


def test_sigint_stops_the_sweep_and_the_interrupted_run_is_redone(tmp_path):
    # 900 s simulated take ~8 s here: long enough that seed 2 is still running when SIGINT arrives (at 60 s it
    # finished within the 0.3 s wait on a fast CI machine).
    spec = write(tmp_path / "long.yaml", f"""
        architecture: {ROOT / "examples" / "field_2d.yaml"}
        seeds: [1, 2]
        duration: 900 s
        probes: [u]
        every: 50
    """)
    out = tmp_path / "out"
    proc = subprocess.Popen(DFC + ["sweep", str(spec), "--out", str(out), "-j", "1"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
    deadline = time.time() + 60
    while not (out / "p000-seed1" / "done.json").exists() or not (out / "p000-seed2" / "run.h5").exists():
        assert time.time() < deadline and proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    time.sleep(0.3)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    assert not (out / "p000-seed2" / "done.json").exists() and not (out / "p000-seed2" / "failed.json").exists()
    rows = json.loads((out / "summary.json").read_text())["rows"]
    assert [r["status"] for r in rows] == ["done", "pending"] and "1 not run" in err
    first = mtimes(out)["p000-seed1/run.h5"]
    resumed = sweep_cli(spec, "--out", out, "-j", "1")
    assert resumed.exit_code == 0 and "1 run already complete, skipped" in resumed.stderr
    assert mtimes(out)["p000-seed1/run.h5"] == first and (out / "p000-seed2" / "done.json").exists()


CRASHING_WORLD = '''
import os
from dfc.adapters.world import WorldStatus


class CrashingWorld:
    """No sensors, no actuators; its process dies 0.5 s into a run with seed 2."""

    sensors, actuators = {}, {}

    def reset(self, seed):
        self.seed, self.time_ms = seed, 0.0

    def sense(self):
        return {}

    def actuate(self, commands):
        pass

    def advance(self, dt_ms):
        self.time_ms += dt_ms
        if self.seed == 2 and self.time_ms >= 500.0:
            os._exit(3)

    def drain_events(self):
        return []

    def object_poses(self):
        return {}

    def status(self):
        return WorldStatus({})

    def close(self):
        pass


def make_world():
    return CrashingWorld()
'''


def test_a_worker_process_that_dies_fails_its_run_and_the_sweep_goes_on(tmp_path, monkeypatch):
    (tmp_path / "crashing_world.py").write_text(CRASHING_WORLD)
    monkeypatch.syspath_prepend(str(tmp_path))  # spawned workers get this sys.path: they import the world from here
    (tmp_path / "bindings.yaml").write_text("world: crashing_world:make_world\nsensors: {}\nactuators: {}\n")
    spec = write(tmp_path / "crash.yaml", f"""
        architecture: {HABITUATION}
        seeds: [1, 2, 3, 4]
        duration: 1 s
        world: crashing_world:make_world
        bindings: bindings.yaml
        metrics: {{}}
    """)
    result = run_sweep(load_sweep(spec), tmp_path / "out", workers=2)
    status = {row["run"]: row["status"] for row in result.rows}
    assert status["p000-seed2"] == "failed" and "the worker running it died" in result.rows[1]["message"]
    assert all(s in ("done", "failed") for s in status.values())
    # a run in progress (or just handed to the pool) when the worker died is recorded failed too; the others
    # go on, in a new pool: which ones depends on timing, so only what must hold is checked
    bystanders = [row for row in result.rows if row["run"] != "p000-seed2" and row["status"] == "failed"]
    assert all("the worker running it died" in row["message"] for row in bystanders)
    assert sum(s == "done" for s in status.values()) >= 1
    again = run_sweep(load_sweep(spec), tmp_path / "out", workers=2, only=["p000-seed[134]"])  # seed 2 would crash again
    assert again.ran == len(bystanders) and {row["run"]: row["status"] for row in again.rows if row["run"] != "p000-seed2"} == dict.fromkeys(["p000-seed1", "p000-seed3", "p000-seed4"], "done")


def test_a_probe_the_architecture_lacks_fails_the_run_at_its_line(tmp_path):
    spec = write(tmp_path / "probes.yaml", f"""
        architecture: {HABITUATION}
        duration: 1 s
        probes: [u, trce]
        metrics:
          peak: {{probe: "uu:activation", stat: max}}
    """)
    result = sweep_cli(spec, "--out", tmp_path / "out", "-j", "1")
    assert result.exit_code == 1
    assert f"{spec}:3:13: error: probe `trce`: the architecture has no element `trce`\n    hint: did you mean `trace`?" in result.stderr
    assert f"{spec}:5:17: error: probe `uu:activation`: the architecture has no element `uu`" in result.stderr


def test_a_worker_per_core_turns_the_noise_thread_off_unless_the_user_chose(monkeypatch):
    """A sweep's worker processes inherit $DFC_NOISE_THREAD=0 when there is one per core (no core left for the
    philox noise thread, dfc/compiler/native_noise.py); fewer workers, or the user's own setting, leave it alone."""
    from dfc.compiler.native_noise import ENV
    from dfc.sweep.runner import _noise_thread

    cores = len(os.sched_getaffinity(0))
    monkeypatch.delenv(ENV, raising=False)
    with _noise_thread(cores):
        assert os.environ[ENV] == "0"
    assert ENV not in os.environ
    with _noise_thread(cores - 1):
        assert ENV not in os.environ
    monkeypatch.setenv(ENV, "1")
    with _noise_thread(cores):
        assert os.environ[ENV] == "1"
