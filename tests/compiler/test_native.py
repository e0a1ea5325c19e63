"""The native kernels (dfc/compiler/native.py): the step with them is bit-identical to the NumPy step, they
replace what they can and leave the rest, and without a C compiler the NumPy step runs (with a warning)."""

from __future__ import annotations

import os
import re
import textwrap
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_equivalence import architectures

import dfc
from dfc.compiler.cbuild import STALE_S, NativeUnavailable
from dfc.compiler.compiled import CompiledArchitecture
from dfc.graph.network import build_network

ARCHITECTURES = sorted(str(p) for p in Path("examples").glob("*.yaml")) + [
    "examples/paper/habituation.yaml",
    "examples/paper/learning_progress.yaml",
    "architectures/curiosity/curiosity.yaml",
    "benchmarks/architectures/scene_like.yaml",
]


def _state(stepper) -> dict[str, np.ndarray]:
    return {name: stepper.ns[name].copy() for name in stepper.state_names()}


def _drive_both(network, steps: int, seed: int = 0, **options) -> tuple:
    native = dfc.compile(network, native=True, **options)
    # the NumPy step of the same plan (a native plan may pick the `taps` convolution)
    plain = CompiledArchitecture(network, native.generated, native.batch, native.dtype, native.noise_method, native.noise.seeds, 0.0, native=False)
    assert native.native is not None and plain.native is None
    rng = np.random.default_rng(seed)
    for i in range(steps):
        for port in native.input_ports:
            shape = native.read(port, "output").shape
            # inputs that are zero on some steps exercise the zero guards both ways
            value = rng.random(shape) * 2.0 if i % 3 else np.zeros(shape)
            native.set_input(port, value)
            plain.set_input(port, value)
        native.step()
        plain.step()
    return native, plain


def _assert_identical(native, plain) -> None:
    a, b = _state(native), _state(plain)
    assert a.keys() == b.keys()
    for name in a:
        assert np.array_equal(a[name], b[name], equal_nan=True), f"{name} differs by {np.nanmax(np.abs(a[name].astype(float) - b[name].astype(float)))}"
    for (element, output), location in native.generated.reads.items():
        if location in native.ns:
            assert np.array_equal(native.ns[location], plain.ns[location], equal_nan=True), f"{element}.{output}"


@pytest.mark.parametrize("path", ARCHITECTURES)
@pytest.mark.parametrize("dtype,noise", [("float64", "numpy"), ("float32", "pool")])
@pytest.mark.parametrize("batch", [1, 2])  # a batch of one is squeezed away and its broadcasts are hoisted
def test_native_step_is_bit_identical_to_the_numpy_step(path, dtype, noise, batch):
    network = dfc.network(path)
    native, plain = _drive_both(network, steps=40, dtype=dtype, noise=noise, batch=batch, seeds=[3, 4][:batch])
    _assert_identical(native, plain)
    assert native.native.kernels > 0 and native.native.statements > 0


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=architectures(), batch=st.sampled_from([1, 2]))
def test_native_step_is_bit_identical_on_random_architectures(tmp_path, data, batch):
    path = tmp_path / "random.yaml"
    path.write_text(yaml.safe_dump(data))
    network = build_network(dfc.load(path))
    native, plain = _drive_both(network, steps=25, seed=5, batch=batch, seeds=[1, 2][:batch], noise="pool")
    _assert_identical(native, plain)


def test_the_native_step_keeps_numpy_for_what_it_does_not_translate():
    compiled = dfc.compile("architectures/curiosity/curiosity.yaml", dtype="float32", native=True)
    source = compiled.native.python_source
    assert "np.matmul(" in source  # products stay BLAS calls
    assert "np.exp(" in source and "np.tanh(" not in source  # the logistic's exp stays NumPy's (its rounding is NumPy's own)
    assert "np.multiply(" not in source and "np.add(" not in source  # every element-wise call went to C
    assert compiled.native.statements > 400  # of ~600 calls
    assert "int k0(void **P)" in compiled.native.c_source


def test_a_resumed_native_run_is_bit_identical(tmp_path):
    network = dfc.network("examples/working_memory.yaml")
    whole = dfc.compile(network, native=True, noise="pool", seed=2)
    whole.run(30)
    first = dfc.compile(network, native=True, noise="pool", seed=2)
    first.run(12)
    state = first.state_dict()
    second = dfc.compile(network, native=True, noise="pool", seed=9)
    second.load_state_dict(state)
    second.run(18)
    _assert_identical(whole, second)


def test_without_a_c_compiler_the_numpy_step_runs_with_a_warning(tmp_path, monkeypatch):
    monkeypatch.setenv("DFC_CACHE_DIR", str(tmp_path))  # nothing cached: the compiler is needed
    monkeypatch.setenv("CC", "no-such-compiler")
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.warns(RuntimeWarning, match="native kernels are off"):
        compiled = dfc.compile("examples/detection.yaml")
    assert compiled.native is None
    compiled.run(5)  # and it runs
    field = dfc.compile("benchmarks/architectures/scene_like.yaml", native=False)
    assert "taps" not in {c.method for c in field.convolutions}  # a NumPy plan never picks the C-only method
    with pytest.raises(NativeUnavailable, match="no C compiler"):
        dfc.compile("examples/detection.yaml", native=True)


def test_a_compiler_error_is_reported_and_falls_back(tmp_path, monkeypatch):
    fake = tmp_path / "cc"
    fake.write_text("#!/bin/sh\necho 'cc: internal error' >&2\nexit 3\n")
    fake.chmod(0o755)
    monkeypatch.setenv("DFC_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setenv("CC", str(fake))
    with pytest.raises(NativeUnavailable, match="internal error"):
        dfc.compile("examples/detection.yaml", native=True)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fallback = dfc.compile("architectures/curiosity/curiosity.yaml")
    assert fallback.native is None and "taps" not in {c.method for c in fallback.convolutions}  # planned again
    assert any("failed (3)" in str(w.message) for w in caught)


def test_a_native_plan_convolves_small_kernels_tap_by_tap(tmp_path):
    compiled = dfc.compile("architectures/curiosity/curiosity.yaml", dtype="float32", native=True)
    methods = {c.method for c in compiled.convolutions if len(c.shape) == 2}
    assert methods == {"taps", "shared"}  # the paper's kernels (sigma <= 9) go tap by tap
    arch = tmp_path / "dog.yaml"
    arch.write_text(textwrap.dedent("""
        name: dog
        dt: 20 ms
        elements:
          u:
            kind: field
            shape: [100, 100]
            tau: 100 ms
            resting_level: -5
            lateral: {kind: dog, excitatory: {amplitude: 3, sigma: 2}, inhibitory: {amplitude: -1, sigma: 20}}
    """))
    wide = dfc.compile(str(arch), dtype="float32", native=True)
    assert [c.method for c in wide.convolutions] == ["taps", "matrix"]  # each term of a sum by its own method
    plain = CompiledArchitecture(wide.network, wide.generated, 1, wide.dtype, wide.noise_method, wide.noise.seeds, 0.0, native=False)
    for stepper in (wide, plain):
        stepper.run(30)
    assert np.array_equal(wide.read("u"), plain.read("u"))


def test_dfc_native_0_turns_the_kernels_off(monkeypatch):
    monkeypatch.setenv("DFC_NATIVE", "0")
    assert dfc.compile("examples/detection.yaml").native is None
    assert dfc.compile("examples/detection.yaml", native=True).native is not None  # asked for explicitly


def test_the_library_is_built_once_and_cached(tmp_path, monkeypatch):
    monkeypatch.setenv("DFC_CACHE_DIR", str(tmp_path))
    dfc.compile("examples/selection.yaml", native=True)
    libraries = list((tmp_path / "native").glob("step_*.so"))
    assert len(libraries) == 1
    stamp = libraries[0].stat().st_mtime_ns
    dfc.compile("examples/selection.yaml", native=True)
    assert [p.stat().st_mtime_ns for p in (tmp_path / "native").glob("step_*.so")] == [stamp]
    assert not list((tmp_path / "native").glob("*.c"))  # the sources are removed after the build


def test_a_build_removes_what_a_killed_build_left_behind(tmp_path, monkeypatch):
    """Temporary files older than STALE_S are a killed process's leftovers; a fresh one may be a running build's."""
    monkeypatch.setenv("DFC_CACHE_DIR", str(tmp_path))
    native = tmp_path / "native"
    native.mkdir()
    old, fresh = native / "tmpold1234.c", native / "tmpnew5678.so"
    old.write_text("int x;")
    fresh.write_bytes(b"")
    os.utime(old, (time.time() - STALE_S - 60,) * 2)
    dfc.compile("examples/selection.yaml", native=True)
    assert not old.exists() and fresh.exists()


def test_a_kernel_reports_floating_point_errors_as_numpy_does(tmp_path):
    path = tmp_path / "boom.yaml"
    path.write_text(
        "name: boom\ndt: 20 ms\nelements:\n"
        "  u: {kind: field, shape: [4], tau: 100 ms, resting_level: 1, sigmoid: {kind: linear, factor: 1.0e200}}\n"
        "couplings: [{from: u, to: u, gain: 1.0e200}]\n"
    )
    compiled = dfc.compile(str(path), native=True)
    with np.errstate(over="raise"), pytest.raises(FloatingPointError, match="overflow encountered in native kernel"):
        compiled.run(3)
    again = dfc.compile(str(path), native=True)
    with np.errstate(over="warn", invalid="ignore"), pytest.warns(RuntimeWarning, match="overflow"):
        again.run(3)
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("error")
        dfc.compile(str(path), native=True).run(3)  # ignored: nothing raised, nothing warned


def test_masked_copies_and_held_boosts_match(tmp_path):
    """A boost held while stopped is a masked copy (copyto where=) of a mask kept in a register: regression."""
    path = tmp_path / "ramp.yaml"
    path.write_text(
        "name: ramp\ndt: 20 ms\nelements:\n  ready: {kind: input_port}\n  stop: {kind: input_port}\n"
        "  b: {kind: iterative_boost, rate: 0.35 /s, limit: 0.1}\n"
        "couplings:\n  - {from: ready, to: b, slot: ready}\n  - {from: stop, to: b, slot: stop}\n"
    )
    steppers = list(_drive_both(dfc.network(str(path)), steps=0))
    for ready, stop in [(1, 0)] * 10 + [(1, 1)] * 3 + [(1, 0)] * 10 + [(0, 0)]:
        for c in steppers:
            c.set_input("ready", ready)
            c.set_input("stop", stop)
            c.step()
        assert steppers[0].read("b")[0] == steppers[1].read("b")[0]
    _assert_identical(*steppers)


def test_reductions_over_axes_of_length_one(tmp_path):
    path = tmp_path / "r.yaml"
    path.write_text(
        "name: r\ndt: 20 ms\nelements:\n"
        "  a: {kind: field, shape: [1, 6], tau: 100 ms, resting_level: 1}\n"
        "  b: {kind: field, shape: [6], tau: 100 ms, resting_level: -1}\n"
        "  c: {kind: field, tau: 100 ms, resting_level: -1}\n"
        "couplings:\n"
        "  - {from: a, to: b, projection: {mapping: [drop, 0], compression: max}}\n"
        "  - {from: a, to: c, projection: {mapping: [drop, drop], compression: min}}\n"
    )
    native, plain = _drive_both(dfc.network(str(path)), steps=10)
    _assert_identical(native, plain)


def test_parameters_live_in_data_so_a_new_parameter_set_reuses_the_library(tmp_path, monkeypatch):
    monkeypatch.setenv("DFC_CACHE_DIR", str(tmp_path))
    changed = ["memory.tau=150ms", "memory.resting_level=-3"]
    first = dfc.compile("examples/working_memory.yaml", native=True)
    second = dfc.compile(dfc.network(dfc.load("examples/working_memory.yaml", overrides=changed)), native=True)
    assert first.native.c_source == second.native.c_source
    assert len(list((tmp_path / "native").glob("step_*.so"))) == 1  # one build for both
    first.run(50)
    second.run(50)
    assert not np.array_equal(first.read("memory", "activation"), second.read("memory", "activation"))  # new values used
    native, plain = _drive_both(dfc.network(dfc.load("examples/working_memory.yaml", overrides=changed)), steps=30)
    _assert_identical(native, plain)  # and used exactly as the NumPy step uses them


def test_a_fields_start_and_its_noise_window_are_one_loop():
    """S = h + g * sum f, then + the pool-noise window: one pass over the field (statements over the same
    cells share a loop whatever axes of length one their arrays carry); the window's start and the start
    value are read once, before the loop."""
    compiled = dfc.compile("examples/field_2d.yaml", dtype="float32", noise="pool", native=True)
    source = compiled.native.c_source
    offset = re.search(r"const long (d\w+) = \(long\)b\d+\[0\];", source)
    assert offset is not None  # this step's window start, hoisted
    loop = source[offset.end():].split("for (", 1)[1].split("}", 1)[0]
    start, add = [line.strip() for line in loop.splitlines()[1:3]]
    assert re.fullmatch(r"b\d+\[i0\] = h\w+;", start)  # S = G (hoisted)
    assert re.fullmatch(rf"(b\d+)\[i0\] = \(\1\[i0\] \+ b\d+\[{offset.group(1)} \+ i0\]\);", add)  # S = S + window


def test_kernels_take_their_buffers_as_restrict_parameters():
    """GCC trusts restrict on parameters, not on locals: with the buffers as parameters of each kernel's body it
    vectorises without run-time alias checks."""
    source = dfc.compile("examples/field_2d.yaml", dtype="float32", native=True).native.c_source
    assert re.search(r"static __attribute__\(\(noinline\)\) int k0_body\(const double \*restrict b\d+, float \*restrict b\d+", source)
    assert re.search(r"int k0\(void \*\*P\) \{ return k0_body\(\(const double \*\)P\[\d+\], \(float \*\)P\[\d+\]", source)
    assert not re.search(r"\*restrict b\d+ = ", source)  # no restrict locals


def test_consecutive_scalar_groups_with_register_temporaries_compile(tmp_path):
    """Two 0-D statement groups (two sigmoid kinds over single nodes, batch 1) both keep a temporary in a register:
    each is a block of its own, so the C compiles, and the step equals the NumPy step."""
    arch = tmp_path / "nodes.yaml"
    arch.write_text(textwrap.dedent("""
        name: nodes
        dt: 20 ms
        elements:
          a: {kind: field, tau: 100 ms, resting_level: -1, sigmoid: {kind: abs, beta: 10}}
          b: {kind: field, tau: 100 ms, resting_level: -1, sigmoid: {kind: heaviside}}
          c: {kind: field, shape: [10], tau: 100 ms, resting_level: -2, noise: 0.1}
        couplings: [{from: a, to: c}, {from: b, to: c}]
    """))
    native, plain = _drive_both(dfc.network(str(arch)), steps=20, dtype="float32", noise="pool", batch=1, seeds=[3])
    _assert_identical(native, plain)
