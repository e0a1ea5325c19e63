"""The ``Plan`` of one step: its buffers, constants and the items of each phase, in order (docs/compiler.md).

Phases (docs/semantics.md): ``outputs`` computes every field's f(u) (after a reset or a load); ``flags`` the zero
flags of the outputs at the start of a step (phase 1); ``flow`` the couplings and processing steps in
topological order (phase 2); ``updates`` the Euler updates of traces, boosts and Hebbian weights (phase 3);
``fields`` the fields' Euler updates, each range followed by its new f(u) (phase 4).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dfc.ir.ops import Buffer, View


@dataclass
class NoiseRequest:
    name: str  # the adder's name in the step
    path: str  # element path (stream key)
    shape: tuple[int, ...]
    scale: float  # added to the input sum: q / sqrt(dt / 1 ms)
    members: tuple[tuple[str, float], ...] = ()  # a group of 0-D fields: (path, scale) per column


@dataclass
class ConvChoice:
    where: str
    kernels: str
    shape: tuple[int, ...]
    border: str
    method: str
    estimated_us: float


PHASES = ("outputs", "flags", "flow", "updates", "fields")


@dataclass
class Plan:
    """Everything a backend needs to run one step of an architecture."""

    name: str  # the architecture's name
    file: str
    dt_ms: float
    batch: int
    dtype: np.dtype
    buffers: dict[str, Buffer]
    views: dict[str, tuple[str, str]]  # layout views: name -> (base buffer, index text), e.g. u_x = U_g0[:, 1]
    bind_views: list[tuple[str, View]]  # derived views a backend builds once: name -> view of a buffer
    constants: dict[str, Any]  # name -> array (or a convolution's Strided window)
    aliases: dict[str, str]  # name -> the name it is (a sum element is its input sum)
    noise: list[NoiseRequest]
    reads: dict[tuple[str, str], str]  # (element, output) -> the name holding it
    initial: dict[str, Any]  # buffer or view -> initial value (scalar or array without batch axis)
    row_bounds: dict[str, tuple[str, str, int]] = field(default_factory=dict)  # Hebbian -> (bound, W, rows)
    convolutions: list[ConvChoice] = field(default_factory=list)
    outputs: list = field(default_factory=list)
    flags: list = field(default_factory=list)
    flow: list = field(default_factory=list)
    updates: list = field(default_factory=list)
    fields: list = field(default_factory=list)

    def phase(self, name: str) -> list:
        return getattr(self, name)

    def names(self) -> list[str]:
        """Every name the step binds, sorted."""
        return sorted(set(self.buffers) | set(self.views) | set(self.constants) | {r.name for r in self.noise} | set(self.aliases))

    def resolve(self, name: str) -> str:
        """An alias's final name."""
        seen = set()
        while name in self.aliases and name not in seen:
            seen.add(name)
            name = self.aliases[name]
        return name
