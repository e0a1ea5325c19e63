"""The nodes of the resolved graph: an element or a step of a coupling, with its inputs by slot and its shape.

``dfc.graph.network`` builds them (``build_network``); ``dfc.graph.checks`` reads them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Optional

from dfc.lang.diagnostics import Location
from dfc.lang.kinds import KINDS, output_shape
from dfc.lang.model import Element

Shape = tuple[int, ...]


@dataclass(frozen=True)
class Signal:
    """An input to a node: one output of an upstream node."""

    node: str
    output: str
    location: Location


@dataclass
class Node:
    id: str
    kind: str  # an element kind, or a step op ("gain", "kernel", "projection") of a coupling
    spec: Any  # the element's spec, or the Step
    location: Location
    inputs: dict[str, list[Signal]] = field(default_factory=dict)
    shape: Shape = ()
    element: Optional[Element] = None
    starts_silent: bool = False
    label: str = ""  # human-readable: the element path, or the coupling and its step

    @property
    def dynamic(self) -> bool:
        return self.kind in KINDS and KINDS[self.kind].dynamic

    @property
    def in_flow(self) -> bool:
        """Evaluated in phase 2 (topological order): processing steps, sources, ports, and the Hebbian
        element, whose outputs W.post / pre.W read its current inputs."""
        return self.kind not in KINDS or KINDS[self.kind].in_flow

    def output_shape(self, output: str) -> Shape:
        return output_shape(self.kind, self.spec, self.shape, output)
