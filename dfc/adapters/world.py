"""The boundary between a compiled architecture and a world (a robot, a simulator, a replay).

A world is stepped in lock-step with the architecture. Each tick of ``dt`` milliseconds:

1. ``world.sense()`` returns the latest value of every sensor, already encoded in field space
   (arrays shaped like the architecture input ports they are bound to);
2. the architecture takes one step with those values on its input ports;
3. ``world.actuate(...)`` receives the values of the bound output ports;
4. ``world.advance(dt_ms)`` moves the world forward by ``dt`` of simulated time (a physics world runs as
   many physics substeps as fit; it owns any fractional remainder).

Nothing here knows about any particular robot: ``sim/`` implements this protocol for the Panda.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping, Protocol, Sequence, runtime_checkable

import numpy as np

EVENT_KINDS = (
    "action_start",
    "action_end",
    "goal_discovered",
    "goal_perceived",
    "error",
    "respawn",
    "object_introduced",
    "failure",
)
"""Kinds of world event recorded under ``/world/events``."""


@dataclass(frozen=True)
class ChannelSpec:
    """One sensor or actuator: the shape of the array it produces or consumes (field space).

    ``dtype`` is the kind of values: a sensor may give booleans, integers or floats (they are cast to the
    architecture's float type); an actuator receives the architecture's floats, so it must be a float type.
    """

    shape: tuple[int, ...]
    description: str = ""
    dtype: str = "float64"


@dataclass(frozen=True)
class WorldEvent:
    """Something that happened in the world, recorded beside the probes.

    Times are milliseconds of simulated time. Fields that do not apply to an event are NaN / empty.
    """

    time_ms: float
    kind: str
    object: str = ""
    goal_angle: float = math.nan  # rad, the paper's convention (relative to the +45 degree diagonal)
    field_position: float = math.nan  # the goal angle in field units, 0..100
    ee_position: tuple[float, float, float] = (math.nan, math.nan, math.nan)
    value: float = math.nan  # e.g. the forward-model error of an ``error`` event
    detail: str = ""

    def __post_init__(self) -> None:
        if self.kind not in EVENT_KINDS:
            raise ValueError(f"unknown world event kind {self.kind!r}; expected one of {EVENT_KINDS}")


@dataclass
class WorldStatus:
    """Live counters shown in the progress bar (e.g. goals discovered, actions taken)."""

    counters: dict[str, float] = field(default_factory=dict)


class WorldError(RuntimeError):
    """The world failed mid-run (e.g. the physics server died). The run stops; the recording is kept."""


@runtime_checkable
class World(Protocol):
    """A world the adapter can drive. ``sim.panda.PandaWorld`` is the reference implementation."""

    sensors: Mapping[str, ChannelSpec]
    actuators: Mapping[str, ChannelSpec]

    def reset(self, seed: int) -> None:
        """Build the initial scene; the same seed gives the same run."""

    def sense(self) -> Mapping[str, np.ndarray]:
        """Latest value of every sensor (each array shaped as its ``ChannelSpec``)."""

    def actuate(self, commands: Mapping[str, np.ndarray]) -> None:
        """Values of the bound output ports after this tick's architecture step: read-only views of the
        architecture's buffers, valid until its next step (copy what you keep longer)."""

    def advance(self, dt_ms: float) -> None:
        """Move the world forward by ``dt_ms`` of simulated time. Raises ``WorldError`` on failure."""

    def drain_events(self) -> Sequence[WorldEvent]:
        """Events since the last call, in time order."""

    def object_poses(self) -> Mapping[str, np.ndarray]:
        """Pose of every object: name -> (7,) array (x, y, z, qx, qy, qz, qw), metres."""

    def status(self) -> WorldStatus:
        """Counters for the progress bar."""

    def close(self) -> None:
        """Release the world's resources (idempotent)."""
