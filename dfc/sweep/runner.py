"""Running a sweep: plan the runs, then execute them serially, on a process pool or on Dask."""

from __future__ import annotations

import fnmatch
import itertools
import os
import signal
import threading
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator, Optional, Sequence

from dfc.compiler import native_noise
from dfc.sweep.outputs import State, now, run_state, write_manifest, write_summary
from dfc.sweep.spec import Run, Sweep, settings_of
from dfc.sweep.task import Task, base_record, run_task, task_for, write_failed


@dataclass
class SweepResult:
    """What a sweep did: every run's row (as in the summary) and the counts."""

    rows: list[dict[str, Any]]
    ran: int = 0
    skipped: int = 0
    interrupted: bool = False

    @property
    def failed(self) -> list[dict[str, Any]]:
        return [r for r in self.rows if r["status"] == "failed"]


class StaleRuns(ValueError):
    """The output directory holds completed runs recorded with other settings."""


def plan(sweep: Sweep, out: Path, force: bool = False, only: Sequence[str] = ()) -> list[tuple[Run, State]]:
    """Every run with its state; ``only`` (glob patterns of run ids) restricts what will be run."""
    out_runs = []
    for run in sweep.runs():
        state, _ = run_state(out / run.id, settings_of(sweep, run))
        if force and state != "todo":
            state = "todo"
        out_runs.append((run, state))
    if only:
        out_runs = [(r, s) for r, s in out_runs if any(fnmatch.fnmatchcase(r.id, p) for p in only)]
    return out_runs


Report = Callable[[dict[str, Any]], None]


@contextmanager
def _noise_thread(workers: int) -> Iterator[None]:
    """A worker per core leaves no core for the philox noise thread (dfc/compiler/native_noise.py): its runs
    draw in place (``$DFC_NOISE_THREAD=0``, inherited by the worker processes), unless the user set it."""
    if workers < len(os.sched_getaffinity(0)):
        yield
        return
    with native_noise.drawn_in_place():
        yield


def run_sweep(
    sweep: Sweep,
    out: Path,
    workers: int = 1,
    dask: Optional[str] = None,
    force: bool = False,
    only: Sequence[str] = (),
    report: Optional[Report] = None,
    started: Optional[Callable[[int, int], None]] = None,
) -> SweepResult:
    """Run every run not complete yet; write the manifest and the summary. ``dask``: ``"local"`` (a
    ``LocalCluster`` of ``workers`` processes) or a scheduler address; else ``workers`` processes (1: in
    this process). ``report`` gets each finished run's record; ``started(to_run, skipped)`` is called first.
    Raises ``StaleRuns`` (before running anything) if completed runs were recorded with other settings."""
    planned = plan(sweep, out, force, only)
    stale = [run.id for run, state in planned if state == "stale"]
    if stale:
        listed = ", ".join(stale[:5]) + (f" and {len(stale) - 5} more" if len(stale) > 5 else "")
        raise StaleRuns(f"{out} holds run(s) {listed} recorded with other settings than {sweep.file} now gives; use --force to redo them, or another --out")
    out.mkdir(parents=True, exist_ok=True)
    write_manifest(sweep, out)
    tasks = [task_for(sweep, run, out) for run, state in planned if state != "done"]
    skipped = len(planned) - len(tasks)
    if started is not None:
        started(len(tasks), skipped)
    os.environ["OPENBLAS_NUM_THREADS"] = "1"  # inherited by worker processes before they import numpy
    interrupted = False
    workers = max(1, min(workers, len(tasks)))
    try:
        with _sigterm_interrupts(), _noise_thread(workers if not dask or dask == "local" else 0):
            if not tasks:
                pass
            elif dask:
                interrupted = _on_dask(tasks, dask, workers, report)
            elif workers == 1:
                for task in tasks:
                    record = run_task(task)
                    if report is not None:
                        report(record)
                    if record["status"] == "interrupted":
                        interrupted = True
                        break
            else:
                interrupted = _on_processes(tasks, workers, report)
    except KeyboardInterrupt:
        interrupted = True
    rows = write_summary(sweep, out)
    return SweepResult(rows, ran=len(tasks), skipped=skipped, interrupted=interrupted)


@contextmanager
def _sigterm_interrupts() -> Iterator[None]:
    """SIGTERM stops a sweep as Ctrl-C does (the summary is written), in the main thread."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def interrupt(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _lost(task: Task, exc: BaseException) -> dict[str, Any]:
    """The record of a run whose worker died (the run itself could not say why)."""
    return write_failed(task, {**base_record(task), "status": "failed", "message": f"the worker running it died: {type(exc).__name__}: {exc}", "finished": now()})


def _outcome(future: Any, task: Task, report: Optional[Report]) -> bool:
    """Report a finished future's run (a future that raised: its worker died, a failed run); True if the
    run was interrupted (its worker got SIGINT/SIGTERM)."""
    try:
        record = future.result()
    except Exception as exc:  # noqa: BLE001 - e.g. BrokenProcessPool, KilledWorker
        record = _lost(task, exc)
    if report is not None:
        report(record)
    return record["status"] == "interrupted"


def _on_processes(tasks: list[Task], workers: int, report: Optional[Report]) -> bool:
    """A pool of ``workers`` spawned processes, given one run each at a time: once a run is interrupted
    (Ctrl-C reaches the workers too) no other starts; a pool broken by a dying worker is replaced.
    True if a run was interrupted."""
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    def new_pool() -> ProcessPoolExecutor:
        return ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"))

    def submit(task: Task) -> None:
        nonlocal pool
        try:
            running[pool.submit(run_task, task)] = task
        except BrokenProcessPool:  # its runs in progress are reported failed; the others go on
            pool.shutdown(wait=False)
            pool = new_pool()
            running[pool.submit(run_task, task)] = task

    pool, running, queue, interrupted = new_pool(), {}, iter(tasks), False
    try:
        for task in itertools.islice(queue, workers):
            submit(task)
        while running:
            finished, _ = wait(running, return_when=FIRST_COMPLETED)
            for future in finished:
                interrupted |= _outcome(future, running.pop(future), report)
                task = None if interrupted else next(queue, None)
                if task is not None:
                    submit(task)
        return interrupted
    except KeyboardInterrupt:  # a terminal's Ctrl-C reaches the workers too; `kill -INT` only this process
        for process in list(getattr(pool, "_processes", {}).values()):
            if process.is_alive():
                os.kill(process.pid, signal.SIGINT)  # each run in progress stops after its step, unrecorded as done
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


class DaskUnavailable(RuntimeError):
    """Dask is not installed, or its scheduler cannot be reached or started."""


def _on_dask(tasks: list[Task], address: str, workers: int, report: Optional[Report]) -> bool:
    """One ``Client.submit`` per run. On an interrupt every run not finished is cancelled; a run already
    executing on a remote worker cannot be stopped from here and may still write its ``done.json``."""
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError as exc:
        raise DaskUnavailable(f"--dask needs dask[distributed] ({exc}); install it with pip install 'dfc[sweep]'") from None
    try:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None) if address == "local" else None
        client = Client(cluster if cluster is not None else address)
    except OSError as exc:  # includes timeouts reaching a scheduler
        raise DaskUnavailable(f"cannot reach the Dask scheduler at {address}: {exc}") from None
    futures: dict[Any, Task] = {}
    try:
        futures = {client.submit(run_task, task, pure=False): task for task in tasks}
        return any([_outcome(future, futures[future], report) for future in as_completed(futures)])
    except KeyboardInterrupt:
        client.cancel([f for f in futures if not f.done()], force=True)
        raise
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
