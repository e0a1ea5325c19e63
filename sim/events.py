"""The Panda world's events: what ``PandaWorld`` reports and the numbers each event carries.

Kinds, in the order plots colour them: an action starts and ends (``action_start``/``action_end``, detail
``explore`` or ``exploit dmp i``), an object moves far enough to be a goal (``goal_perceived``), a new goal is
learned (``goal_discovered``, value = the forward model's first error), the forward model's error after a
push (``error``), an object falls off the table and comes back (``respawn``), an object enters the scene
(``object_introduced``). The adapter adds ``failure``.

Fields: the goal's angle in rad, relative to the +45 degree diagonal (the paper's convention), the same angle
as a position in the goal field (0..100 cells), and the end effector's position in metres.
"""

from __future__ import annotations

import math
from typing import Any

from dfc.adapters.world import EventField, EventSchema, WorldEvent

PANDA_EVENTS = EventSchema(
    kinds=("action_start", "action_end", "goal_discovered", "goal_perceived", "error", "respawn", "object_introduced"),
    fields=(
        EventField("goal_angle", "the goal's angle relative to the +45 degree diagonal", "rad"),
        EventField("field_position", "the goal angle in field units", "cells (0..100)"),
        EventField("ee_x", "end effector x", "m"),
        EventField("ee_y", "end effector y", "m"),
        EventField("ee_z", "end effector z", "m"),
    ),
)


def panda_event(time_ms: float, kind: str, *, goal_angle: float = math.nan, field_position: float = math.nan,
                ee_position: tuple[float, ...] = (), **common: Any) -> WorldEvent:
    """A ``WorldEvent`` of the Panda world with every field of ``PANDA_EVENTS`` (NaN where not given): ``common`` are
    object, value and detail."""
    ee = tuple(map(float, ee_position)) or (math.nan,) * 3
    return WorldEvent(time_ms, kind, fields={"goal_angle": goal_angle, "field_position": field_position, "ee_x": ee[0], "ee_y": ee[1], "ee_z": ee[2]}, **common)
