"""The boundary between a compiled architecture and a world (a robot, a simulator, a replay).

A world is stepped in lock-step with the architecture. Each tick of ``dt`` milliseconds:

1. ``world.sense()`` returns the latest value of every sensor, already encoded in field space
   (arrays shaped like the architecture input ports they are bound to);
2. the architecture takes one step with those values on its input ports;
3. ``world.actuate(...)`` receives the values of the bound output ports;
4. ``world.advance(dt_ms)`` moves the world forward by ``dt`` of simulated time (a physics world runs as
   many physics substeps as fit; it owns any fractional remainder).

Nothing here knows about any particular robot: ``sim/`` implements this protocol for the Panda. A world
says which events it reports and which numbers they carry in its ``event_schema`` (``EventSchema``; the
Panda's is ``sim.events.PANDA_EVENTS``); the recording stores it beside the events.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Protocol, Sequence, runtime_checkable

import numpy as np

from dfc.runtime.events import ADAPTER_KINDS, EARLIER_EVENTS, GENERIC_EVENTS, EventField, EventSchema, WorldEvent, schema_of


@dataclass(frozen=True)
class ChannelSpec:
    """One sensor or actuator: the shape of the array it produces or consumes (field space).

    ``dtype`` is the kind of values: a sensor may give booleans, integers or floats (they are cast to the
    architecture's float type); an actuator receives the architecture's floats, so it must be a float type.
    """

    shape: tuple[int, ...]
    description: str = ""
    dtype: str = "float64"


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
    event_schema: EventSchema
    """The kinds of its events and the fields they carry (a world written before worlds gave one records with
    ``EARLIER_EVENTS``, the kinds and fields every world had then: see ``schema_of``)."""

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
        """Events since the last call, in time order, of the kinds and with the fields of ``event_schema``."""

    def object_poses(self) -> Mapping[str, np.ndarray]:
        """Pose of every object: name -> (7,) array (x, y, z, qx, qy, qz, qw), metres."""

    def status(self) -> WorldStatus:
        """Counters for the progress bar."""

    def close(self) -> None:
        """Release the world's resources (idempotent)."""


__all__ = [
    "ADAPTER_KINDS", "ChannelSpec", "EARLIER_EVENTS", "EventField", "EventSchema", "GENERIC_EVENTS", "World", "WorldError", "WorldEvent", "WorldStatus", "schema_of",
]
