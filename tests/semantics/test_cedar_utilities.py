"""dfc.semantics.cedar.utilities (Cedar's Norm, Switch, LinearDynamics, SinusDynamics) against cases computed by
hand from the equations in its docstring (read from Cedar's Norm.cpp, Switch.cpp, LinearDynamics.cpp,
SinusDynamics.cpp)."""

from __future__ import annotations

import math

import numpy as np

from dfc.semantics.cedar.utilities import linear_dynamics, norm, sinus_dynamics, switch


def test_norm_is_the_l2_norm_over_every_cell_and_0d():
    x = np.array([[3.0, 0.0], [0.0, -4.0]])
    assert norm(x).shape == () and float(norm(x)) == 5.0
    assert float(norm(np.array(-2.5))) == 2.5 and float(norm(np.zeros((2, 3)))) == 0.0


def test_switch_blends_by_the_factor_and_make_binary_takes_its_sign():
    a, b = np.array([1.0, 2.0]), np.array([10.0, 20.0])
    assert switch(a, b, 0.25).tolist() == [7.75, 15.5]  # 0.25 a + 0.75 b
    assert switch(a, b, 1.0).tolist() == [1.0, 2.0] and switch(a, b, 0.0).tolist() == [10.0, 20.0]
    assert switch(a, b, 0.25, binary=True).tolist() == [1.0, 2.0]  # sign(0.25) = 1
    assert switch(a, b, -3.0, binary=True).tolist() == [19.0, 38.0]  # sign = -1: -a + 2 b (boost::math::sign)
    assert switch(a, b, 0.0, binary=True).tolist() == [10.0, 20.0]  # sign(0) = 0


def test_linear_and_sinus_dynamics():
    assert float(linear_dynamics(np.array(3.0), -0.1, 1.0)) == 0.2  # -lambda (s - s_des) = 0.1 * 2
    assert float(linear_dynamics(np.array(1.0), -0.1, 1.0)) == 0.0  # at the fixed point
    assert float(sinus_dynamics(np.array(math.pi / 2), -1.0)) == 1.0 and float(sinus_dynamics(np.array(0.0), 5.0)) == 0.0
