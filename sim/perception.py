"""What the robot sees: object percepts (colour code + position) and the goals (push directions) actions produce.

* ``GroundTruthPerception`` reads object poses from the physics engine every tick, as the paper's own Gazebo model
  plugins did in place of the camera ("does not have any incidence on the results", the paper repository's README).
* ``CameraPerception`` renders the virtual camera (1280x720 by default, Bullet's CPU TinyRenderer) only when asked
  (reset, object introduction and respawn, action start and end) and tracks objects by colour: pixels whose HSV hue
  lies within ``hue_tolerance_deg`` of an object's colour (saturation and value above thresholds) are unprojected to
  3-D with the depth buffer, ``p = (P V)^-1 [x_ndc, y_ndc, 2 depth - 1, 1]``, and the object is located by the
  centroid of its **top layer** (points within ``top_layer`` of the blob's highest point). For a cube or cylinder
  that layer is the top face, for the ball a cap around its top; both are symmetric about the vertical axis through
  the centre, which removes the bias of the centroid of the visible surface towards an oblique camera (about
  1.25 cm, ``/work/shared/reference/panda-world.md`` pitfall 7). The colour code is that of the matched colour.
* ``GoalDetector``: object positions are latched when an action starts and read when it ends; an object moved when
  ``|dx| > 0.02`` or ``|dy| > 0.02`` m, and its goal is the paper's angle of the displacement (``sim.channels``).
"""

from __future__ import annotations

import colorsys
import math
from dataclasses import dataclass
from typing import Mapping, Protocol

import numpy as np

from sim.channels import goal_field_position, paper_goal_angle
from sim.config import Box2D, CameraConfig, ObjectSpec
from sim.scene import PandaScene


@dataclass(frozen=True)
class ObjectPercept:
    """One object as perceived. ``x``, ``y`` are NaN when the object's position is unknown (not seen)."""

    name: str
    colour_code: float
    x: float
    y: float
    visible: bool


@dataclass(frozen=True)
class PerceivedGoal:
    """The outcome of an action for one object that moved."""

    name: str
    colour_code: float
    start_xy: tuple[float, float]
    end_xy: tuple[float, float]
    angle: float
    """Rad, relative to the +45 degree diagonal (the paper's convention)."""
    field_position: float
    """The angle on the goal axis, 0..100."""

    @property
    def displacement(self) -> float:
        return math.hypot(self.end_xy[0] - self.start_xy[0], self.end_xy[1] - self.start_xy[1])


class Perception(Protocol):
    per_tick: bool
    """True when ``perceive`` is cheap enough to call every tick; otherwise only at action and scene events."""

    def perceive(self) -> dict[str, ObjectPercept]:
        """A percept for every object currently on the table."""


class GroundTruthPerception:
    """Object positions straight from the physics engine (the paper's Gazebo plugins)."""

    per_tick = True

    def __init__(self, scene: PandaScene, visible_box: Box2D) -> None:
        self._scene = scene
        self._visible_box = visible_box

    def perceive(self) -> dict[str, ObjectPercept]:
        percepts = {}
        for name in self._scene.present:
            x, y, _ = self._scene.object_position(name)
            spec = self._scene.spec(name)
            visible = self._visible_box.contains(x, y)
            percepts[name] = ObjectPercept(name, spec.colour_code, x, y, visible)
        return percepts


class CameraPerception:
    """A colour tracker on the virtual camera's RGB-D image."""

    per_tick = False

    def __init__(self, scene: PandaScene, camera: CameraConfig, visible_box: Box2D) -> None:
        self._scene = scene
        self._camera = camera
        self._visible_box = visible_box

    def perceive(self) -> dict[str, ObjectPercept]:
        cam = self._camera
        rgb, depth = self._scene.render(cam)
        colour = rgb.astype(float) / 255.0
        value = colour.max(axis=-1)
        chroma = value - colour.min(axis=-1)
        rows, cols = np.nonzero((value > cam.min_value) & (chroma > cam.min_saturation * value))
        hue = _hue(colour[rows, cols], value[rows, cols], chroma[rows, cols])
        view, projection = self._scene.camera_matrices(cam)
        inverse = np.linalg.inv(projection @ view)
        percepts = {}
        for name in self._scene.present:
            spec = self._scene.spec(name)
            match = _hue_distance(hue, _hue_of(spec)) < cam.hue_tolerance_deg
            r, c = rows[match], cols[match]
            x, y = self._locate(self._unproject(inverse, r, c, depth[r, c]))
            visible = not math.isnan(x) and self._visible_box.contains(x, y)
            percepts[name] = ObjectPercept(name, spec.colour_code, x, y, visible)
        return percepts

    def _locate(self, points: np.ndarray) -> tuple[float, float]:
        """Centroid (x, y) of the top layer of a blob's 3-D points; NaN when the blob is too small."""
        if len(points) < self._camera.min_pixels:
            return math.nan, math.nan
        top = points[points[:, 2] > points[:, 2].max() - self._camera.top_layer]
        return float(top[:, 0].mean()), float(top[:, 1].mean())

    def _unproject(self, inverse: np.ndarray, rows: np.ndarray, cols: np.ndarray, depth: np.ndarray) -> np.ndarray:
        """World points (n, 3) of pixels (rows, cols) with OpenGL depth-buffer values ``depth``;
        ``inverse`` is ``(P V)^-1``."""
        cam = self._camera
        ndc = np.stack(
            [
                2.0 * (cols + 0.5) / cam.width - 1.0,
                1.0 - 2.0 * (rows + 0.5) / cam.height,
                2.0 * depth - 1.0,
                np.ones_like(depth),
            ],
            axis=-1,
        )
        world = ndc @ inverse.T
        return world[:, :3] / world[:, 3:]


def _hue_of(spec: ObjectSpec) -> float:
    return 360.0 * colorsys.rgb_to_hsv(*spec.rgba[:3])[0]


def _hue_distance(hue: np.ndarray, reference: float) -> np.ndarray:
    difference = np.abs(hue - reference) % 360.0
    return np.minimum(difference, 360.0 - difference)


def _hue(colour: np.ndarray, value: np.ndarray, chroma: np.ndarray) -> np.ndarray:
    """HSV hue (degrees) of RGB pixels (n, 3) in [0, 1] with max ``value`` and max - min ``chroma`` > 0."""
    r, g, b = colour[:, 0], colour[:, 1], colour[:, 2]
    sextant = np.select(
        [value == r, value == g],
        [((g - b) / chroma) % 6.0, (b - r) / chroma + 2.0],
        default=(r - g) / chroma + 4.0,
    )
    return 60.0 * sextant


class GoalDetector:
    """Latches object positions when an action starts and turns their displacement into goals when it ends."""

    def __init__(self, motion_threshold: float) -> None:
        self._threshold = motion_threshold
        self._start: dict[str, ObjectPercept] = {}
        self._frozen_end: dict[str, tuple[float, float]] = {}

    def latch(self, percepts: Mapping[str, ObjectPercept]) -> None:
        self._start = {name: p for name, p in percepts.items() if not math.isnan(p.x)}
        self._frozen_end = {}

    def start_position(self, name: str) -> tuple[float, float] | None:
        start = self._start.get(name)
        return None if start is None else (start.x, start.y)

    def freeze(self, name: str, xy: tuple[float, float]) -> None:
        """The object is about to be respawned mid-action: its final position is where it was before that."""
        self._frozen_end.setdefault(name, xy)

    def detect(self, percepts: Mapping[str, ObjectPercept]) -> list[PerceivedGoal]:
        goals = []
        for name, start_percept in self._start.items():
            start = (start_percept.x, start_percept.y)
            if name in self._frozen_end:
                end = self._frozen_end[name]
            elif name in percepts and not math.isnan(percepts[name].x):
                end = (percepts[name].x, percepts[name].y)
            else:
                continue
            dx, dy = end[0] - start[0], end[1] - start[1]
            if abs(dx) > self._threshold or abs(dy) > self._threshold:
                angle = paper_goal_angle(dx, dy)
                goals.append(
                    PerceivedGoal(name, start_percept.colour_code, start, end, angle, goal_field_position(angle))
                )
        return goals
