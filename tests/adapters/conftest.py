"""The session's one 600 s closed-loop run on the cube, shared by the adapter tests."""

from __future__ import annotations

import fcntl
import json
import os
import time
from pathlib import Path

import pytest

from adapters_helpers import CUBE_RUN_SECONDS, Run, cube_run_command, dfc, load_run


def _shared_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A directory every pytest-xdist worker of this session sees (the session's own temp dir otherwise)."""
    base = tmp_path_factory.getbasetemp()
    return base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base


@pytest.fixture(scope="session")
def cube_run(tmp_path_factory: pytest.TempPathFactory) -> Run:
    """ONE 600 s closed-loop run on the cube per test session, through the real ``dfc run``, shared by every
    test (and every xdist worker: the first to get here runs it, the others wait on a lock and read it)."""
    shared = _shared_dir(tmp_path_factory)
    record, done = shared / "cube_run.h5", shared / "cube_run.json"
    with open(shared / "cube_run.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not done.exists():
            started = time.perf_counter()
            result = dfc(*cube_run_command(record, CUBE_RUN_SECONDS))
            done.write_text(json.dumps({"returncode": result.returncode, "stderr": result.stderr, "wall": time.perf_counter() - started}))
    info = json.loads(done.read_text())
    assert info["returncode"] == 0, info["stderr"]
    return load_run(info["returncode"], info["stderr"], info["wall"], record)
