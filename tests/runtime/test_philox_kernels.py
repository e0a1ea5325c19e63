"""The float32 rewrite of the C Box-Muller's angle (dfc/semantics/philox.py, ``_c_box_muller8`` and
``dfc_box_muller``) gives the NumPy stream's bits for every input it can meet: the C kernels' bit-identity
tests (tests/compiler/test_native_philox.py) sample the words; this checks the arithmetic for all of them."""

from __future__ import annotations

import numpy as np

from dfc.semantics import philox

_f = np.float32


def test_the_angle_in_one_product_is_exact_for_every_g():
    """x = (g 2^-30 - 1/2) pi/2 (the stream) equals (g - 2^29) (2^-30 pi/2) (the C kernels) for every
    g = float(rb & (2^30 - 1)): the same two roundings scaled by 2^-30, no result below the normal range."""
    half_pi, scaled = _f(philox.HALF_PI), _f(float(_f(philox.HALF_PI)) * 2.0**-30)
    assert float(scaled) == float(half_pi) * 2.0**-30  # the constant itself is exact
    chunk = 1 << 22
    for start in range(0, 1 << 30, chunk):
        g = np.arange(start, start + chunk, dtype=np.uint32).astype(np.float32)
        stream = (g * _f(2.0**-30) - _f(0.5)) * half_pi
        kernel = (g - _f(2.0**29)) * scaled
        assert np.array_equal(stream.view(np.uint32), kernel.view(np.uint32)), start

