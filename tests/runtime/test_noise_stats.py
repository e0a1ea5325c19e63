"""The counter-based generator (``philox``, the default): Random123's known answers, the moments and the
distribution of its numbers, no correlation between cells, steps, elements or seeds, and streams that are
pure functions of (seed, element path, counter): batches, reseeding and checkpoints continue them exactly.

Bounds are five standard errors of the statistic under the hypothesis (a fixed seed: the test is
deterministic, and a generator off by more than that fails it)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from dfc.semantics import philox
from dfc.semantics.noise import DEFAULT, NoiseSource

CELLS = 1_000_000  # one "field" of 10^6 cells; ten of its steps are the 10^7 numbers


def _steps(seed: int, path: str, steps: int, cells: int = CELLS) -> np.ndarray:
    """(steps, cells) numbers of one element's stream, drawn as the step draws them (scale 1)."""
    source = NoiseSource([seed], np.float32, "philox")
    add = source.adder(path, (cells,), 1.0)
    out = np.zeros((steps, 1, cells), np.float32)
    for t in range(steps):
        add(out[t])
    return out[:, 0]


@pytest.fixture(scope="module")
def ten_million() -> np.ndarray:
    return _steps(11, "field u", 10)


def test_philox_is_the_default_generator():
    assert DEFAULT == "philox"
    assert NoiseSource([0], np.float64).method == "philox"


@pytest.mark.parametrize("counter,key,expected", [
    ((0, 0, 0, 0), (0, 0), (0x6627E8D5, 0xE169C58D, 0xBC57AC4C, 0x9B00DBD8)),
    ((0xFFFFFFFF,) * 4, (0xFFFFFFFF,) * 2, (0x408F276D, 0x41C83B0E, 0xA20BC7C6, 0x6D5451FD)),
    ((0x243F6A88, 0x85A308D3, 0x13198A2E, 0x03707344), (0xA4093822, 0x299F31D0), (0xD16CFE09, 0x94FDCCEB, 0x5001E420, 0x24126EA1)),
])
def test_philox_meets_the_random123_known_answers(counter, key, expected):
    words = philox.philox4x32(tuple(np.array([c], np.uint64) for c in counter), philox.round_keys(np.uint32(key[0]), np.uint32(key[1])))
    assert tuple(int(w[0]) for w in words) == expected


def test_moments_of_ten_million_numbers(ten_million):
    x = ten_million.astype(np.float64).ravel()
    n = x.size
    assert n >= 10**7
    mean, var = x.mean(), x.var()
    z = (x - mean) / np.sqrt(var)
    skew, kurt = np.mean(z**3), np.mean(z**4) - 3.0
    assert abs(mean) < 5 / np.sqrt(n)
    assert abs(var - 1.0) < 5 * np.sqrt(2.0 / n)
    assert abs(skew) < 5 * np.sqrt(6.0 / n)
    assert abs(kurt) < 5 * np.sqrt(24.0 / n)


def test_tails_hold_the_normal_share(ten_million):
    """P(|xi| > 4) = 6.334e-5: the count among 10^7 numbers is binomial around 633 (sd 25)."""
    x = ten_million.ravel()
    expected = x.size * 2 * stats.norm.sf(4.0)
    count = np.count_nonzero(np.abs(x) > 4.0)
    assert abs(count - expected) < 5 * np.sqrt(expected)
    assert np.abs(x).max() < 6.7  # the transform's reach: sqrt(-2 log 2^-32) = 6.66


def test_kolmogorov_smirnov_against_the_standard_normal(ten_million):
    x = ten_million.ravel()
    result = stats.kstest(x, "norm")
    # the 1e-3 quantile of the KS distance at n = 10^7: 1.95 / sqrt(n)
    assert result.statistic < 1.95 / np.sqrt(x.size), result


def _uncorrelated(a: np.ndarray, b: np.ndarray) -> None:
    a, b = a.astype(np.float64).ravel(), b.astype(np.float64).ravel()
    assert a.size >= 10**6
    r = np.corrcoef(a, b)[0, 1]
    assert abs(r) < 5 / np.sqrt(a.size), r
    # and no dependence of magnitudes (a Box-Muller pair shares its radius: its squares must not correlate)
    r2 = np.corrcoef(a * a, b * b)[0, 1]
    assert abs(r2) < 5 / np.sqrt(a.size), r2


def test_neighbouring_cells_are_uncorrelated(ten_million):
    x = ten_million
    _uncorrelated(x[:, :-1], x[:, 1:])  # cells i and i + 1 of every step
    m = philox.blocks(x.shape[1])
    _uncorrelated(x[:, :m], x[:, m : 2 * m])  # the two numbers of one Box-Muller pair (words 0 and 1)
    _uncorrelated(x[:, :m], x[:, 2 * m : 3 * m])  # two words of one Philox block


def test_successive_steps_are_uncorrelated(ten_million):
    _uncorrelated(ten_million[0], ten_million[1])
    _uncorrelated(ten_million[:-1], ten_million[1:])


def test_two_elements_and_two_seeds_are_uncorrelated(ten_million):
    _uncorrelated(ten_million[0], _steps(11, "field v", 1)[0])
    _uncorrelated(ten_million[0], _steps(12, "field u", 1)[0])


def test_a_number_is_a_pure_function_of_seed_path_and_counter(ten_million):
    stream = NoiseSource([11], np.float32, "philox")._new_streams("field u", (CELLS,))[0]
    assert np.array_equal(philox.field_normals(stream.keys, 7, CELLS), ten_million[7])


def test_instance_b_of_a_batch_draws_what_a_run_with_seed_b_draws():
    batch = NoiseSource([5, 6, 7], np.float64, "philox")
    alone = NoiseSource([6], np.float64, "philox")
    add_batch, add_alone = batch.adder("u", (4, 5), 0.3), alone.adder("u", (4, 5), 0.3)
    nodes_batch, nodes_alone = batch.scalar_group(["a", "b"], [0.1, 0.2]), alone.scalar_group(["a", "b"], [0.1, 0.2])
    for _ in range(3):
        x, y = np.zeros((3, 4, 5)), np.zeros((1, 4, 5))
        add_batch(x)
        add_alone(y)
        assert np.array_equal(x[1], y[0])
        p, q = np.zeros((3, 2)), np.zeros((1, 2))
        nodes_batch(p)
        nodes_alone(q)
        assert np.array_equal(p[1], q[0])


def test_adding_an_element_leaves_the_others_noise_unchanged():
    one = NoiseSource([3], np.float32, "philox")
    two = NoiseSource([3], np.float32, "philox")
    two.adder("another", (7,), 1.0)
    x, y = np.zeros((1, 9)), np.zeros((1, 9))
    one.adder("u", (9,), 1.0)(x)
    two.adder("u", (9,), 1.0)(y)
    assert np.array_equal(x, y) and np.any(x != 0)


def test_a_checkpoint_resumed_mid_run_continues_the_exact_stream():
    """Fields, and 0-D nodes resumed in the middle of one of their blocks of 4096 steps."""
    def source():
        s = NoiseSource([2, 9], np.float32, "philox")
        return s, s.adder("u", (3, 5), 0.5), s.scalar_group(["a", "b"], [1.0, 2.0])

    def draw(add, nodes, steps):
        out = []
        for _ in range(steps):
            x, p = np.zeros((2, 3, 5), np.float32), np.zeros((2, 2), np.float32)
            add(x)
            nodes(p)
            out.append((x, p))
        return out

    whole, add, nodes = source()
    draw(add, nodes, 10)
    reference = draw(add, nodes, 7)
    first, add1, nodes1 = source()
    draw(add1, nodes1, 10)
    saved = first.state()
    resumed, add2, nodes2 = source()
    draw(add2, nodes2, 3)  # elsewhere in the stream: the state must replace it
    resumed.set_state(saved)
    for (x, p), (y, q) in zip(reference, draw(add2, nodes2, 7)):
        assert np.array_equal(x, y) and np.array_equal(p, q)


def test_reseeding_restarts_every_stream():
    s = NoiseSource([4], np.float64, "philox")
    add = s.adder("u", (6,), 1.0)
    x, y = np.zeros((1, 6)), np.zeros((1, 6))
    add(x)
    add(np.zeros((1, 6)))
    s.reseed([4])
    add(y)
    assert np.array_equal(x, y)


def test_float64_runs_draw_the_float32_numbers():
    """The numbers are float32 values in either dtype (cast exactly): one stream, two precisions."""
    x32, x64 = np.zeros((1, 50), np.float32), np.zeros((1, 50), np.float64)
    NoiseSource([1], np.float32, "philox").adder("u", (50,), 1.0)(x32)
    NoiseSource([1], np.float64, "philox").adder("u", (50,), 1.0)(x64)
    assert np.array_equal(x32.astype(np.float64), x64)


def test_the_transform_is_accurate_to_float32():
    """Box-Muller with our own log, sin and cos against float64 libm on the same words: a few float32 ulps."""
    rng = np.random.default_rng(0)
    ra = rng.integers(0, 2**32, 10**6, dtype=np.uint64).astype(np.uint32)
    rb = rng.integers(0, 2**32, 10**6, dtype=np.uint64).astype(np.uint32)
    za, zb = philox.box_muller(ra, rb)
    # the uniforms as the transform rounds them to float32 (part of its definition), then float64 libm
    u = (((ra >> 1).astype(np.float32) + np.float32(0.5)) * np.float32(2.0**-31)).astype(np.float64)
    rho = np.sqrt(-2.0 * np.log(u))
    q = (rb >> 30).astype(np.float64)
    x = ((rb << 2).view(np.int32).astype(np.float32) * np.float32(philox.ANGLE_SCALE)).astype(np.float64)  # [-pi/4, pi/4)
    angle = q * np.pi / 2 + x
    for z, exact in ((za, rho * np.cos(angle)), (zb, rho * np.sin(angle))):
        error = np.abs(z.astype(np.float64) - exact)
        assert np.max(error / rho) < 4e-7  # relative to the radius: ~ 3 float32 ulps (measured: 1.9e-7)
