"""Faults injected into real `dfc` processes: SIGKILL mid-run, a full disk (a small tmpfs), a read-only output,
two writers of one recording, damaged checkpoints and recordings. Each ends with a clear `FILE: error: ...`,
no traceback, no segfault, and every step flushed before the fault intact (compared bit for bit)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

import h5py
import numpy as np
import pytest

import dfc

ROOT = Path(__file__).resolve().parents[2]
DETECTION = ROOT / "examples" / "detection.yaml"
FIELD_2D = ROOT / "examples" / "field_2d.yaml"
DFC = [sys.executable, "-m", "dfc.cli.main"]


def dfc_cli(*args: object, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    result = subprocess.run(DFC + [str(a) for a in args], capture_output=True, text=True, cwd=ROOT, timeout=timeout)
    assert "Traceback" not in result.stderr and "internal error" not in result.stderr, result.stderr
    assert result.returncode >= 0, f"killed by signal {-result.returncode}: {result.stderr}"  # e.g. -11: a segfault
    return result


def start(*args: object) -> subprocess.Popen[str]:
    return subprocess.Popen(DFC + [str(a) for a in args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)


def wait_for(condition, what: str, seconds: float = 120) -> None:
    deadline = time.monotonic() + seconds
    while not condition():
        assert time.monotonic() < deadline, f"gave up waiting for {what}"
        time.sleep(0.2)


def swmr_rows(path: Path) -> int:
    try:
        with h5py.File(path, "r", swmr=True) as f:
            return int(f["time"].shape[0])
    except (OSError, KeyError):
        return 0


@contextmanager
def tmpfs(directory: Path, size: str, read_only: bool = False) -> Iterator[Path]:
    """A small file system of its own (root only): skipped, saying why, where mount is not permitted."""
    directory.mkdir()
    options = f"size={size}" + (",ro" if read_only else "")
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(directory)], capture_output=True, text=True)
    if mounted.returncode:
        pytest.skip(f"cannot mount a {size} tmpfs here ({mounted.stderr.strip() or 'not permitted'}); the full-disk and read-only tests need one")
    try:
        yield directory
    finally:
        subprocess.run(["umount", "-l", str(directory)], check=False)


def fill_up(path: Path) -> None:
    """Write zeros until not one more byte fits."""
    fd = os.open(path, os.O_WRONLY | os.O_CREAT)
    try:
        for size in (65536, 4096, 1):
            try:
                while True:
                    os.write(fd, b"\0" * size)
            except OSError:
                pass
    finally:
        os.close(fd)


def expected_rows(recording: h5py.File, element: str, rows: int, seed: int) -> np.ndarray:
    """What an uninterrupted in-process run gives for ``element`` after each of its first ``rows`` steps
    (same architecture, seed and noise generator as the recording)."""
    noise = str(recording.attrs["noise"])
    stepper = dfc.compile(str(DETECTION), seed=seed, noise=noise)
    out = np.empty((rows, 100))
    for i in range(rows):
        stepper.step()
        out[i] = stepper.read(element)[0]
    return out


def test_sigkill_mid_run_keeps_every_flushed_row_and_the_file_opens(tmp_path):
    out = tmp_path / "killed.h5"
    proc = start("run", DETECTION, "--duration", "100000 s", "--record", out, "--probe", "u", "--seed", "3", "-q")
    try:
        wait_for(lambda: swmr_rows(out) >= 3000, "3000 recorded steps")
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.communicate(timeout=60)
    assert proc.returncode == -signal.SIGKILL
    with pytest.raises(OSError, match="already open for write"):
        h5py.File(out, "r")  # plain h5py refuses a file whose writer died; swmr=True (or h5clear -s) opens it
    with h5py.File(out, "r", swmr=True) as f:
        rows = f["time"].shape[0]
        assert rows >= 3000 and rows % 64 == 0  # whole flushed blocks
        assert np.array_equal(f["time"][:], 20.0 * np.arange(1, rows + 1))
        assert np.array_equal(f["probes/u"][:], expected_rows(f, "u", rows, seed=3))  # every row bit for bit
    print(f"SIGKILL after {rows} flushed steps: all intact")
    # the viewers open it as it is
    inspected = dfc_cli("inspect", out)
    assert inspected.returncode == 0 and f"{rows} recorded" in inspected.stdout, inspected.stderr
    assert dfc_cli("plot", out, "-o", tmp_path / "killed.png").returncode == 0 and (tmp_path / "killed.png").stat().st_size > 0
    assert dfc_cli("view", out, "-o", tmp_path / "killed.html").returncode == 0 and (tmp_path / "killed.html").stat().st_size > 0
    # the lock file the killed writer left does not block the next writer of that path
    assert (tmp_path / "killed.h5.lock").exists()
    again = dfc_cli("run", DETECTION, "--steps", "10", "--record", out, "-q")
    assert again.returncode == 0, again.stderr
    assert not (tmp_path / "killed.h5.lock").exists()


def test_a_full_disk_stops_the_run_clearly_with_every_flushed_step_readable(tmp_path):
    with tmpfs(tmp_path / "disk", "1m") as disk:
        out = disk / "full.h5"
        result = dfc_cli("run", DETECTION, "--duration", "600 s", "--record", out, "--probe", "u", "--seed", "5", "-q")
        assert result.returncode == 1, result.stderr
        line = next(line for line in result.stderr.splitlines() if line.startswith(f"{out}: error: disk full"))
        assert "steps recorded, readable" in line
        recorded = int(line.split("(")[2].split()[0])
        assert recorded > 0
        with h5py.File(out, "r") as f:  # closed properly: no swmr=True needed
            summary = json.loads(f.attrs["summary"])
            assert f["time"].shape == (recorded,) and summary["recorded_steps"] == recorded and summary["exit_code"] == 1
            assert summary["error"].startswith("disk full")
            assert np.array_equal(f["probes/u"][:], expected_rows(f, "u", recorded, seed=5))
        assert not (disk / "full.h5.lock").exists()
    print(f"full disk (1 MB) after {recorded} steps: all intact, summary written")


def test_a_disk_too_full_for_the_first_block(tmp_path):
    """The 2-D field's first chunk (1 MB) does not fit on 200 kB: the run stops at its first flush, nothing
    recorded, the file readable with its summary; the run's own error is the one reported."""
    with tmpfs(tmp_path / "disk", "200k") as disk:
        out = disk / "s.h5"
        result = dfc_cli("run", FIELD_2D, "--duration", "60 s", "--record", out, "--probe", "u", "-q")
        assert result.returncode == 1, result.stderr
        assert f"{out}: error: disk full (No space left on device): the recording stopped at t = 0.02 s (0 steps recorded, readable" in result.stderr
        with h5py.File(out, "r") as f:
            assert f["probes/u"].shape == (0, 100, 100) and json.loads(f.attrs["summary"])["exit_code"] == 1


FAILING_INSIDE_HDF5 = """
import sys
import numpy as np
import dfc.runtime.recording as recording
recording.reserve = lambda *args: None  # allocate nothing ahead: the disk fills up inside HDF5's own write
r = recording.Recorder(sys.argv[1], {"dt_ms": 1.0}, {"u": (100, 100)})
try:
    for i in range(1, 1000):
        r.record(float(i), {"u": np.full((100, 100), float(i))})
except recording.OutputError as exc:
    print(exc.message)
r.close(summary={"steps": i})
print("closed")
"""


def test_a_write_failing_inside_hdf5_does_not_crash(tmp_path):
    """The fallback behind the allocation: HDF5 meets the full disk itself (the segfault of the issue came
    from closing such a file). The first error is kept, the file left alone, and the process exits cleanly."""
    with tmpfs(tmp_path / "disk", "200k") as disk:
        result = subprocess.run([sys.executable, "-c", FAILING_INSIDE_HDF5, str(disk / "x.h5")], capture_output=True, text=True, cwd=ROOT, timeout=120)
        assert result.returncode == 0, (result.returncode, result.stderr)  # not -11 (segfault)
        assert result.stdout.splitlines() == ["writing the recording failed: disk full (No space left on device) (0 steps recorded before it, readable with h5py.File(path, 'r', swmr=True); the block being written may read as zeros)", "closed"]
        assert "Traceback" not in result.stderr
        with h5py.File(disk / "x.h5", "r", swmr=True) as f:
            assert f["probes/u"].ndim == 3


def test_a_full_disk_under_a_sweep_is_one_clear_line_per_run(tmp_path):
    spec = tmp_path / "full.yaml"
    spec.write_text(f"name: full\narchitecture: {FIELD_2D}\ngrid:\n  u.resting_level: [-5, -4]\nseeds: [1]\nduration: 20 s\nprobes: [u]\nmetrics:\n  u_max: {{probe: u, stat: max}}\n")
    with tmpfs(tmp_path / "disk", "200k") as disk:
        result = dfc_cli("sweep", spec, "--out", disk / "out", "-j", "1")
        assert result.returncode == 1, result.stderr
        failures = [line for line in result.stderr.splitlines() if "error: disk full" in line and line.startswith("[")]
        assert len(failures) == 2, result.stderr
        rows = json.loads((disk / "out" / "summary.json").read_text())["rows"]
        assert [r["status"] for r in rows] == ["failed", "failed"]
        # a disk with no byte left: the sweep cannot even write its records, and says so in one line
        fill_up(disk / "fill")
        result = dfc_cli("sweep", spec, "--out", disk / "out", "-j", "1", "--force")
        assert result.returncode == 1 and "No space left on device" in result.stderr, result.stderr


def test_a_read_only_output_is_refused_before_the_run_steps(tmp_path):
    with tmpfs(tmp_path / "ro", "1m", read_only=True) as ro:
        for option, what in (("--record", "recording"), ("--save-state", "checkpoint")):
            result = dfc_cli("run", DETECTION, "--steps", "50", option, ro / "out", "-q")
            assert result.returncode == 1, result.stderr
            assert f"{ro / 'out'}: error: cannot write the {what} here: read-only file system" in result.stderr
            assert "steps (" not in result.stderr  # nothing was stepped
    blocked = dfc_cli("run", DETECTION, "--steps", "5", "--record", "/dev/null/r.h5")
    assert blocked.returncode == 1 and "/dev/null/r.h5: error: cannot write the recording here: /dev/null is a file, not a directory" in blocked.stderr


def test_a_second_writer_of_a_recording_gets_an_error_before_it_steps(tmp_path):
    out = tmp_path / "shared.h5"
    first = start("run", DETECTION, "--duration", "100000 s", "--record", out, "--probe", "u", "--seed", "1", "-q")
    try:
        wait_for(lambda: swmr_rows(out) >= 64, "the first writer's first flush")
        second = dfc_cli("run", DETECTION, "--duration", "20 s", "--record", out, "--probe", "u", "--seed", "9", "-q")
        assert second.returncode == 1
        assert f"{out}: error: another process (pid {first.pid}) is writing this recording" in second.stderr
        assert "steps (" not in second.stderr
    finally:
        first.send_signal(signal.SIGTERM)
        first.communicate(timeout=60)
    assert first.returncode == 143
    with h5py.File(out, "r") as f:  # the first run's, whole: its seed, its summary, its steps
        rows = f["time"].shape[0]
        assert f.attrs["seed"] == 1 and json.loads(f.attrs["summary"])["steps"] == rows
        assert np.array_equal(f["time"][:], 20.0 * np.arange(1, rows + 1))
        assert np.array_equal(f["probes/u"][:], expected_rows(f, "u", rows, seed=1))


def test_save_state_on_a_full_disk_keeps_the_old_checkpoint(tmp_path):
    with tmpfs(tmp_path / "disk", "1m") as disk:
        state = disk / "s.npz"
        assert dfc_cli("run", FIELD_2D, "--steps", "10", "--save-state", state, "-q").returncode == 0
        before = state.read_bytes()
        (disk / "fill").write_bytes(b"\0" * (1024 * 1024 - 2 * len(before) + 8192))
        result = dfc_cli("run", FIELD_2D, "--steps", "20", "--save-state", state, "-q")
        assert result.returncode == 1, result.stderr
        assert f"{state}: error: cannot write the checkpoint: disk full (No space left on device); nothing was written" in result.stderr
        assert state.read_bytes() == before and sorted(p.name for p in disk.iterdir()) == ["fill", "s.npz"]  # no partial file


def test_damaged_checkpoints_are_clear_errors_at_the_cli(tmp_path):
    state = tmp_path / "s.npz"
    assert dfc_cli("run", FIELD_2D, "--steps", "10", "--save-state", state, "-q").returncode == 0
    data = state.read_bytes()
    flipped = bytearray(data)
    flipped[len(data) // 2] ^= 0x04
    cases = {
        "empty.npz": (b"", "an empty file"),
        "truncated.npz": (data[: len(data) // 2], "not an intact .npz"),
        "flipped.npz": (bytes(flipped), "Bad CRC-32"),
        "text.npz": (b"not a checkpoint\n", "not an intact .npz"),
    }
    for name, (content, reason) in cases.items():
        (tmp_path / name).write_bytes(content)
        result = dfc_cli("run", FIELD_2D, "--steps", "5", "--load-state", tmp_path / name, "-q")
        assert result.returncode == 1 and f"{tmp_path / name}: error: " in result.stderr and reason in result.stderr, (name, result.stderr)
    arrays = dict(np.load(state))
    meta = json.loads(str(arrays["__meta__"]))
    del meta["noise"]
    np.savez(tmp_path / "nokey.npz", **{**arrays, "__meta__": np.array(json.dumps(meta))})
    key = next(k for k in arrays if k.startswith("b:"))
    np.savez(tmp_path / "strings.npz", **{**arrays, key: np.full(arrays[key].shape, "x")})
    for name, reason in (("nokey.npz", "`__meta__` lacks `noise`"), ("strings.npz", "holds <U1 values; a checkpoint holds numbers")):
        result = dfc_cli("run", FIELD_2D, "--steps", "5", "--load-state", tmp_path / name, "-q")
        assert result.returncode == 1 and f"{tmp_path / name}: error: " in result.stderr and reason in result.stderr, (name, result.stderr)


def test_a_resumed_run_reports_the_steps_it_stepped(tmp_path):
    state = tmp_path / "s.npz"
    assert dfc_cli("run", DETECTION, "--steps", "137", "--save-state", state, "-q").returncode == 0
    out = tmp_path / "r.h5"
    result = dfc_cli("run", DETECTION, "--steps", "163", "--load-state", state, "--record", out, "-q")
    assert result.returncode == 0 and "163 steps (3.26 s simulated)" in result.stderr, result.stderr
    with h5py.File(out, "r") as f:
        assert json.loads(f.attrs["summary"])["steps"] == 163 and json.loads(f.attrs["summary"])["first_step"] == 137
        assert f["time"][0] == 138 * 20.0


def test_a_sweep_redoes_a_damaged_recording_of_the_recorded_size(tmp_path):
    from dfc.sweep import load_sweep, run_sweep

    spec = tmp_path / "small.yaml"
    spec.write_text(f"name: small\narchitecture: {ROOT / 'examples' / 'habituation.yaml'}\ngrid:\n  trace.tau_build: [1 s, 4 s]\nseeds: [1]\nduration: 2 s\nprobes: [u]\nmetrics:\n  u_max: {{probe: u, stat: max}}\n")
    sweep, out = load_sweep(spec), tmp_path / "out"
    first = run_sweep(sweep, out)
    assert first.ran == 2 and not first.failed
    damaged = out / first.rows[0]["run"] / "run.h5"
    record = json.loads((damaged.parent / "done.json").read_text())
    assert record["files"]["run.h5"]["checksum"].startswith("sha256:")
    with h5py.File(damaged, "r") as f:
        u = f["probes/u"][:]
    data = bytearray(damaged.read_bytes())
    data[-100] ^= 0xFF  # same size, one byte changed
    damaged.write_bytes(bytes(data))
    again = run_sweep(load_sweep(spec), out)
    assert again.ran == 1 and again.skipped == 1  # only the damaged run is redone
    with h5py.File(damaged, "r") as f:
        assert np.array_equal(f["probes/u"][:], u)  # the same run again


def test_a_sweep_leaves_a_run_another_process_is_writing_alone(tmp_path):
    from dfc.runtime.files import OutputLock
    from dfc.sweep import load_sweep, run_sweep

    spec = tmp_path / "small.yaml"
    spec.write_text(f"name: small\narchitecture: {ROOT / 'examples' / 'habituation.yaml'}\ngrid:\n  trace.tau_build: [1 s, 4 s]\nseeds: [1]\nduration: 2 s\nprobes: [u]\n")
    sweep, out = load_sweep(spec), tmp_path / "out"
    busy = out / sweep.runs()[0].id
    busy.mkdir(parents=True)
    (busy / "run.h5").write_bytes(b"being written")
    lock = OutputLock(busy / "run.h5")  # as a second `dfc sweep` on the same --out holds it
    try:
        result = run_sweep(sweep, out)
    finally:
        lock.release()
    assert [r["status"] for r in result.rows] == ["pending", "done"]
    assert (busy / "run.h5").read_bytes() == b"being written" and not (busy / "failed.json").exists()


def test_a_nan_from_a_world_sensor_stops_the_run_naming_the_port_and_time(tmp_path):
    world = tmp_path / "nan_world.py"
    world.write_text(f'''
import importlib.util
import numpy as np
spec = importlib.util.spec_from_file_location("pointer_example", {str(ROOT / "examples/worlds/pointer.py")!r})
pointer = importlib.util.module_from_spec(spec)
spec.loader.exec_module(pointer)

class NaNLight(pointer.PointerWorld):
    def sense(self):
        value = pointer.bump(self.light)
        return {{"light": np.where(np.arange(value.size) == 4, np.nan, value) if self.time_ms >= 3000.0 else value}}

def make_world(**options):
    return NaNLight(**options)
''')
    bindings = tmp_path / "nan.yaml"
    bindings.write_text((ROOT / "examples/worlds/bindings/pointer.yaml").read_text().replace("../pointer.py:make_world", "nan_world.py:make_world"))
    out = tmp_path / "nan.h5"
    result = dfc_cli("run", ROOT / "examples/worlds/pointer.yaml", "--world", f"{world}:make_world", "--bindings", bindings, "--duration", "10 s", "--record", out)
    assert result.returncode == 1
    assert "sensor `light` gave NaN at [4] for input port `light` at t = 3 s (step 151); the step was not taken" in result.stderr, result.stderr
    with h5py.File(out, "r") as f:
        assert f["time"].shape == (150,) and np.isfinite(f["probes/light"][:]).all()
        assert f.attrs["first_non_finite_step"] == 151
