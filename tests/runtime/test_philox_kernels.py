"""The two float32 rewrites of the AVX2 Box-Muller (dfc/semantics/philox.py, ``_c_box_muller8``) give the
NumPy stream's bits for every input they can meet: the C kernels' bit-identity tests
(tests/compiler/test_native_philox.py) sample the words; these check the arithmetic for all of them."""

from __future__ import annotations

import numpy as np

from dfc.semantics import philox

_f = np.float32


def test_the_angle_in_one_product_is_exact_for_every_g():
    """x = (g 2^-30 - 1/2) pi/2 (the stream) equals (g - 2^29) (2^-30 pi/2) (the AVX2 kernel) for every
    g = float(rb & (2^30 - 1)): the same two roundings scaled by 2^-30, no result below the normal range."""
    half_pi, scaled = _f(philox.HALF_PI), _f(float(_f(philox.HALF_PI)) * 2.0**-30)
    assert float(scaled) == float(half_pi) * 2.0**-30  # the constant itself is exact
    chunk = 1 << 22
    for start in range(0, 1 << 30, chunk):
        g = np.arange(start, start + chunk, dtype=np.uint32).astype(np.float32)
        stream = (g * _f(2.0**-30) - _f(0.5)) * half_pi
        kernel = (g - _f(2.0**29)) * scaled
        assert np.array_equal(stream.view(np.uint32), kernel.view(np.uint32)), start


def test_u_is_the_exponent_bits_minus_31():
    """u = v 2^-31 with v = float(ra >> 1) + 1/2 >= 1/2: the kernel subtracts 31 from v's exponent field; the
    edges (v = 1/2, the roundings up to 2^31) and a million random words."""
    edges = np.array([0, 1, 2, 3, 2**24 - 1, 2**24, 2**24 + 1, 2**31 - 65, 2**31 - 64, 2**31 - 1], np.uint32)
    n = np.concatenate([edges, np.random.default_rng(3).integers(0, 2**31, 10**6, dtype=np.uint64).astype(np.uint32)])
    v = n.astype(np.float32) + _f(0.5)
    u = v * _f(2.0**-31)
    assert np.array_equal(u.view(np.uint32), v.view(np.uint32) - np.uint32(31 << 23))
    assert u.min() > 0 and np.all(np.isfinite(u)) and u.max() == 1.0
