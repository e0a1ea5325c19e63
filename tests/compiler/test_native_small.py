"""Many small elements without call overhead (issue 16, docs/speed.md): the native kernels run cyclic
convolutions tap by tap, sums in NumPy's own order and the guards on the first step, so a COSIVINA-like
architecture's step is a few kernel calls; the step stays bit-identical to the NumPy step of its plan."""

from __future__ import annotations

import re
import textwrap

import numpy as np
import pytest
from test_native import _assert_identical, _drive_both

import dfc
from dfc.compiler.compiled import CompiledArchitecture
from dfc.compiler.convolution import available_methods, make_convolution
from dfc.compiler.native_ir import Access, Reduce, Untranslatable, sum_order
from dfc.ir.ops import View
from dfc.lang.schema import GaussKernel
from dfc.semantics.convolution import reference_convolve
from dfc.semantics.kernels import kernel_terms

COSIVINA_LIKE = textwrap.dedent("""
    name: cosivina_like
    dt: 1 ms
    elements:
      s:
        kind: field
        shape: [100]
        tau: 10 ms
        resting_level: -5
        sigmoid: {kind: exp, beta: 4}
        noise: {strength: 0.5}
      r:
        kind: field
        shape: [37]
        tau: 10 ms
        resting_level: -3
        sigmoid: {kind: exp, beta: 2}
      odd:
        kind: field
        shape: [7]
        tau: 10 ms
        resting_level: -1
      long:
        kind: field
        shape: [300]
        tau: 10 ms
        resting_level: -2
      c:
        kind: field
        shape: [37, 100]
        tau: 10 ms
        resting_level: -4
        sigmoid: {kind: exp, beta: 2}
      stim:
        kind: gauss_input
        shape: [37, 100]
        center: [10, 5]
        sigma: [3, 3]
        amplitude: 6
      s_s:
        kind: convolution
        shape: [100]
        kernel: [{kind: gauss, amplitude: 20, sigma: 4, limit: 6, discretization: cosivina},
                 {kind: gauss, amplitude: -15, sigma: 8, limit: 3, discretization: cosivina}]
        border: cyclic
        starts_silent: true
      r_r:
        kind: convolution
        shape: [37]
        kernel: [{kind: gauss, amplitude: 5, sigma: 3, limit: 3, discretization: cosivina}]
        border: cyclic
      c_c:
        kind: sum
        shape: [37, 100]
      c_vertical:
        kind: projection
        shape: [100]
        mapping: [drop, 0]
        compression: sum
      c_horizontal:
        kind: projection
        shape: [37]
        mapping: [0, drop]
        compression: sum
      c_full:
        kind: projection
        shape: []
        mapping: [drop, drop]
        compression: sum
      long_full:
        kind: projection
        shape: []
        mapping: [drop]
        compression: sum
      odd_full:
        kind: projection
        shape: []
        mapping: [drop]
        compression: sum
    couplings:
    - {from: stim, to: c}
    - {from: s, to: s_s}
    - {from: s_s, to: s}
    - {from: r, to: r_r}
    - {from: r_r, to: r}
    - {from: c, to: c_c, kernel: [{kind: gauss, amplitude: 2.5, sigma: 2, limit: 3, discretization: cosivina}],
       border: cyclic, starts_silent: true}
    - {from: c, to: c_c, projection: {mapping: [drop, drop]}, gain: -0.01, starts_silent: true}
    - {from: c_c, to: c}
    - {from: c, to: c_vertical}
    - {from: c, to: c_horizontal}
    - {from: c, to: c_full}
    - {from: c_horizontal, to: r, gain: 0.1, kernel: [{kind: gauss, sigma: 2}], border: cyclic}
    - {from: c_vertical, to: s, gain: 0.2, kernel: [{kind: gauss, sigma: 3}], border: cyclic}
    - {from: c_full, to: odd, gain: 0.01}
    - {from: odd, to: odd_full}
    - {from: odd_full, to: long, gain: 0.5}
    - {from: long, to: long_full}
    - {from: long_full, to: s, gain: -0.001}
""")


@pytest.fixture
def cosivina_like(tmp_path):
    path = tmp_path / "cosivina_like.yaml"
    path.write_text(COSIVINA_LIKE)
    return dfc.network(str(path))


@pytest.mark.parametrize("dtype", ["float32", "float64"])
@pytest.mark.parametrize("batch", [1, 2])
def test_a_cosivina_like_step_is_few_kernels_and_bit_identical(cosivina_like, dtype, batch):
    native, plain = _drive_both(cosivina_like, steps=30, dtype=dtype, noise="philox", batch=batch, seeds=[3, 4][:batch])
    _assert_identical(native, plain)
    cyclic = [c.method for c in native.convolutions if c.border == "cyclic"]
    assert cyclic and set(cyclic) == {"taps"}  # every cyclic kernel here tap by tap
    step = native.native.python_source.split("def step(first):")[1]
    # sums, convolutions and the silent first step all run in the kernels: the only NumPy calls left are the
    # logistic's exp (its float32 rounding is NumPy's own)
    assert set(re.findall(r"np\.[a-z_.]+\(", step)) == {"np.exp("}
    assert "_FIRST[0] = first" in step and "if first:" not in step.split("outputs()", 1)[1]


def test_the_numpy_plan_keeps_its_methods(cosivina_like):
    """The NumPy-only step never picks taps (slow as NumPy): it is the same plan as before this change."""
    plain = dfc.compile(cosivina_like, native=False)
    assert "taps" not in {c.method for c in plain.convolutions}
    assert "np.add.reduce" in plain.source


@pytest.mark.parametrize("shape", [(37,), (100,), (30, 20), (24, 24)])
@pytest.mark.parametrize("sigma", [1.5, 4.0])
def test_cyclic_taps_equal_the_reference(shape, sigma):
    terms = kernel_terms(GaussKernel(kind="gauss", sigma=[sigma], amplitude=-2.0), shape, "cyclic")
    if any(len(t) > n for t, n in zip(terms[0].taps, shape)):  # a kernel longer than its axis: not offered
        assert "taps" not in available_methods(terms, shape, "cyclic", native=True)
        return
    x = np.random.default_rng(7).standard_normal((2,) + shape)
    got = make_convolution("taps", "c", terms, shape, "cyclic", 2, np.float64).apply(x)
    assert np.abs(got - reference_convolve(x, terms, "cyclic")).max() <= 1e-12


def _sum_case(shape: tuple[int, ...], axes: tuple[int, ...], strides: tuple[int, ...]) -> Reduce:
    kept = tuple(n for d, n in enumerate(shape) if d not in axes)
    out_strides = tuple(int(np.prod(kept[d + 1:])) for d in range(len(kept)))
    f = np.dtype(np.float32)
    return Reduce("sum", Access(0, f, 0, out_strides), Access(1, f, 0, strides), shape, axes)


def test_sums_take_numpy_s_order_or_stay_numpy():
    assert sum_order(_sum_case((2, 100), (1,), (100, 1))) == "pairwise"
    assert sum_order(_sum_case((2, 30, 20), (2,), (600, 20, 1))) == "pairwise"
    assert sum_order(_sum_case((2, 30, 20), (1, 2), (600, 20, 1))) == "pairwise"
    assert sum_order(_sum_case((2, 30, 20), (1,), (600, 20, 1))) == "sequential"
    assert sum_order(_sum_case((2, 30, 20), (1,), (600, 1, 30))) == "pairwise"  # a transposed source
    with pytest.raises(Untranslatable):  # no contiguous axis: NumPy's iteration order is not mirrored
        sum_order(_sum_case((2, 30, 20), (1,), (1200, 40, 2)))


@pytest.mark.parametrize("n", [1, 7, 8, 9, 100, 128, 129, 300, 1000, 10000])
def test_a_kernel_sum_is_numpy_s_sum_bit_for_bit(tmp_path, n):
    """Sums of every length class of NumPy's pairwise summation (under 8, one block, halved), both dtypes, with
    values of very different magnitudes (where the order shows) and only negative zeros (where the start shows)."""
    path = tmp_path / "sums.yaml"
    path.write_text(textwrap.dedent(f"""
        name: sums
        dt: 1 ms
        elements:
          u: {{kind: field, shape: [{n}], tau: 10 ms, resting_level: 0, sigmoid: {{kind: linear}}}}
          total: {{kind: projection, shape: [], mapping: [drop], compression: sum}}
          v: {{kind: field, shape: [], tau: 10 ms, resting_level: 0}}
        couplings:
        - {{from: u, to: total}}
        - {{from: total, to: v}}
    """))
    rng = np.random.default_rng(n)
    for dtype in ("float32", "float64"):
        native = dfc.compile(str(path), dtype=dtype, native=True)
        assert "np.add.reduce" not in native.native.python_source
        for values in (rng.standard_normal(n) * 10.0 ** rng.uniform(-4, 4, n), np.full(n, -0.0)):
            native.read("u", "activation")[...] = values
            native.refresh_outputs()
            native.step()
            plain = CompiledArchitecture(native.network, native.generated, 1, native.dtype, native.noise_method, native.noise.seeds, 0.0, native=False)
            plain.read("u", "activation")[...] = values
            plain.refresh_outputs()
            plain.step()
            assert np.array_equal(native.read("total"), plain.read("total"))
            assert native.read("total").tobytes() == plain.read("total").tobytes()  # the sign of a zero too


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_the_kernels_pairwise_sum_is_numpy_s_at_every_length(dtype):
    """The kernels' pairwise sum (blocks of a run up to 4096 summed first, then combined in the halving's order;
    longer runs halved) as the kernels use it (``0 + pairwise(run)``) against ``np.add.reduce`` on every length to 600 and lengths up to 70 000 around the
    block and halving boundaries, at offsets that misalign the run."""
    import ctypes

    from dfc.compiler.cbuild import NativeUnavailable, library_path
    from dfc.compiler.native_c import _PAIRWISE

    c = {np.float32: "float", np.float64: "double"}[dtype]
    source = _PAIRWISE.replace("T", c) + f"\nvoid sums(const {c} *a, long n, long count, {c} *out) {{ for (long k = 0; k < count; k++) out[k] = ({c})0 + dfc_pairwise_{c}(a + k, n); }}\n"
    try:
        lib = ctypes.CDLL(str(library_path(source)))
    except NativeUnavailable as exc:
        pytest.skip(str(exc))
    lib.sums.argtypes = [ctypes.c_void_p, ctypes.c_long, ctypes.c_long, ctypes.c_void_p]
    rng = np.random.default_rng(3)
    a = (rng.standard_normal(70_010) * 10.0 ** rng.uniform(-4, 4, 70_010)).astype(dtype)
    lengths = list(range(0, 601)) + [1023, 1024, 1025, 2047, 2048, 2049, 4095, 4096, 4097, 4104, 8191, 8192, 8193, 10_000, 60_000, 70_000]
    out = np.empty(3, dtype)
    for n in lengths:
        lib.sums(a.ctypes.data, n, 3, out.ctypes.data)
        expected = np.array([np.add.reduce(a[k:k + n]) for k in range(3)], dtype)
        assert out.tobytes() == expected.tobytes(), n


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize("shape", [(100,), (37, 100), (24, 24)])
def test_a_cyclic_fft_is_scipy_s_fft_bit_for_bit(dtype, shape):
    """A cyclic FFT convolution calls pocketfft's r2c/c2r directly (without scipy.fft's argument handling): the
    same numbers as scipy.fft.rfftn/irfftn, written into the destination or added to it."""
    import scipy.fft

    from dfc.ir.convolution import POCKETFFT

    if not POCKETFFT:
        pytest.skip("this scipy has no scipy.fft._pocketfft.pypocketfft")
    terms = kernel_terms(GaussKernel(kind="gauss", sigma=[2.0], amplitude=3.0), shape, "cyclic")
    conv = make_convolution("fft", "c", terms, shape, "cyclic", 2, dtype)
    x = np.random.default_rng(5).standard_normal((2,) + shape).astype(dtype)
    axes = tuple(range(1, len(shape) + 1))
    spectrum = conv.method.emit(View("x"), View("out"), accumulate=False).constants["c_k"]
    expected = scipy.fft.irfftn(scipy.fft.rfftn(x, s=shape, axes=axes) * spectrum, s=shape, axes=axes)
    got = conv.apply(x)
    assert got.dtype == dtype and np.array_equal(got, expected)
    assert np.abs(got - reference_convolve(x.astype(float), terms, "cyclic")).max() <= (1e-4 if dtype == np.float32 else 1e-12)


def test_the_exp_sigmoid_is_the_default_bit_identical_in_c_and_close_to_tanh(cosivina_like, monkeypatch):
    """The exp form of the logistic (dfc/compiler/sigmoid.py) is the default; the C step equals its plan's NumPy
    step bit for bit, and the tanh form (``DFC_SIGMOID=tanh`` or ``sigmoid="tanh"``) follows the same
    trajectory to 1e-12 in float64."""
    from dfc.compiler.compiled import compile_network

    native, plain = _drive_both(cosivina_like, steps=30, dtype="float64", noise="philox", seeds=[3])
    _assert_identical(native, plain)
    assert "np.tanh(" not in native.generated.source and "np.exp(" in native.generated.source
    monkeypatch.setenv("DFC_SIGMOID", "tanh")
    tanh_env = compile_network(cosivina_like, native=True, noise="philox", seed=3)
    assert "np.exp(" not in tanh_env.generated.source and "np.tanh(" in tanh_env.generated.source
    monkeypatch.delenv("DFC_SIGMOID")
    default = compile_network(cosivina_like, native=True, noise="philox", seed=3)
    tanh_form = compile_network(cosivina_like, native=True, noise="philox", seed=3, sigmoid="tanh")
    for stepper in (default, tanh_form):
        stepper.run(30)
    for name in default.state_names():
        assert np.abs(default.ns[name] - tanh_form.ns[name]).max() <= 1e-12, name
    with pytest.raises(ValueError, match="sigmoid form `fast`"):
        compile_network(cosivina_like, sigmoid="fast")
