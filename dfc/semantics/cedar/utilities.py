"""Cedar's Norm and Switch, and the two attractor dynamics of its robotics steps (LinearDynamics, SinusDynamics).
Each function states its equation and the Cedar file it was read from (the cedar/cedar repository).

* Norm (cedar/processing/steps/Norm.cpp, class id ``cedar.processing.Norm``): input ``input`` (any matrix), output
  ``output``, a 1 x 1 matrix (0-D) holding cv::norm(x) with OpenCV's default type NORM_L2: sqrt(Σ x²) over every
  cell. Cedar stores it in a CV_32F matrix (float32); dfc keeps the float64 value.
* Switch (cedar/processing/steps/Switch.cpp, ``cedar.processing.steps.Switch``): inputs ``input 1``, ``input 2``
  (equal sizes) and ``factor`` (0-D; Cedar reads the matrix's first entry), output ``mixture`` =
  g · (input 1) + (1 − g) · (input 2); with ``make binary`` (default false) g = sign(factor) (boost::math::sign:
  −1, 0 or 1, so a negative factor gives −(input 1) + 2 (input 2)).
* LinearDynamics (cedar/processing/steps/LinearDynamics.cpp, commit 0a961ae): input ``speed`` (0-D), output
  ``acceleration`` = −λ (s − s_des), parameters ``lambda`` (λ, default 0) and ``fixed point`` (s_des, default 0).
* SinusDynamics (cedar/processing/steps/SinusDynamics.cpp, commit 0a961ae): input ``angle`` (0-D), output
  ``angle change`` = −λ sin(φ), parameter ``lambda`` (default 0). That version declares no other parameter; files
  also carry a ``fixed point``, which it does not read.
"""

from __future__ import annotations

import numpy as np


def norm(x: np.ndarray) -> np.ndarray:
    """sqrt(Σ x²) over every cell, 0-D (Norm.cpp: cv::norm, NORM_L2)."""
    x = np.asarray(x, dtype=np.float64)
    return np.asarray(np.sqrt(np.sum(x * x)))


def switch(input_1: np.ndarray, input_2: np.ndarray, factor: float, binary: bool = False) -> np.ndarray:
    """g (input 1) + (1 − g) (input 2), g the factor, or its sign with ``make binary`` (Switch.cpp)."""
    g = float(np.sign(factor)) if binary else float(factor)
    return g * np.asarray(input_1, dtype=np.float64) + (1.0 - g) * np.asarray(input_2, dtype=np.float64)


def linear_dynamics(speed: np.ndarray, lam: float, fixed_point: float) -> np.ndarray:
    """−λ (s − s_des) (LinearDynamics.cpp)."""
    return -lam * (np.asarray(speed, dtype=np.float64) - fixed_point)


def sinus_dynamics(angle: np.ndarray, lam: float) -> np.ndarray:
    """−λ sin(φ) (SinusDynamics.cpp)."""
    return -lam * np.sin(np.asarray(angle, dtype=np.float64))
