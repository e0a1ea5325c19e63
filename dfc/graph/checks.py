"""Checks on the resolved graph that are not about shapes: Euler stability and elements feeding nothing.

Stability: explicit Euler on du/dt = -u/tau multiplies the deviation by (1 - dt/tau) per step. It
oscillates for dt/tau > 1 and diverges for dt/tau >= 2, so dt/tau >= 2 is an error; dt/tau > 0.5 is
coarse and warns. dt/tau = 1 is legal (Cedar's own validation suite uses it).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from dfc.lang.diagnostics import Diagnostics
from dfc.lang.model import Architecture
from dfc.units import format_duration

if TYPE_CHECKING:
    from dfc.graph.network import Node

WARN_RATIO = 0.5
ERROR_RATIO = 2.0


def _time_constants(spec: Any) -> list[tuple[str, float]]:
    names = ("tau", "tau_build", "tau_decay")
    return [(n, getattr(spec, n)) for n in names if isinstance(getattr(spec, n, None), float)]


def check_stability(architecture: Architecture, diag: Diagnostics) -> None:
    dt = architecture.dt_ms
    for element in architecture.elements.values():
        for name, tau in _time_constants(element.spec):
            ratio = dt / tau
            if ratio >= ERROR_RATIO:
                diag.error(
                    f"`{element.path}`: dt/{name} = {format_duration(dt)}/{format_duration(tau)} = {ratio:.3g}; the Euler step diverges for dt/{name} >= 2",
                    element.location,
                    hint=f"use dt <= {format_duration(tau / 2)} (dt/{name} <= 0.5 is accurate) or a larger {name}",
                    code="unstable",
                )
            elif ratio > WARN_RATIO:
                diag.warning(
                    f"`{element.path}`: dt/{name} = {ratio:.3g} > 0.5; the Euler integration is coarse",
                    element.location,
                    hint=f"dt <= {format_duration(tau / 2)} follows the dynamics closely",
                    code="coarse",
                )


def check_dead_ends(nodes: dict[str, "Node"], diag: Diagnostics) -> None:
    """Warn about processing elements whose output goes nowhere (Cedar files often have some)."""
    read = {sig.node for node in nodes.values() for sigs in node.inputs.values() for sig in sigs}
    for node in nodes.values():
        if node.element is not None and node.kind in ("gain", "projection", "convolution", "sum", "product", "resize") and node.id not in read:
            diag.warning(f"`{node.id}` feeds nothing", node.location, hint="couple it to an element or remove it", code="dead-end")
