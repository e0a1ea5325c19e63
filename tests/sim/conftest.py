"""Drive a real ``PandaWorld`` through its channels with synthetic field arrays (no architecture)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Iterator

import numpy as np
import pytest

from dfc.adapters.world import WorldEvent
from sim.channels import gauss2d
from sim.panda import PandaWorld, make_world

TICK_MS = 20.0


@dataclass
class Tick:
    time_ms: float
    sensors: dict[str, np.ndarray]


@dataclass
class Driver:
    """Sense -> actuate -> advance, like the adapter; keeps every sensor reading and every event."""

    world: PandaWorld
    tick_ms: float = TICK_MS
    time_ms: float = 0.0
    ticks: list[Tick] = field(default_factory=list)
    events: list[WorldEvent] = field(default_factory=list)
    standing: dict[str, np.ndarray] = field(default_factory=dict)
    """Actuator values sent on every tick unless overridden."""

    def motor_bump(self, x: float, y: float) -> np.ndarray:
        """A motor-field peak at the cell nearest to the workspace point (x, y)."""
        row, col = self.world.config.workspace.cell(x, y)
        return gauss2d((100, 100), round(row), round(col))

    def tick(self, **commands: np.ndarray) -> dict[str, np.ndarray]:
        sensors = self.world.sense()
        self.ticks.append(Tick(self.time_ms, sensors))
        self.world.actuate({"motor_command": np.zeros((100, 100)), **self.standing, **commands})
        self.world.advance(self.tick_ms)
        self.time_ms += self.tick_ms
        self.events.extend(self.world.drain_events())
        return sensors

    def idle(self, ms: float, **commands: np.ndarray) -> None:
        for _ in range(round(ms / self.tick_ms)):
            self.tick(**commands)

    def idle_until(self, time_ms: float) -> None:
        self.idle(time_ms - self.time_ms)

    def until(self, done: Callable[[dict[str, np.ndarray]], bool], limit_ms: float = 20000.0) -> None:
        for _ in range(round(limit_ms / self.tick_ms)):
            if done(self.tick()):
                return
        raise AssertionError(f"condition not met within {limit_ms} ms")

    def finish_action(self) -> None:
        """Tick until an action has started and ended and its end-of-action pulse is over."""
        self.until(lambda s: float(s["ee_moving"]) == 1.0)
        self.until(lambda s: float(s["ee_moving"]) == 0.0 and float(s["end_of_action"]) == 0.0)

    def push(self, first: tuple[float, float], second: tuple[float, float]) -> None:
        """An exploratory push: two motor peaks, each held 40 ms and followed by 40 ms without, while explore is on."""
        self.standing.update(explore=np.array(1.0), exploit=np.array(0.0))
        for pose in (first, second):
            self.idle(40.0, motor_command=self.motor_bump(*pose))
            self.idle(40.0)
        self.finish_action()

    def exploit(self, target: tuple[float, float], goal_cell: tuple[int, int] | None, dmp_index: int | None) -> None:
        """An exploitation towards ``target`` with ``current_goal`` / ``dmp_neurons`` peaks as given."""
        current_goal = np.zeros((100, 100)) if goal_cell is None else gauss2d((100, 100), *goal_cell)
        dmp_neurons = np.zeros(20)
        if dmp_index is not None:
            dmp_neurons[dmp_index] = 1.0
        self.standing.update(
            explore=np.array(0.0), exploit=np.array(1.0), current_goal=current_goal, dmp_neurons=dmp_neurons
        )
        self.idle(40.0, motor_command=self.motor_bump(*target))
        self.finish_action()

    def of_kind(self, kind: str) -> list[WorldEvent]:
        return [e for e in self.events if e.kind == kind]

    def readings(self, name: str) -> Iterator[tuple[float, np.ndarray]]:
        return ((t.time_ms, t.sensors[name]) for t in self.ticks)


@pytest.fixture
def open_world() -> Iterator[Callable[..., Driver]]:
    """``open_world(seed=0, **options)`` -> a driver on a freshly reset world; closed after the test."""
    worlds: list[PandaWorld] = []

    def build(seed: int = 0, tick_ms: float = TICK_MS, **options: Any) -> Driver:
        world = make_world(**options)
        worlds.append(world)
        world.reset(seed)
        driver = Driver(world, tick_ms=tick_ms)
        driver.events.extend(world.drain_events())
        return driver

    yield build
    for world in worlds:
        world.close()
