"""The real Panda world whose PyBullet physics server goes away mid-run: a world file for ``dfc run`` tests.

    dfc run ... --world tests/adapters/panda_losing_server.py:make_world --world-option disconnect_at_ms=22000

At the first ``advance`` from a time >= ``disconnect_at_ms`` it disconnects the world's own PyBullet client
(``world.scene.client.id``), as a crashed or killed physics server would, then advances as usual: the next
PyBullet call fails for real. Until then it is ``sim.panda.PandaWorld``, step for step.
"""

from __future__ import annotations

from typing import Any

import pybullet

from sim.config import world_config
from sim.panda import PandaWorld


class PandaLosingItsServer(PandaWorld):
    def __init__(self, disconnect_at_ms: float, **options: Any) -> None:
        super().__init__(world_config(**options))
        self.disconnect_at_ms = float(disconnect_at_ms)

    def advance(self, dt_ms: float) -> None:
        if self._time_ms >= self.disconnect_at_ms and self.scene is not None and self.scene.client.connected():
            pybullet.disconnect(physicsClientId=self.scene.client.id)
        super().advance(dt_ms)


def make_world(disconnect_at_ms: float, **options: Any) -> PandaLosingItsServer:
    return PandaLosingItsServer(disconnect_at_ms, **options)
