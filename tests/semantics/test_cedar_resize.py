"""dfc.semantics.cedar.resize held to OpenCV's own cv2.resize (LINEAR, NEAREST, AREA, and CUBIC, LANCZOS4),
to hand-computed cases, and dfc's ``resize`` kind held to Cedar's LINEAR (which the importer maps to it)."""

from __future__ import annotations

import cv2  # the oracle: OpenCV itself (a test dependency: pyproject dev, constraints.txt)
import numpy as np
import pytest

from dfc.reference import resize as dfc_resize
from dfc.semantics.cedar.resize import resize

FLAGS = {"LINEAR": cv2.INTER_LINEAR, "NEAREST": cv2.INTER_NEAREST, "AREA": cv2.INTER_AREA, "CUBIC": cv2.INTER_CUBIC, "LANCZOS4": cv2.INTER_LANCZOS4}
# OpenCV computes its weights in float32 (the kernels' even more so): agreement to that precision
TOLERANCE = {"LINEAR": 1e-6, "NEAREST": 0.0, "AREA": 1e-6, "CUBIC": 1e-5, "LANCZOS4": 1e-5}
CASES = [((100,), (50,)), ((80,), (40,)), ((10,), (7,)), ((10,), (23,)), ((3,), (100,)), ((7, 9), (3, 4)), ((7, 9), (20, 31)),
         ((12, 12), (6, 6)), ((12, 12), (5, 17)), ((13, 7), (4, 3)), ((5, 8), (11, 3)), ((80, 60), (80, 60)), ((9, 1), (4, 1))]


def cedar_via_opencv(x: np.ndarray, out: tuple, flag: int) -> np.ndarray:
    """Resize.cpp's compute with OpenCV: 1-D inputs as an N x 1 column, cv::Size(width, height)."""
    if x.ndim == 1:
        return cv2.resize(x.reshape(-1, 1), (1, out[0]), interpolation=flag).reshape(out)
    return cv2.resize(x, (out[1], out[0]), interpolation=flag)


@pytest.mark.parametrize("interpolation", list(FLAGS))
@pytest.mark.parametrize(("shape", "out"), CASES, ids=[f"{s}->{o}" for s, o in CASES])
def test_matches_opencv(interpolation, shape, out):
    x = np.random.default_rng(len(shape) * 100 + out[0]).standard_normal(shape)
    got = resize(x, out, interpolation)
    want = cedar_via_opencv(x, out, FLAGS[interpolation])
    assert got.shape == tuple(out)
    assert np.abs(got - want).max() <= TOLERANCE[interpolation]


def test_hand_computed():
    x = np.array([1.0, 3.0, 5.0, 7.0])
    assert np.allclose(resize(x, [2], "LINEAR"), [2.0, 6.0])  # s = 0.5, 2.5
    assert np.allclose(resize(x, [2], "NEAREST"), [1.0, 5.0])  # floor(t·2)
    assert np.allclose(resize(x, [2], "AREA"), [2.0, 6.0])
    assert np.allclose(resize(np.array([0.0, 1.0]), [4], "LINEAR"), [0.0, 0.25, 0.75, 1.0])  # s = -0.25, 0.25, 0.75, 1.25 clamped
    assert np.allclose(resize(np.array([[1.0, 2.0], [3.0, 4.0]]), [1, 1], "AREA"), [[2.5]])


def test_nd_linear_is_cedars_mapping_with_its_swapped_weights():
    # 3-D 2x2x2 -> 2x2x3 along the last axis: s = t·2/3 = 0, 2/3, 4/3; lo = 0, 0, 1; hi = 0, 1, 1 (clamped)
    x = np.zeros((2, 2, 2))
    x[..., 1] = 1.0
    y = resize(x, [2, 2, 3], "LINEAR")
    # d = 0, 2/3, 1/3: d·x[lo] + (1 - d)·x[hi] = 0, 2/3·0 + 1/3·1, 1/3·1 + 2/3·1
    assert np.allclose(y[0, 0], [0.0, 1 / 3, 1.0])
    with pytest.raises(ValueError, match="LINEAR only"):
        resize(x, [2, 2, 3], "CUBIC")


@pytest.mark.parametrize(("shape", "out"), [c for c in CASES if len(c[0]) <= 2])
def test_dfc_resize_linear_equals_cedars_linear(shape, out):
    """The importer maps LINEAR (1-D, 2-D) to dfc `resize` (linear): the same numbers up to OpenCV's float32 weights."""
    x = np.random.default_rng(7).standard_normal(shape)
    dfc = dfc_resize(x[None], tuple(out), "linear")[0]
    assert np.abs(dfc - resize(x, out, "LINEAR")).max() <= 1e-12
    assert np.abs(dfc - cedar_via_opencv(x, out, cv2.INTER_LINEAR)).max() <= 1e-6


def test_dfc_nearest_is_not_opencvs_nearest():
    """Why NEAREST is not mapped: dfc's nearest is centre-aligned, cv::resize's INTER_NEAREST takes floor(t·scale)."""
    x = np.arange(3.0)
    assert list(dfc_resize(x[None], (2,), "nearest")[0]) == [0.0, 2.0]
    assert list(resize(x, [2], "NEAREST")) == [0.0, 1.0] == list(cedar_via_opencv(x, (2,), cv2.INTER_NEAREST))
