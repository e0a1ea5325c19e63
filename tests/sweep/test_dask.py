"""The same sweep on a real Dask LocalCluster (worker processes) gives the rows of the local run."""

from __future__ import annotations

import json
import os

import dask.distributed as distributed
import pytest

from dfc.sweep import load_sweep, run_sweep
from sweep_helpers import small_spec


def without_wall(rows):
    return [{k: v for k, v in row.items() if k != "wall_s"} for row in rows]


def workers_of(out):
    return {json.loads(p.read_text())["worker"] for p in out.glob("p*/done.json")}


@pytest.fixture(scope="module")
def local_rows(tmp_path_factory):
    base = tmp_path_factory.mktemp("local")
    spec = small_spec(base / "small.yaml", ("trace.tau_build: [1 s, 4 s]", "u.noise: [0.05, 0.5]"))
    rows = run_sweep(load_sweep(spec), base / "out", workers=1).rows
    assert len(rows) == 8 and all(r["status"] == "done" for r in rows)
    assert len({r["u_mean"] for r in rows}) == 8  # seeds and noise change the numbers: the comparison means something
    return spec, rows


def test_a_local_cluster_gives_the_rows_of_the_local_run(local_rows, tmp_path):
    spec, rows = local_rows
    out = tmp_path / "dask"
    result = run_sweep(load_sweep(spec), out, workers=2, dask="local")
    assert result.ran == 8 and without_wall(result.rows) == without_wall(rows)
    pids = {w.split(":")[1] for w in workers_of(out)}
    assert str(os.getpid()) not in pids and 1 <= len(pids) <= 2


def test_a_scheduler_address_gives_the_rows_of_the_local_run(local_rows, tmp_path):
    spec, rows = local_rows
    out = tmp_path / "tcp"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            cluster_pids = {str(pid) for pid in client.run(os.getpid).values()}
        result = run_sweep(load_sweep(spec), out, dask=cluster.scheduler_address)
    assert result.ran == 8 and without_wall(result.rows) == without_wall(rows)
    assert {w.split(":")[1] for w in workers_of(out)} <= cluster_pids
    (out / "p001-seed2" / "done.json").unlink()  # resuming works the same on Dask
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        again = run_sweep(load_sweep(spec), out, dask=cluster.scheduler_address)
    assert again.ran == 1 and again.skipped == 7 and without_wall(again.rows) == without_wall(rows)
