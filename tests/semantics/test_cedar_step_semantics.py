"""dfc.semantics.cedar: each Cedar step function against cases computed by hand from the equations in its
docstring (read from Cedar's source)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dfc.semantics.cedar import convolution_input, elementwise, rate_code, slicing, sources


def test_component_multiply_scalars_and_matrices():
    a, b = np.array([1.0, 2.0, 3.0]), np.array([2.0, 0.5, -1.0])
    assert list(elementwise.component_multiply([a, np.array(2.0), b])) == [4.0, 2.0, -6.0]
    assert elementwise.component_multiply([np.array(3.0), np.array(-2.0)]) == -6.0
    with pytest.raises(ValueError, match="different sizes"):
        elementwise.component_multiply([a, np.ones(2)])


def test_flip():
    x = np.arange(6.0).reshape(2, 3)
    assert elementwise.flip(x, [False, True]).tolist() == [[2, 1, 0], [5, 4, 3]]
    assert elementwise.flip(x, [True, True]).tolist() == [[5, 4, 3], [2, 1, 0]]
    assert elementwise.flip(np.arange(3.0), [False]).tolist() == [0, 1, 2]


def test_threshold_is_strict_below_and_inclusive_above():
    x = np.array([-1.0, 0.0, 0.5, 1.0, 2.0])
    assert elementwise.threshold(x, 0.0, 1.0).tolist() == [0, 0, 1, 1, 0]
    assert elementwise.threshold(x, 0.0, 1.0, apply_upper=False).tolist() == [0, 0, 1, 1, 1]
    assert elementwise.threshold(x, 0.0, 1.0, False, False).tolist() == x.tolist()


def test_normalization():
    x = np.array([3.0, -4.0])
    assert elementwise.normalization(x).tolist() == [0.6, -0.8]
    assert elementwise.normalization(x, "L1Norm").tolist() == [3 / 7, -4 / 7]
    assert elementwise.normalization(x, "InfinityNorm").tolist() == [0.75, -1.0]
    assert elementwise.normalization(np.zeros(3)).tolist() == [0, 0, 0]  # a zero norm counts as 1
    cube = np.ones((2, 2, 4))
    assert np.allclose(elementwise.normalization(cube, "L1Norm", [False, False, True]), 0.25)
    with pytest.raises(ValueError, match="does not implement"):
        elementwise.normalization(np.ones((2, 2)), "L2Norm", [True, False])


def test_transfer_function_uses_dfcs_sigmoids():
    from dfc.lang.schema import Sigmoid  # noqa: F401  (the spec type the importer writes)

    class Spec:
        kind, beta, threshold = "abs", 100.0, 0.0

    y = elementwise.transfer_function(np.array([0.0, 0.01]), Spec())
    assert y[0] == 0.5 and y[1] == pytest.approx(0.5 * (1 + 1 / 2))


def test_matrix_slice_absolute_and_center():
    x = np.arange(10.0)
    assert slicing.matrix_slice(x, [2], [5]).tolist() == [2, 3, 4]
    assert slicing.matrix_slice(x, [5], [2]).tolist() == [2, 3, 4]  # swapped
    assert slicing.matrix_slice(x, [4], [4]).tolist() == [4]  # an empty range grows by one
    assert slicing.matrix_slice(x, [10], [10]).tolist() == [9]
    # Center: a window of 4 around 10//2 = 5: lower = 5 - (4 - 2) + 0 = 3, upper = 5 + 2 = 7
    assert slicing.matrix_slice(x, [0], [4], "Center").tolist() == [3, 4, 5, 6]
    # window 3, offset 1: lower = 5 - (3 - 1) + 1 = 4, upper = 5 + 1 = 6 (the offset moves the start only)
    assert slicing.matrix_slice(x, [1], [3], "Center").tolist() == [4, 5]
    assert slicing.slice_range(10, 1, 3, "Center") == (4, 6)


def test_scalars_and_vectors():
    assert slicing.scalars_to_vector([1.5, None, -2.0]).tolist() == [1.5, 0.0, -2.0]
    assert slicing.vector_to_scalars(np.array([1.0, 2.0])) == [1.0, 2.0]
    assert sources.const_vector(4, [1, 2]).tolist() == [1, 2, 0, 0]
    assert sources.const_matrix([2, 3], 0.5).tolist() == [[0.5] * 3] * 2


def test_box_input():
    box = sources.box_input([3, 5], 2.0, -1.0, [2, 10], [1, 3])
    assert box.tolist() == [[-1] * 5, [-1, -1, -1, 2, 2], [-1, -1, -1, 2, 2]]
    assert (sources.box_input([4], 2.0, 0.0, [2], [4]) == 0).all()  # left bound at the size: no box


def test_spatial_template():
    t = sources.spatial_template(5, 5, 0.0, 0.25, 0.0, 1.0)
    assert t[2, 2] == 0.0  # the centre cell
    # cell (3, 2): x = 1, y = 0: θ = 0, r = 0 -> exp(0) = 1; cell (1, 2): θ = π -> exp(-½ π²/0.0625)
    assert t[3, 2] == 1.0 and t[1, 2] == pytest.approx(math.exp(-0.5 * math.pi**2 / 0.0625))
    assert t[4, 2] == pytest.approx(math.exp(-0.5 * math.log(2) ** 2))


def test_space_to_rate_code_relaxes_to_the_centre_of_mass_with_substeps():
    a = np.zeros(11)
    a[7] = 1.0
    p = rate_code.ramp(11, 0.0, 10.0)
    assert rate_code.space_to_rate_fixed_point(a, p) == 7.0
    # h s / tau = 20 * 1 / 100 < 2: one Euler step of 20 ms, x = 0 + 20/100 (−1·0 + 7) = 1.4
    assert rate_code.space_to_rate_step(0.0, a, p, 20.0, 100.0) == pytest.approx(1.4)
    # s = 30: h s / tau = 20 ≥ 2 -> h = tau / s = 10/3 ms, T = 6, h_r = 0, v = 0: x jumps to o/s
    big = 30 * a
    assert rate_code.space_to_rate_step(3.0, big, p, 20.0, 100.0) == pytest.approx(7.0)
    assert rate_code.space_to_rate_step(3.0, big, p, 20.0, 100.0, jump=True) == 7.0
    none = np.zeros(11)
    assert rate_code.space_to_rate_step(2.0, none, p, 20.0) == 2.0  # no input: the state holds
    assert rate_code.space_to_rate_fixed_point(none, p) == 0.0 and math.isnan(rate_code.space_to_rate_fixed_point(none, p, True))


def test_rate_matrix_to_space_code():
    out = rate_code.rate_matrix_to_space_code(np.array([0.0, 0.5, 1.0, 1.5, np.nan]), 0.0, 1.0, 5)
    assert out.shape == (5, 5)
    assert out.tolist()[:3] == [[1, 0, 0, 0, 0], [0, 0, 1, 0, 0], [0, 0, 0, 0, 1]]
    assert out[3].sum() == 0 and out[4].sum() == 0  # out of range and NaN place nothing
    v = rate_code.rate_matrix_to_space_code(np.array([[0.26]]), 0.0, 1.0, 5, values=np.array([[3.0]]))
    assert v.shape == (1, 1, 5) and v[0, 0].tolist() == [0, 3, 0, 0, 0]  # round(0.26 * 4) = 1


def test_convolution_kernel_input_takes_precedence():
    x = np.array([0.0, 1.0, 0.0, 0.0])
    listed = [np.array([1.0, 1.0, 1.0])]
    # a true convolution: an impulse at 1 reproduces the kernel centred there
    assert convolution_input.convolution(x, np.array([1.0, 2.0, 3.0]), listed).tolist() == [1.0, 2.0, 3.0, 0.0]
    assert convolution_input.convolution(x, None, listed).tolist() == [1.0, 1.0, 1.0, 0.0]
    assert convolution_input.convolution(x, None, []).tolist() == x.tolist()  # no kernel: Cedar copies
    # k(d = -1) = 1: out[i] = x[i + 1], wrapping
    assert convolution_input.convolve_with_kernel(np.array([0.0, 0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0]), "cyclic").tolist() == [0.0, 0.0, 1.0, 0.0]


def test_remove_mean_and_scalar_division():
    assert elementwise.remove_mean(np.array([[1.0, 2.0], [3.0, 6.0]])).tolist() == [[-2, -1], [0, 3]]
    assert elementwise.scalar_division(np.array([1.0, -2.0]), 4.0).tolist() == [0.25, -0.5]
    assert elementwise.scalar_division(np.array([1.0]), 1e-8).tolist() == [1e6]  # |d| <= FLT_EPSILON: d -> 1e-6
    assert elementwise.scalar_division(np.array([1.0]), 1e-8, treat_zero=False).tolist() == [1e8]


def test_matrix_type_converter_is_the_identity():
    x = np.array([[1.5, -2.0]])
    assert np.array_equal(elementwise.matrix_type_converter(x), x)


def test_the_older_spatial_template_by_hand():
    """SpatialTemplate.cpp at 58e892d: out = (1 - w) g + w s f(x), theta = atan2(y, s x), no mu_th, (x, y) swapped when horizontal."""
    from dfc.semantics.cedar.templates import spatial_template_sigmoid

    def identity(x):
        return x

    sigma_th = 0.5
    back = 0.5 * np.exp(-0.5 * np.pi**2 / sigma_th**2)  # x = -1, y = 0: theta = pi
    t = spatial_template_sigmoid(3, 3, sigma_th, 0.0, 1.0, 0.5, identity)
    assert t[2, 1] == 1.0  # x = 1, y = 0: theta 0, r = ln 1 = mu_r: g = 1; + 0.5 f(1)
    assert abs(t[0, 1] - (back - 0.5)) <= 1e-15  # the sigmoid subtracts on the other side
    assert t[1, 1] == 0.0  # the centre: g = 0, f(0) = 0
    inverted = spatial_template_sigmoid(3, 3, sigma_th, 0.0, 1.0, 0.5, identity, invert_sides=True)
    assert inverted[0, 1] == 1.0 and abs(inverted[2, 1] - (back - 0.5)) <= 1e-15  # s = -1: the cone along -x, -f(x)
    turned = spatial_template_sigmoid(3, 3, sigma_th, 0.0, 1.0, 0.5, identity, horizontal=True)
    assert turned[1, 2] == 1.0 and np.array_equal(turned, t.T)
