"""The convolution methods (dfc/ir/convolution.py) run as NumPy: ``apply`` executes exactly the operations a
method emits into the step, rendered by the NumPy backend, so tests holding the methods equal test the step."""

from __future__ import annotations

from typing import Sequence

import numpy as np
import scipy.fft

from dfc.compiler.numpy_backend import render_items
from dfc.ir.convolution import METHODS, Convolution, Strided, available_methods, choose_method, estimated_cost_us, symmetric
from dfc.ir.ops import View
from dfc.semantics.kernels import Term


class Runnable:
    """A convolution method that can be run on an array (``apply``)."""

    def __init__(self, method: Convolution):
        self.method = method

    def apply(self, x: np.ndarray) -> np.ndarray:
        """Run the emitted operations on ``x`` (shape (B, *shape)) and return the result."""
        out = np.zeros_like(x)
        code = self.method.emit(View("x"), View("out"), accumulate=False)
        space: dict[str, object] = {"np": np, "scipy": scipy, "x": x, "out": out}
        space.update(code.constants)
        for name, (shape, zeroed) in code.scratch.items():
            space[name] = np.zeros(shape, self.method.dtype) if zeroed else np.empty(shape, self.method.dtype)
        for name, value in list(space.items()):
            if isinstance(value, Strided):
                space[name] = value.build(space)
        exec("\n".join(render_items(code.lines)), space)
        return out


def make_convolution(method: str, name: str, terms: Sequence[Term], shape: Sequence[int], border: str, batch: int, dtype: np.dtype) -> Runnable:
    return Runnable(METHODS[method](name, terms, shape, border, batch, dtype))


__all__ = ["Runnable", "Strided", "available_methods", "choose_method", "estimated_cost_us", "make_convolution", "symmetric"]
