"""A minimal world for dfc: a light jumps along a line of 100 cells, the architecture points at it.

Run it (from the repository root; ``bindings/pointer.yaml`` next to the architecture is found by default)::

    dfc run examples/worlds/pointer.yaml --world examples/worlds/pointer.py:make_world \\
        --duration 30s --record /tmp/pointer.h5 --seed 1

The world, as the architecture sees it through the bindings:

* sensor ``light`` (100,): a bump (amplitude 1, sigma 3 cells) at the light's cell;
* actuator ``pointer`` (100,): where the architecture points (a field's output, 0..1);
* every ``period_ms`` of simulated time the world scores the pointer (an ``error`` event whose value is the
  distance in cells between the pointer's peak and the light, 100 when there is no peak above 0.5) and moves
  the light to a new cell drawn from the reset seed (a ``respawn`` event);
* ``/world/objects/light`` holds the light's pose: x = cell / 100 m on a 1 m line.

Everything a world needs is here: channel specs, ``reset``/``sense``/``actuate``/``advance``, events, object
poses, status counters and ``close``. See docs/adapters.md.
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

from dfc.adapters.world import ChannelSpec, EventField, EventSchema, WorldError, WorldEvent, WorldStatus

CELLS = 100
SIGMA = 3.0


def bump(centre: float, cells: int = CELLS) -> np.ndarray:
    x = np.arange(cells, dtype=float)
    return np.exp(-0.5 * ((x - centre) / SIGMA) ** 2)


class PointerWorld:
    """Implements ``dfc.adapters.world.World``."""

    event_schema = EventSchema(("object_introduced", "error", "respawn"), (EventField("field_position", "the light's cell", "cells"),))

    def __init__(self, period_ms: float = 2000.0) -> None:
        if period_ms <= 0:
            raise ValueError(f"period_ms must be > 0, got {period_ms}")
        self.period_ms = float(period_ms)
        self.sensors = {"light": ChannelSpec((CELLS,), "bump at the light's cell")}
        self.actuators = {"pointer": ChannelSpec((CELLS,), "where the architecture points (peak > 0.5)")}
        self.reset(0)

    def reset(self, seed: int) -> None:
        self.rng = np.random.default_rng(seed)
        self.time_ms = 0.0
        self.next_jump_ms = self.period_ms
        self.light = int(self.rng.integers(10, CELLS - 10))
        self.pointer = np.zeros(CELLS)
        self.counters = {"jumps": 0.0, "hits": 0.0}
        self.events = [WorldEvent(0.0, "object_introduced", object="light", field_position=float(self.light))]
        self.closed = False

    def sense(self) -> Mapping[str, np.ndarray]:
        return {"light": bump(self.light)}

    def actuate(self, commands: Mapping[str, np.ndarray]) -> None:
        self.pointer = np.array(commands["pointer"], dtype=float)  # a copy: the views change at the next step

    def advance(self, dt_ms: float) -> None:
        if self.closed:
            raise WorldError("the pointer world was closed")
        self.time_ms += dt_ms
        while self.time_ms >= self.next_jump_ms:  # a long dt may cover several jumps
            self._score_and_jump(self.next_jump_ms)
            self.next_jump_ms += self.period_ms

    def _score_and_jump(self, now_ms: float) -> None:
        peak = float(self.pointer.max())
        pointed = int(np.argmax(self.pointer)) if peak > 0.5 else None
        distance = 100.0 if pointed is None else float(abs(pointed - self.light))
        self.counters["hits"] += distance <= 2.0
        self.events.append(WorldEvent(
            now_ms, "error", object="light", field_position=float(self.light), value=distance,
            detail="no peak" if pointed is None else f"pointed at {pointed}",
        ))
        self.light = int(self.rng.integers(10, CELLS - 10))
        self.counters["jumps"] += 1
        self.events.append(WorldEvent(now_ms, "respawn", object="light", field_position=float(self.light)))

    def drain_events(self) -> list[WorldEvent]:
        events, self.events = self.events, []
        return events

    def object_poses(self) -> dict[str, np.ndarray]:
        return {"light": np.array([self.light / CELLS, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])}

    def status(self) -> WorldStatus:
        return WorldStatus(dict(self.counters))

    def close(self) -> None:
        self.closed = True


def make_world(period_ms: float = 2000.0) -> PointerWorld:
    """The factory ``dfc run --world examples/worlds/pointer.py:make_world`` calls with the world options."""
    return PointerWorld(period_ms=float(period_ms))
