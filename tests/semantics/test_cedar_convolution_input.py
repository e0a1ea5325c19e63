"""dfc.semantics.cedar.convolution_input (Cedar's Convolution by its ``kernel`` input) held to OpenCV itself, called
as Cedar's OpenCV engine calls it (cv2.flip, cv2.filter2D with the default or alternate anchor, the border types,
cv2.copyMakeBorder BORDER_WRAP for Cyclic), to cases computed by hand (even kernels, the fold of a kernel larger
than a cyclic input, the cut of one more than twice a zero-bordered input), and ``tap_offsets`` (what the
lowering uses) held to the function."""

from __future__ import annotations

import numpy as np
import pytest

from dfc.semantics.cedar.convolution_input import convolve_with_kernel, tap_offsets
from dfc.semantics.convolution import map_index

cv2 = pytest.importorskip("cv2")  # the oracle: a test dependency (pyproject dev, constraints.txt)
CV_BORDER = {"zero": "BORDER_CONSTANT", "reflect": "BORDER_REFLECT", "replicate": "BORDER_REPLICATE"}


def cedar_via_opencv(x: np.ndarray, k: np.ndarray, border: str, alternate: bool) -> np.ndarray:
    """OpenCV.cpp's cvConvolve for a kernel no larger than the input (no cut, no fold), 1-D as N x 1 columns."""
    x2, k2 = (a.reshape(-1, 1) if a.ndim == 1 else a for a in (x, k))
    flipped = cv2.flip(k2, -1)
    anchor = [s // 2 - 1 if alternate and s % 2 == 0 and s // 2 > 0 else s // 2 for s in flipped.shape]
    point = (anchor[1], anchor[0])  # cv::Point(x = column, y = row)
    if border != "cyclic":
        out = cv2.filter2D(x2, -1, flipped, anchor=point, delta=0.0, borderType=getattr(cv2, CV_BORDER[border]))
    else:
        dh, dw = flipped.shape[0] // 2, flipped.shape[1] // 2
        wrapped = cv2.copyMakeBorder(x2, dh, flipped.shape[0] - dh, dw, flipped.shape[1] - dw, cv2.BORDER_WRAP)
        out = cv2.filter2D(wrapped, -1, flipped, anchor=point, delta=0.0, borderType=cv2.BORDER_DEFAULT)[dh:dh + x2.shape[0], dw:dw + x2.shape[1]]
    return out.reshape(x.shape)


CASES = [((9,), (3,)), ((9,), (4,)), ((8,), (8,)), ((6, 7), (3, 3)), ((6, 7), (2, 4)), ((5, 5), (5, 4)), ((7, 6), (1, 3)), ((4, 9), (4, 2))]


@pytest.mark.parametrize("alternate", [False, True])
@pytest.mark.parametrize("border", ["zero", "cyclic", "reflect", "replicate"])
@pytest.mark.parametrize(("x_shape", "k_shape"), CASES, ids=[f"{a}*{b}" for a, b in CASES])
def test_matches_opencv_as_cedar_calls_it(x_shape, k_shape, border, alternate):
    rng = np.random.default_rng(sum(x_shape) * 10 + sum(k_shape))
    x, k = rng.standard_normal(x_shape), rng.standard_normal(k_shape)
    got = convolve_with_kernel(x, k, border, alternate)
    assert np.abs(got - cedar_via_opencv(x, k, border, alternate)).max() <= 1e-12


def test_by_hand():
    impulse = np.array([0.0, 0.0, 1.0, 0.0, 0.0])
    # a true convolution: an impulse reproduces the kernel, its cell (K - 1) // 2 over the impulse
    assert convolve_with_kernel(impulse, np.array([1.0, 2.0, 3.0])).tolist() == [0, 1, 2, 3, 0]
    assert convolve_with_kernel(impulse, np.array([1.0, 2.0, 3.0, 4.0])).tolist() == [0, 1, 2, 3, 4]  # even: cell 1 at the impulse
    assert convolve_with_kernel(impulse, np.array([1.0, 2.0, 3.0, 4.0]), alternate_even_centre=True).tolist() == [1, 2, 3, 4, 0]  # cell 2
    assert convolve_with_kernel(np.array([1.0, 2.0]), np.array([1.0, 1.0, 1.0]), "reflect").tolist() == [4.0, 5.0]  # 1|1 2|2
    assert convolve_with_kernel(np.array([[1.0, 2.0], [3.0, 4.0]]), np.array(0.5)).tolist() == [[0.5, 1.0], [1.5, 2.0]]  # 0-D: k x


def test_a_kernel_larger_than_a_cyclic_input_is_folded_as_cedar_folds_it():
    # K = 5 onto n = 3: ceil(5/3)·3 - 5 = 1, offset 0: the flipped kernel's cells 0..4 land on 0, 1, 2, 0, 1, anchor 1
    x = np.array([1.0, 0.0, 0.0])
    k = np.array([1.0, 10.0, 100.0, 1000.0, 10000.0])  # flipped: 10000, 1000, 100, 10, 1 -> folded [10010, 1001, 100]
    # out[i] = sum_p folded[p] x[(i + p - 1) mod 3]: x = impulse at 0 -> out[i] = folded[(1 - i) mod 3]
    assert convolve_with_kernel(x, k, "cyclic").tolist() == [1001.0, 10010.0, 100.0]
    # a plain cyclic convolution centres cell 2 on the impulse: [100, 1001, 10010]; Cedar's fold is one cell off (out[i] = plain[i + 1])
    plain = [sum(k[b] * x[(i - (b - 2)) % 3] for b in range(5)) for i in range(3)]
    assert plain == [100.0, 1001.0, 10010.0]
    # K = 7 onto n = 3: 9 - 7 = 2, offset 1: centred as a plain cyclic convolution
    k7 = np.arange(1.0, 8.0)
    assert convolve_with_kernel(x, k7, "cyclic").tolist() == [sum(k7[b] * x[(i - (b - 3)) % 3] for b in range(7)) for i in range(3)]
    with pytest.raises(ValueError, match="Cedar's fold fails"):
        convolve_with_kernel(np.zeros((3, 6)), np.ones((5, 2)), "cyclic")  # rows folded, columns 4 shorter than the input


@pytest.mark.parametrize(("n", "K", "shift"), [(3, 5, 1), (4, 5, 1), (5, 9, 2), (3, 7, 0), (6, 11, 2), (4, 9, 3), (7, 9, 3)])
def test_the_fold_shifts_an_odd_kernel_by_the_stated_cells(n, K, shift):
    """out[i] = plain[i + s], s = (floor(m/2) + floor(K/2) - floor(n/2)) mod n, m = ceil(K/n)·n - K (docs/import-cedar.md)."""
    x, k = np.random.default_rng(n).standard_normal(n), np.random.default_rng(K).standard_normal(K)
    m = -(-K // n) * n - K
    assert (m // 2 + K // 2 - n // 2) % n == shift
    plain = [sum(k[b] * x[(i - (b - K // 2)) % n] for b in range(K)) for i in range(n)]
    assert np.abs(convolve_with_kernel(x, k, "cyclic") - np.roll(plain, -shift)).max() <= 1e-12


def test_a_kernel_more_than_twice_a_zero_bordered_input_is_cut():
    x = np.array([0.0, 1.0])
    k = np.arange(1.0, 7.0)  # K = 6 > 2n = 4: cut to the 5 cells around 3 of the flipped kernel, anchor 2
    for alternate in (False, True):
        # the cut keeps the default centre even with the alternate one: cell (6 - 1) // 2 = 2 over the impulse
        assert convolve_with_kernel(x, k, "zero", alternate).tolist() == [k[1], k[2]]


@pytest.mark.parametrize("border", ["zero", "cyclic", "reflect", "replicate"])
@pytest.mark.parametrize(("x_shape", "k_shape"), CASES + [((3,), (5,)), ((3,), (7,)), ((2,), (6,)), ((3, 4), (5, 4)), ((2, 3), (6, 7))])
def test_tap_offsets_give_the_same_numbers(x_shape, k_shape, border):
    rng = np.random.default_rng(1)
    x, k = rng.standard_normal(x_shape), rng.standard_normal(k_shape)
    x2, k2 = (a.reshape(-1, 1) if a.ndim == 1 else a for a in (x, k))
    folded = border == "cyclic" and any(s > n for s, n in zip(k2.shape, x2.shape))
    try:
        want = convolve_with_kernel(x, k, border, True)
    except ValueError:
        return
    offsets = [tap_offsets(s, n, border, True, folded) for s, n in zip(k2.shape, x2.shape)]
    out = np.zeros_like(x2)
    for (a, b), w in np.ndenumerate(k2):
        for i, j in np.ndindex(*x2.shape):
            p, q = map_index(i + offsets[0][a], x2.shape[0], border), map_index(j + offsets[1][b], x2.shape[1], border)
            if p is not None and q is not None:
                out[i, j] += w * x2[p, q]
    assert np.abs(out.reshape(x.shape) - want).max() <= 1e-12


@pytest.mark.parametrize(("x_shape", "k_shape"), [((2, 3), (3, 1)), ((3, 6), (5, 2)), ((3, 6), (5, 5)), ((3, 6), (2, 7)), ((3,), (9,)), ((4, 4), (5, 6)), ((4, 4), (2, 2))])
def test_fold_fails_says_when_cedars_fold_fails(x_shape, k_shape):
    from dfc.semantics.cedar.convolution_input import fold_fails

    try:
        convolve_with_kernel(np.zeros(x_shape), np.ones(k_shape), "cyclic")
        failed = False
    except ValueError:
        failed = True
    assert fold_fails(x_shape, k_shape) == failed
