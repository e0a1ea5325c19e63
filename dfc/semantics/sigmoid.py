"""The transfer functions f(u) of docs/language.md, written plainly: the definition the compiler's lowering and
the reference interpreter are held to.

    abs        (1 + beta (u - theta) / (1 + beta |u - theta|)) / 2     (Cedar's AbsSigmoid, dfc's default)
    exp        1 / (1 + exp(-beta (u - theta)))                       (logistic)
    heaviside  1 where u > theta, else 0
    relu       beta max(0, u - theta)                                 (also `semilinear`)
    linear     factor u + offset
"""

from __future__ import annotations

from typing import Any

import numpy as np


def sigmoid(spec: Any, u: np.ndarray) -> np.ndarray:
    """The transfer functions of docs/language.md, as written there."""
    kind = spec.kind
    if kind == "abs":
        x = spec.beta * (u - spec.threshold)
        return 0.5 * (1.0 + x / (1.0 + np.abs(x)))
    if kind == "exp":
        with np.errstate(over="ignore"):
            return 1.0 / (1.0 + np.exp(-spec.beta * (u - spec.threshold)))
    if kind == "heaviside":
        return (u > spec.threshold).astype(u.dtype)
    if kind in ("relu", "semilinear"):
        return spec.beta * np.maximum(0.0, u - spec.threshold)
    return spec.factor * u + spec.offset
