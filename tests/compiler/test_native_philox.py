"""The counter-based noise inside the native kernels: the C generator gives the NumPy generator's bits (word by
word, number by number, step by step), and the native step with ``philox`` noise is bit-identical to the
NumPy step on the examples, the paper's architecture, correlated noise, batches and resumed runs."""

from __future__ import annotations

import textwrap

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_equivalence import _max_difference, architectures
from test_native import _assert_identical, _drive_both

import dfc
from dfc.compiler.cbuild import compiler, philox_probe_library
from dfc.graph.network import build_network
from dfc.semantics import philox

pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler")


def _cpu_has_avx2() -> bool:
    try:
        with open("/proc/cpuinfo") as handle:
            return any(line.startswith("flags") and " avx2" in line for line in handle)
    except OSError:
        return False


@pytest.fixture(scope="module", params=[True, False], ids=["vector", "scalar"])
def lib(request):
    """The probe library twice: as the kernels compile it (AVX2 on a CPU that has it) and scalar-only."""
    return philox_probe_library(vector=request.param)


def test_the_vector_path_is_compiled_where_the_cpu_has_avx2():
    assert philox_probe_library(vector=True).dfc_vector() == int(_cpu_has_avx2())
    assert philox_probe_library(vector=False).dfc_vector() == 0


def test_the_c_philox_gives_the_numpy_words(lib):
    rng = np.random.default_rng(1)
    counters = rng.integers(0, 2**32, (2000, 4), dtype=np.uint64).astype(np.uint32)
    keys = rng.integers(0, 2**32, (2000, 2), dtype=np.uint64).astype(np.uint32)
    counters[:2], keys[:2] = [[0] * 4, [0xFFFFFFFF] * 4], [[0, 0], [0xFFFFFFFF] * 2]
    words = philox.philox4x32(tuple(counters[:, i].astype(np.uint64) for i in range(4)), philox.round_keys(keys[:, 0], keys[:, 1]))
    for i in range(len(counters)):
        r = np.zeros(4, np.uint32)
        lib.dfc_philox_block(counters[i].ctypes.data, keys[i].ctypes.data, r.ctypes.data)
        assert list(r) == [int(w[i]) for w in words], i


def test_the_c_box_muller_gives_the_numpy_bits(lib):
    """Random words and the edges: zero, all ones, each quadrant's first and last angle, the sign bit."""
    rng = np.random.default_rng(2)
    edges = np.array([0, 1, 2, 0x3FFFFFFF, 0x40000000, 0x7FFFFFFF, 0x80000000, 0xBFFFFFFF, 0xC0000000, 0xFFFFFFFE, 0xFFFFFFFF], np.uint32)
    ra = np.concatenate([np.repeat(edges, len(edges)), rng.integers(0, 2**32, 10**6, dtype=np.uint64).astype(np.uint32)])
    rb = np.concatenate([np.tile(edges, len(edges)), rng.integers(0, 2**32, 10**6, dtype=np.uint64).astype(np.uint32)])
    na, nb = philox.box_muller(ra, rb)
    for fn in (lib.dfc_box_muller_n, lib.dfc_box_muller8_n):  # scalar; eight lanes (K vectors) and its rest
        za, zb = np.empty(ra.size, np.float32), np.empty(ra.size, np.float32)
        fn(ra.ctypes.data, rb.ctypes.data, za.ctypes.data, zb.ctypes.data, ra.size)
        assert np.array_equal(za.view(np.uint32), na.view(np.uint32)), fn
        assert np.array_equal(zb.view(np.uint32), nb.view(np.uint32)), fn
        assert np.all(np.isfinite(za)) and np.all(np.isfinite(zb))


@pytest.mark.parametrize("cells", [1, 2, 3, 5, 8, 9, 31, 32, 33, 95, 96, 97, 100, 191, 383, 1027, 2051, 10000])
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_the_c_noise_add_is_the_numpy_adders(lib, cells, dtype):
    """dst + xi * scale for every cell count (the four quarters of the cells, chunks of 256 blocks, AVX2 groups
    of eight and their scalar rest), across the 2^32 boundary of the step counter."""
    ctr = np.array([0x12345678, 0x9ABCDEF0, 0xFFFFFFFE, 7], np.uint32)
    keys = philox.round_keys(ctr[0], ctr[1])
    fn = lib.dfc_noise_f_n if dtype == np.float32 else lib.dfc_noise_d_n
    dst = np.random.default_rng(cells).random(cells).astype(dtype)
    for step in (0xFFFFFFFE | 7 << 32, 0xFFFFFFFF | 7 << 32, 8 << 32):
        expected = dst + philox.field_normals(keys, step, cells).astype(dtype) * dtype(0.3)
        fn(ctr.ctypes.data, dst.ctypes.data, cells, 0.3)
        assert np.array_equal(dst, expected), step
    assert list(ctr[2:]) == [1, 8]


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_a_million_counters_of_one_step_give_the_numpy_bits(lib, dtype):
    """One step of a stream of 4,000,037 cells: 1,000,010 Philox blocks (counters), their 4 x 10^6 numbers
    scaled and added bit for bit as the NumPy step does (the last quarter ends 3 cells short of a block)."""
    cells = 4 * 10**6 + 37
    ctr = np.array([0xDEADBEEF, 0x01234567, 41, 3], np.uint32)
    dst = np.random.default_rng(7).standard_normal(cells).astype(dtype)
    expected = dst + philox.field_normals(philox.round_keys(ctr[0], ctr[1]), 41 | 3 << 32, cells).astype(dtype) * dtype(0.7)
    (lib.dfc_noise_f_n if dtype == np.float32 else lib.dfc_noise_d_n)(ctr.ctypes.data, dst.ctypes.data, cells, 0.7)
    assert np.array_equal(dst.view(np.uint32 if dtype == np.float32 else np.uint64), expected.view(np.uint32 if dtype == np.float32 else np.uint64))
    assert list(ctr[2:]) == [42, 3]


@pytest.mark.parametrize("path", ["examples/field_2d.yaml", "examples/working_memory.yaml", "examples/habituation.yaml", "architectures/curiosity/curiosity.yaml"])
@pytest.mark.parametrize("dtype,batch", [("float32", 2), ("float64", 1)])
def test_native_step_with_philox_noise_is_bit_identical(path, dtype, batch):
    native, plain = _drive_both(dfc.network(path), steps=20, dtype=dtype, noise="philox", batch=batch, seeds=[3, 4][:batch])
    _assert_identical(native, plain)
    assert "dfc_noise_" in native.native.c_source  # generated inside the kernels
    assert native.noise.state() == plain.noise.state()  # and the counters advanced alike


def test_correlated_noise_is_generated_in_the_kernels_too(tmp_path):
    arch = tmp_path / "correlated.yaml"
    arch.write_text(textwrap.dedent("""
        name: correlated
        dt: 10 ms
        kernels:
          smooth: {kind: gauss, amplitude: 1.0, sigma: 2}
        elements:
          u: {kind: field, shape: [30, 20], tau: 100 ms, resting_level: -2, noise: {strength: 0.5, kernel: smooth}}
          v: {kind: field, shape: [20], tau: 50 ms, resting_level: -1, noise: 0.3}
        couplings: [{from: u, to: v, projection: {mapping: [drop, 0], compression: sum}}]
    """))
    native, plain = _drive_both(dfc.network(str(arch)), steps=15, dtype="float32", noise="philox", batch=2, seeds=[5, 6])
    _assert_identical(native, plain)
    assert native.native.c_source.count("dfc_pnoise_f(") >= 4  # u and v, two instances each (a call site each)


def test_a_resumed_native_run_with_philox_noise_is_bit_identical():
    network = dfc.network("examples/working_memory.yaml")
    whole = dfc.compile(network, native=True, seed=2)
    whole.run(30)
    first = dfc.compile(network, native=True, seed=2)
    first.run(12)
    state = first.state_dict()
    second = dfc.compile(network, native=True, seed=9)
    second.load_state_dict(state)
    second.run(18)
    _assert_identical(whole, second)
    assert whole.noise_method == "philox"


def test_the_native_step_draws_what_the_reference_interpreter_draws():
    """Same streams, same numbers: the compiled step (kernels) and the reference agree to rounding."""
    network = dfc.network("examples/working_memory.yaml")
    compiled = dfc.compile(network, native=True, seed=4)
    compiled.wait_native()
    reference = dfc.ReferenceInterpreter(network, seed=4)
    assert compiled.native is not None and reference.noise_method == "philox"
    compiled.run(25)
    reference.run(25)
    assert compiled.noise.state() == reference.noise.state()
    assert _max_difference(compiled, reference, network) < 1e-12


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=architectures(), batch=st.sampled_from([1, 2]))
def test_native_step_with_philox_noise_is_bit_identical_on_random_architectures(tmp_path, data, batch):
    (tmp_path / "random.yaml").write_text(yaml.safe_dump(data))
    steppers = _drive_both(build_network(dfc.load(tmp_path / "random.yaml")), steps=15, seed=5, batch=batch, seeds=[1, 2][:batch], noise="philox")
    _assert_identical(*steppers)
