"""Generate the step function: the network lowered to a ``Plan`` (dfc/ir), rendered by the NumPy backend.

One step (docs/semantics.md):

1. outputs f(u) of every field from the state before the update;
2. every coupling and processing step in topological order, accumulating into input sums;
3. the explicit Euler update of every field, memory trace, boost ramp, slow boost and Hebbian weight.

The source is readable: each statement carries a comment naming the element or coupling it implements.
Work on inputs that are exactly zero (Heaviside/ReLU outputs below threshold, empty memory traces,
closed gates, ports at zero) is skipped with a runtime check, which changes the speed, never the result.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional

import numpy as np

from dfc.compiler.backend import NUMPY, C
from dfc.compiler.numpy_backend import render
from dfc.compiler.sigmoid import DEFAULT as SIGMOID_DEFAULT
from dfc.compiler.sigmoid import exp_sigmoid
from dfc.graph.network import Network
from dfc.ir.convolution import Strided
from dfc.ir.lower import lower
from dfc.ir.plan import ConvChoice, NoiseRequest, Plan


@dataclass
class Generated:
    """A plan and its NumPy source."""

    plan: Plan
    source: str

    @property
    def buffers(self) -> dict:
        return self.plan.buffers

    @property
    def views(self) -> dict:
        return self.plan.views

    @property
    def constants(self) -> dict[str, Any]:
        return self.plan.constants

    @property
    def noise(self) -> list[NoiseRequest]:
        return self.plan.noise

    @property
    def convolutions(self) -> list[ConvChoice]:
        return self.plan.convolutions

    @property
    def reads(self) -> dict[tuple[str, str], str]:
        return self.plan.reads

    @property
    def aliases(self) -> dict[str, str]:
        return self.plan.aliases

    @property
    def initial(self) -> dict[str, Any]:
        return self.plan.initial

    @property
    def row_bounds(self) -> dict[str, tuple[str, str, int]]:
        return self.plan.row_bounds


def generate(network: Network, batch: int = 1, dtype: Any = np.float64, convolution: Optional[str] = None, native: bool = False, sigmoid: str = SIGMOID_DEFAULT) -> Generated:
    """The plan of a network, prepared for the NumPy backend or (``native``) the C backend, and its NumPy source.
    ``sigmoid``: the logistic's form, "exp" (the default) or "tanh" (dfc/compiler/sigmoid.py; they round differently)."""
    backend = C if native else NUMPY
    plan = backend.prepare(lower(network, batch, np.dtype(dtype)), convolution)
    if sigmoid == "exp":
        plan = exp_sigmoid(plan)
    return Generated(plan, render(plan))


__all__ = ["ConvChoice", "Generated", "NoiseRequest", "Strided", "generate"]
