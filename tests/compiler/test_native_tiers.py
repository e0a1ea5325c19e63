"""The tiered start (docs/semantics.md#native-kernels-c-bit-identical-to-the-numpy-step): with nothing cached,
``dfc.compile`` returns at once, steps with the NumPy step while the kernels' library is built on a thread,
and switches between two steps; when it switches changes no result."""

from __future__ import annotations

import shutil
import warnings

import numpy as np
import pytest
from test_native import _assert_identical

import dfc
from dfc.compiler.cbuild import NativeUnavailable

PATH = "examples/working_memory.yaml"


def _cold(tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("DFC_CACHE_DIR", str(tmp_path / "cache"))  # nothing cached


def test_a_cold_compile_steps_with_numpy_until_the_library_is_built_then_switches(tmp_path, monkeypatch):
    _cold(tmp_path, monkeypatch)
    tiered = dfc.compile(PATH, dtype="float32", noise="pool", seed=5)
    assert tiered.native_building and tiered.native is None
    before = 0
    while tiered.native_building:
        tiered.step()
        before += 1
    assert before > 0 and tiered.native is not None  # some steps ran as NumPy, the rest as kernels
    tiered.run(30)
    assert list((tmp_path / "cache" / "native").glob("step_*.so"))  # built into the cache
    native = dfc.compile(PATH, dtype="float32", noise="pool", seed=5, native=True)  # cached: native from step 0
    assert not native.native_building
    native.run(before + 30)
    _assert_identical(tiered, native)


def test_run_switches_mid_call_and_wait_native_waits(tmp_path, monkeypatch):
    _cold(tmp_path, monkeypatch)
    tiered = dfc.compile(PATH, seed=2)
    tiered.run(5)
    assert tiered.wait_native() and not tiered.native_building
    tiered.run(2000)
    native = dfc.compile(PATH, seed=2, native=True)
    native.run(2005)
    _assert_identical(tiered, native)


def test_compiles_of_one_architecture_share_one_build(tmp_path, monkeypatch):
    _cold(tmp_path, monkeypatch)
    first, second = dfc.compile(PATH), dfc.compile(PATH)
    assert first.native_building and second.native_building
    assert first._building[1] is second._building[1]
    assert first.wait_native() and second.wait_native()
    assert len(list((tmp_path / "cache" / "native").glob("step_*.so"))) == 1


def test_a_build_that_fails_on_the_step_warns_and_the_numpy_step_goes_on(tmp_path, monkeypatch):
    """The compiler passes its check (an empty function) but fails on the step's source."""
    _cold(tmp_path, monkeypatch)
    fake = tmp_path / "cc"
    fake.write_text(f"#!/bin/sh\ncase \"$*\" in *probe.c*) exec {shutil.which('gcc')} \"$@\";; esac\necho 'cc: out of memory' >&2\nexit 4\n")
    fake.chmod(0o755)
    monkeypatch.setenv("CC", str(fake))
    compiled = dfc.compile(PATH, seed=1)
    assert compiled.native_building
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert compiled.wait_native() is False
    assert any("native kernels are off" in str(w.message) and "failed (4)" in str(w.message) for w in caught)
    compiled.run(20)  # the NumPy step goes on
    assert compiled.native is None and not compiled.native_building
    assert np.isfinite(compiled.read("memory", "activation")).all()
    with pytest.raises(NativeUnavailable, match="out of memory"):
        dfc.compile(PATH, native=True)  # asked for explicitly: an error


def test_a_forked_child_does_not_wait_for_its_parents_build(tmp_path, monkeypatch):
    """The build's thread stays in the parent: the child's compile steps with NumPy and does not hang."""
    import multiprocessing

    _cold(tmp_path, monkeypatch)
    parent = dfc.compile(PATH, seed=3)
    assert parent.native_building
    context = multiprocessing.get_context("fork")
    queue = context.Queue()

    def child() -> None:
        compiled = dfc.compile(PATH, seed=3)  # joins no build of the parent's: builds its own, or finds it cached
        compiled.run(5)
        queue.put(compiled.wait_native(timeout=60))

    process = context.Process(target=child)
    process.start()
    process.join(90)
    assert process.exitcode == 0
    assert queue.get(timeout=5) is True  # the child's kernels came on (it did not wait on a thread it lacks)
    assert parent.wait_native()
