"""The next step's philox noise drawn on a worker thread (dfc/compiler/native_noise.py): the same bits as drawn in
place and as the NumPy step, whether the worker keeps up or not; the worker is really used; a restored state,
two runs sharing one library (in turn and at once, from two threads) and a forked child all keep their streams."""

from __future__ import annotations

import ctypes
import os
import pickle
import signal
import textwrap
import threading
import time

import numpy as np
import pytest
from test_native import _assert_identical, _drive_both

import dfc
from dfc.compiler import native_noise
from dfc.compiler.cbuild import compiler

pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler")

NOISY = textwrap.dedent("""
    name: noisy
    dt: 1 ms
    kernels:
      k: {kind: gauss, amplitude: 1, sigma: 2}
    elements:
      a: {kind: field, shape: [60, 70], tau: 10 ms, resting_level: -2, noise: 0.5, lateral: k, sigmoid: {kind: exp, beta: 4}}
      b: {kind: field, shape: [1000], tau: 20 ms, resting_level: -1, noise: 1.0}
      c: {kind: field, shape: [33], tau: 5 ms, resting_level: -3, noise: 0.2}
""")


@pytest.fixture(scope="module")
def network(tmp_path_factory):
    path = tmp_path_factory.mktemp("noisy") / "noisy.yaml"
    path.write_text(NOISY)
    return dfc.network(dfc.load(str(path)))


def _compile(network, thread: str, monkeypatch, **options):
    monkeypatch.setenv(native_noise.ENV, thread)
    compiled = dfc.compile(network, native=True, noise="philox", dtype=options.pop("dtype", "float32"), **options)
    assert compiled.native is not None
    return compiled


def _counts(compiled) -> tuple[int, int]:
    out = (ctypes.c_long * 2)()
    compiled.ns["_native_lib"].dfc_prefetch_counts(out)
    return out[0], out[1]


def _states(compiled) -> dict[str, np.ndarray]:
    return {name: np.array(compiled.ns[name]) for name in compiled.state_names()}


def _run(compiled, steps: int, pause: float = 0.0) -> dict[str, np.ndarray]:
    for _ in range(steps):
        compiled.step()
        if pause:
            time.sleep(pause)  # time for the worker, so that the kernels find its buffers filled
    return _states(compiled)


def _same(a: dict, b: dict) -> None:
    assert a.keys() == b.keys()
    for name in a:
        assert np.array_equal(a[name], b[name]), name


def test_the_setting_is_read_from_the_environment(monkeypatch):
    for value, expected in (("1", True), ("on", True), ("0", False), ("off", False)):
        monkeypatch.setenv(native_noise.ENV, value)
        assert native_noise.prefetch() is expected
    monkeypatch.setenv(native_noise.ENV, "auto")
    two = len(os.sched_getaffinity(0)) >= 2
    monkeypatch.setattr(os, "getloadavg", lambda: (0.2, 0.2, 0.2))
    assert native_noise.prefetch() is two  # a core free: on
    monkeypatch.setattr(os, "getloadavg", lambda: (9.0, 9.0, 9.0))
    assert native_noise.prefetch() is False  # every core busy: the thread would only compete with the step
    monkeypatch.setenv(native_noise.ENV, "sometimes")
    with pytest.raises(ValueError, match="DFC_NOISE_THREAD='sometimes': use 1"):
        native_noise.prefetch()


@pytest.mark.parametrize("dtype", ["float32", "float64"])
def test_the_worker_fills_the_buffers_and_the_bits_are_those_drawn_in_place(network, monkeypatch, dtype):
    on = _compile(network, "1", monkeypatch, seed=7, dtype=dtype)
    before = _counts(on)
    threaded = _run(on, 40, pause=0.002)
    hits, misses = (now - then for now, then in zip(_counts(on), before))
    cells = 60 * 70 + 1000 + 33
    assert hits + misses == 40 * cells
    assert hits >= 20 * cells, (hits, misses)  # with 2 ms between steps the worker is ahead nearly always
    in_place = _run(_compile(network, "0", monkeypatch, seed=7, dtype=dtype), 40)
    _same(threaded, in_place)


def test_with_the_worker_the_native_step_is_the_numpy_step(network, monkeypatch):
    monkeypatch.setenv(native_noise.ENV, "1")
    native, plain = _drive_both(network, steps=60, noise="philox", seeds=[3, 4], batch=2)
    _assert_identical(native, plain)


def test_a_restored_state_continues_its_stream_not_the_prefetched_one(network, monkeypatch):
    """After load_state_dict the counters go back: the worker's buffers (for the step after) must not be used."""
    on = _compile(network, "1", monkeypatch, seed=9)
    _run(on, 10, pause=0.001)
    saved = on.state_dict()
    later = _run(on, 10, pause=0.001)
    on.load_state_dict(saved)
    _same(_run(on, 10, pause=0.001), later)


def test_two_runs_on_one_library_in_turn_and_at_once(network, monkeypatch):
    alone = {seed: _run(_compile(network, "0", monkeypatch, seed=seed), 30) for seed in (1, 2)}
    pair = [_compile(network, "1", monkeypatch, seed=seed) for seed in (1, 2)]
    assert pair[0].ns["_native_lib"]._handle == pair[1].ns["_native_lib"]._handle  # one library, one set of slots
    for _ in range(30):
        for compiled in pair:
            compiled.step()
    for seed, compiled in zip((1, 2), pair):
        _same(_states(compiled), alone[seed])
    at_once = [_compile(network, "1", monkeypatch, seed=seed) for seed in (1, 2)]
    threads = [threading.Thread(target=_run, args=(compiled, 30)) for compiled in at_once]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=120)
    for seed, compiled in zip((1, 2), at_once):
        _same(_states(compiled), alone[seed])


def test_a_forked_child_steps_without_the_parents_worker(network, monkeypatch):
    on = _compile(network, "1", monkeypatch, seed=11)
    _run(on, 5, pause=0.001)  # the worker runs, and holds buffers for step 6
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # pragma: no cover - the child reports through the pipe
        signal.alarm(60)  # a hang (a slot left FILLING by a worker the child does not have) ends the child
        try:
            os.write(write, pickle.dumps(_run(on, 20)))
        finally:
            os._exit(0)
    os.close(write)
    with os.fdopen(read, "rb") as handle:
        child = pickle.loads(handle.read())
    _, status = os.waitpid(pid, 0)
    assert os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0
    _same(child, _run(on, 20))


def test_drawn_in_place_sets_the_switch_for_a_block_and_puts_back_the_users(monkeypatch):
    from dfc.compiler.native_noise import ENV, drawn_in_place

    monkeypatch.delenv(ENV, raising=False)
    with drawn_in_place():
        assert os.environ[ENV] == "0"
    assert ENV not in os.environ
    monkeypatch.setenv(ENV, "1")
    with drawn_in_place():
        assert os.environ[ENV] == "1"  # the user's choice stands
    with drawn_in_place(override_user=True):
        assert os.environ[ENV] == "0"
    assert os.environ[ENV] == "1"
