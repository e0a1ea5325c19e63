"""The paper's fixed-goal protocol (section "Time-course of learning progress between objects"): "to compare the
learning between objects and parameters, we fixed the same four goals. These goals are: push up, push to the left,
push to the right, push down".

With ``WorldConfig.fixed_goals`` set (e.g. ``["up", "left", "right", "down"]``) the world keeps the architecture in
charge of *when* it explores, but while a listed goal is still undiscovered it replaces the two poses of each
exploratory push by a scripted stroke through the object in that goal's direction. The architecture then discovers
that goal itself, as it would any other: the world's goal-perceived pulse, the DMP learnt from the recorded stroke,
the new model pair's first error and the ``dmp_created`` pulse that writes its Hebbian weights. Once every listed
goal is known, discovery is off: exploratory pushes are the architecture's own again, but what they do to the object
is not a goal (no goal-perceived pulse, no new DMP), so the visual memory habituates and the LC turns to exploiting
the four goals. See docs/sim.md, "Fixed goals".

Directions are those of the paper's camera view, which looks at the table from its far end towards the robot (the
labels of its persistence figure: goal 87 is "push up", goal 37 "pull down"): *up* pushes the object towards the
robot (-x in the robot frame), *down* away from it (+x), *left* to the robot's right (-y), *right* to its left (+y).
Through the paper's goal angle (relative to the +45 degree diagonal) they lie at goal-axis positions 87.5 (up),
12.5 (left), 62.5 (right) and 37.5 (down).
"""

from __future__ import annotations

import math
from typing import Iterable, Mapping, Optional

from sim.channels import MotorPose, goal_field_position, paper_goal_angle
from sim.config import ObjectSpec, WorkspaceMapping, check_fixed_goal_names
from sim.perception import ObjectPercept, PerceivedGoal

DIRECTIONS: dict[str, tuple[float, float]] = {"up": (-1.0, 0.0), "down": (1.0, 0.0), "left": (0.0, -1.0), "right": (0.0, 1.0)}
"""Unit push directions (x, y) in the robot frame of the camera view's up, down, left and right."""


def expected_position(name: str) -> float:
    """The goal-axis position (0..100) of a push in direction ``name``."""
    dx, dy = DIRECTIONS[name]
    return goal_field_position(paper_goal_angle(dx, dy))


def _radius(spec: ObjectSpec) -> float:
    """Half the object's extent on the table (a cube's half edge, a cylinder's or a ball's radius)."""
    return spec.dimensions[0] / 2.0 if spec.shape == "box" else spec.dimensions[0]


class FixedGoals:
    """Which of the fixed goals are still to be discovered, and the scripted stroke for the next one.

    The stroke for direction ``d`` starts ``clearance`` beyond the object's near edge (``p - (r + clearance) d``) and
    ends ``travel`` past its centre (``p + travel d``); a pushed object moves about ``travel + r`` in ``d``. A
    discovery counts for the scripted goal only if the perceived goal lies within ``tolerance`` cells of the goal's
    axis position; otherwise the goal stays pending and the next exploration tries again.
    """

    def __init__(self, names: Iterable[str], objects: Mapping[str, ObjectSpec], workspace: WorkspaceMapping,
                 clearance: float = 0.03, travel: float = 0.06, tolerance: float = 8.0) -> None:
        self.names = tuple(names)
        check_fixed_goal_names(self.names)
        self._objects = dict(objects)
        self._workspace = workspace
        self._clearance, self._travel, self._tolerance = clearance, travel, tolerance
        self.discovered: dict[tuple[str, str], int] = {}
        """(object, direction) -> the DMP index of the goal it became."""

    def pending(self, object_name: str) -> Optional[str]:
        """The next listed direction not yet discovered on ``object_name`` (None: all are known)."""
        return next((n for n in self.names if (object_name, n) not in self.discovered), None)

    def complete(self, present: Iterable[str]) -> bool:
        return all(self.pending(name) is None for name in present)

    def stroke(self, target: ObjectPercept, name: str) -> tuple[MotorPose, MotorPose]:
        """The two explore poses of the scripted push of ``target`` in direction ``name``."""
        dx, dy = DIRECTIONS[name]
        back = _radius(self._objects[target.name]) + self._clearance
        first = (target.x - back * dx, target.y - back * dy)
        second = (target.x + self._travel * dx, target.y + self._travel * dy)
        return self._pose(*first), self._pose(*second)

    def _pose(self, x: float, y: float) -> MotorPose:
        row, col = self._workspace.cell(x, y)
        return MotorPose(int(round(row)), int(round(col)), x, y)

    def accepts(self, goal: PerceivedGoal, name: str) -> bool:
        return abs(goal.field_position - expected_position(name)) <= self._tolerance

    def target(self, percepts: Mapping[str, ObjectPercept], near: MotorPose) -> Optional[ObjectPercept]:
        """The visible object with a pending goal nearest to the architecture's chosen pose (None: none)."""
        candidates = [p for p in percepts.values() if p.visible and math.isfinite(p.x) and self.pending(p.name)]
        if not candidates:
            return None
        return min(candidates, key=lambda p: math.hypot(p.x - near.x, p.y - near.y))
