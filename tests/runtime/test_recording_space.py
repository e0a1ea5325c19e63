"""The recorder allocates the disk space of each flush before HDF5 writes it: the estimate must hold (else a
full disk could still fail inside HDF5), the file is trimmed to what it uses, and the lock is exclusive."""

from __future__ import annotations

import json
import os

import h5py
import numpy as np
import pytest

from dfc.runtime.events import EventField, EventSchema, WorldEvent
from dfc.runtime.files import FileError, OutputLock, hdf5_allocated_end
from dfc.runtime.recording import Recorder


EVENTS = EventSchema(("error", "respawn"), tuple(EventField(name) for name in ("goal_angle", "field_position", "ee_x", "ee_y", "ee_z", "extra")))
"""A world with six numbers per event (the Panda's five and one more): the estimate grows with the fields."""


def event(t: float, i: int) -> WorldEvent:
    numbers = {"goal_angle": 0.1, "field_position": 3.0, "ee_x": 0.1, "ee_y": 0.2, "ee_z": 0.3, "extra": 4.0}
    return WorldEvent(t, "error" if i % 2 else "respawn", object=f"object_{i % 3}", value=1.0, detail="x" * (i % 50), fields=numbers)


@pytest.mark.parametrize("batch", [1, 3])
def test_each_flush_stays_within_the_space_allocated_for_it(tmp_path, batch):
    b = (batch,) if batch > 1 else ()
    probes = {"node": b, "field": b + (100,), "wide": b + (7,), "sheet": b + (40, 40), "n:sigmoid": b + (3,)}
    out = tmp_path / "r.h5"
    recorder = Recorder(out, {"dt_ms": 10.0, "seed": 1}, probes, dtype=np.float32, flush_every=50, events=EVENTS)
    rng = np.random.default_rng(0)
    for step in range(1, 3001):
        recorder.record(step * 10.0, {name: rng.random(shape, dtype=np.float32) for name, shape in probes.items()})
        if step % 7 == 0:
            recorder.world_events([event(step * 10.0, step)])
        recorder.object_poses({"cube": np.arange(7.0), "ball": np.ones(7)})
    recorder.close(summary={"steps": 3000})
    assert recorder.reserved_short <= 0, f"a flush wrote {recorder.reserved_short} bytes past its allocation"
    assert os.path.getsize(out) == hdf5_allocated_end(out)  # what was allocated ahead is cut off at close
    assert not (tmp_path / "r.h5.lock").exists()
    with h5py.File(out, "r") as f:
        assert f["time"].shape == (3000,) and f["probes/sheet"].shape == (3000,) + b + (40, 40)
        assert f["world/events"].shape == (3000 // 7,) and f["world/objects/cube"].shape == (3000, 7)
        assert json.loads(f.attrs["summary"]) == {"steps": 3000}


def test_a_second_writer_of_the_same_recording_is_refused(tmp_path):
    out = tmp_path / "r.h5"
    first = Recorder(out, {}, {"x": ()})
    with pytest.raises(FileError) as caught:
        Recorder(out, {}, {"x": ()})
    assert f"another process (pid {os.getpid()}) is writing this recording" in str(caught.value)
    assert str(caught.value).startswith(f"{out}: error: ")
    first.record(1.0, {"x": np.float64(2.0)})
    first.close()
    Recorder(out, {}, {"x": ()}).close()  # free again once closed


def test_a_lock_file_left_behind_does_not_block(tmp_path):
    target = tmp_path / "r.h5"
    (tmp_path / "r.h5.lock").write_text("12345\n")  # as a killed writer leaves it: nobody holds the lock
    lock = OutputLock(target)
    assert (tmp_path / "r.h5.lock").read_text() == f"{os.getpid()}\n"
    lock.release()
    assert not (tmp_path / "r.h5.lock").exists()


def test_an_unwritable_recording_path_is_a_clear_error(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(FileError, match=r"file/r.h5: error: cannot write the recording here: .*/file is a file, not a directory"):
        Recorder(blocker / "r.h5", {}, {"x": ()})
    with pytest.raises(FileError, match=r"error: cannot write the recording here: it is a directory"):
        Recorder(tmp_path, {}, {"x": ()})
