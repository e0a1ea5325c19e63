"""The accuracy of the philox normals' float32 transform (dfc/semantics/philox.py, version 2) against float64 on
the same words, as docs/semantics.md states it: the radius for every value u can take, the normals on a million
random pairs and the edges. The C kernels give these bits exactly (tests/compiler/test_native_philox.py)."""

from __future__ import annotations

import numpy as np

from dfc.semantics import philox

_f = np.float32


def _radius_error(v: np.ndarray) -> tuple[float, float]:
    """Max ulps (of the float32 radius) and max relative error of sqrt(-2 log u), u = v 2^-31, against float64."""
    r32 = np.sqrt(philox.minus_two_log(v)).astype(np.float64)
    r64 = np.sqrt(-2.0 * np.log(v.astype(np.float64) * 2.0**-31))
    assert np.all(r32[r64 == 0] == 0)  # u = 1: radius 0 exactly
    ok = r64 > 0
    if not ok.any():
        return 0.0, 0.0
    err = np.abs(r32[ok] - r64[ok])
    return float(np.max(err / np.spacing(r64[ok].astype(np.float32)))), float(np.max(err / r64[ok]))


def test_the_radius_is_within_one_and_a_half_ulps_for_every_u():
    """Every v = float32(ra >> 1) + 1/2 there is: k + 1/2 below 2^23, then every float32 up to 2^31 (u = 1).
    Measured: 1.45 ulps, 1.3e-7 (version 1, Cephes' logf: 0.97 ulps, 9.8e-8)."""
    worst_ulps = worst_rel = 0.0
    chunk = 1 << 22
    lo, hi = int(_f(2.0**23).view(np.uint32)), int(_f(2.0**31).view(np.uint32))
    halves = (np.arange(s, s + chunk, dtype=np.float64).astype(np.float32) + _f(0.5) for s in range(0, 1 << 23, chunk))
    floats = (np.arange(s, min(s + chunk, hi + 1), dtype=np.uint32).view(np.float32) for s in range(lo, hi + 1, chunk))
    for v in (*halves, *floats):
        ulps, rel = _radius_error(v)
        worst_ulps, worst_rel = max(worst_ulps, ulps), max(worst_rel, rel)
    assert worst_ulps <= 1.5 and worst_rel <= 1.35e-7, (worst_ulps, worst_rel)


def test_the_normals_are_float64_box_muller_to_two_tenths_of_a_millionth_of_the_radius():
    """(xi_a, xi_b) against rho (cos, sin)(q pi/2 + x) in float64 on the transform's own u and angle x (the quadrant's
    rotation exact): measured 1.9e-7 of the radius, 2.8 ulps of the number. The edges: u at its ends, every
    quadrant's first and last angle, the sign bit."""
    rng = np.random.default_rng(11)
    edges = np.array([0, 1, 2, 3, 0x3FFFFFFF, 0x40000000, 0x7FFFFFFF, 0x80000000, 0xBFFFFFFF, 0xC0000000, 0xFFFFFFFE, 0xFFFFFFFF], np.uint32)
    ra = np.concatenate([np.repeat(edges, edges.size), rng.integers(0, 2**32, 10**6, dtype=np.uint64).astype(np.uint32)])
    rb = np.concatenate([np.tile(edges, edges.size), rng.integers(0, 2**32, 10**6, dtype=np.uint64).astype(np.uint32)])
    a, b = philox.box_muller(ra, rb)
    v = (ra >> np.uint32(1)).astype(np.float32) + _f(0.5)
    rho = np.sqrt(-2.0 * np.log(v.astype(np.float64) * 2.0**-31))
    x = ((rb << np.uint32(2)).view(np.int32).astype(np.float32) * _f(philox.ANGLE_SCALE)).astype(np.float64)
    assert np.all(np.abs(x) <= np.pi / 4)
    c, s, q = np.cos(x), np.sin(x), rb >> np.uint32(30)
    ref_a = rho * np.choose(q, [c, -s, -c, s])
    ref_b = rho * np.choose(q, [s, c, -s, -c])
    err = np.maximum(np.abs(a - ref_a), np.abs(b - ref_b))
    assert np.max(err / np.maximum(rho, 1e-30)) <= 2.5e-7
    assert np.max(np.abs(a)) > 6.66  # the tail: u = 2^-32 (ra = 0), angle 0


def test_the_constants_are_the_float32_values_they_stand_for():
    """The C kernels' scaled coefficients are exact scalings (the same float32 digits), -2 ln 2 and the angle's
    scale round as documented; the bounds in this file are version 2's."""
    assert philox.VERSION == 2
    for i, (c, scaled) in enumerate(zip(philox.ATANH_POLY, philox._SCALED_ATANH_POLY)):
        assert float(_f(scaled)) == float(_f(c)) * 16.0 ** -(len(philox.ATANH_POLY) - i)
    assert abs(float(_f(philox.MINUS_TWO_LN2)) / (-2 * np.log(2)) - 1) < 3e-9
    assert float(_f(philox.ANGLE_SCALE)) == float(_f(philox.HALF_PI)) * 2.0**-32
    assert float(np.array(philox.SQRT_HALF_BITS, np.uint32).view(np.float32)) == float(_f(np.sqrt(0.5)))
