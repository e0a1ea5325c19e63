"""The arm's action state machine. It never blocks: the world calls ``update`` at the control rate while the
architecture keeps ticking, and gets back the servo target of that instant.

An action is a list of segments run one after the other:

* exploration, a push through two poses p1, p2 (the paper's ``motion_panda.py`` path, plus an explicit lift)::

      approach  rest -> above p1 at safe height          (move speed)
      descend   -> p1 at push height                     (move speed)
      stroke    -> p2 at push height, straight line      (push speed)
      lift      -> above p2 at safe height               (move speed)
      return    -> home position                         (move speed)
      home      joint-space move to the home configuration, until every joint is within tolerance
      rest      hold home for ``error_lead_ms``, then the action ends

* exploitation: ``stroke`` is the DMP rollout towards one pose (a time-indexed path from the rest pose), then
  lift, return, home and rest as above.

A Cartesian segment interpolates linearly at constant speed from the previous segment's end; it is done once its
nominal duration has elapsed and the measured end effector is within ``reach_tolerance`` of its end (or
``segment_timeout_ms`` later). Finishing ``stroke``, ``home`` and ``rest`` are the milestones the world acts on
(measure the final end-effector position and stop recording the demonstration; perceive the outcome and learn;
signal end-of-action).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Literal, Sequence, Union

import numpy as np

from sim.config import MotionConfig

Milestone = Literal["approach", "descend", "stroke", "lift", "return", "home", "rest"]


@dataclass(frozen=True)
class CartesianLine:
    tag: Milestone
    start: np.ndarray
    end: np.ndarray
    speed: float

    @functools.cached_property
    def duration(self) -> float:  # computed once: the controller asks at every control update
        return float(np.linalg.norm(self.end - self.start)) / self.speed

    def target(self, elapsed: float) -> np.ndarray:
        duration = self.duration
        fraction = 1.0 if duration == 0.0 else min(1.0, elapsed / duration)
        return self.start + fraction * (self.end - self.start)


@dataclass(frozen=True)
class TimedPath:
    """A pre-computed trajectory (a DMP rollout): ``points[k]`` is the target at ``times[k]`` seconds."""

    tag: Milestone
    times: np.ndarray
    points: np.ndarray

    @functools.cached_property
    def duration(self) -> float:
        return float(self.times[-1])

    @property
    def end(self) -> np.ndarray:
        return self.points[-1]

    def target(self, elapsed: float) -> np.ndarray:
        return np.array([np.interp(elapsed, self.times, column) for column in self.points.T])


@dataclass(frozen=True)
class JointHold:
    """Hold a joint configuration for ``duration``; with ``converge``, also until the joints reach it."""

    tag: Milestone
    joints: np.ndarray
    duration: float
    converge: bool


Segment = Union[CartesianLine, TimedPath, JointHold]


@dataclass(frozen=True)
class ServoTarget:
    """What to servo to now: an end-effector position or a joint configuration (exactly one is set)."""

    ee: np.ndarray | None = None
    joints: np.ndarray | None = None


class ArmController:
    """Runs one action at a time; ``busy`` from ``start`` until the ``rest`` milestone."""

    def __init__(self, motion: MotionConfig, home_joints: np.ndarray, error_lead_ms: float) -> None:
        self._motion = motion
        self._home = np.asarray(motion.home, dtype=float)
        self._home_joints = home_joints
        self._lead_s = error_lead_ms / 1000.0
        self._segments: list[Segment] = []
        self._index = 0
        self._segment_start = 0.0
        self._stroke_done = False

    @property
    def busy(self) -> bool:
        return self._index < len(self._segments)

    @property
    def recording(self) -> bool:
        """True until the stroke is done: the demonstration runs from rest to the second pose."""
        return self.busy and not self._stroke_done

    def push_plan(self, start: np.ndarray, first: tuple[float, float], second: tuple[float, float]) -> list[Segment]:
        m = self._motion
        above_first = np.array([first[0], first[1], m.safe_height])
        at_first = np.array([first[0], first[1], m.push_height])
        at_second = np.array([second[0], second[1], m.push_height])
        return [
            CartesianLine("approach", np.asarray(start, dtype=float), above_first, m.move_speed),
            CartesianLine("descend", above_first, at_first, m.move_speed),
            CartesianLine("stroke", at_first, at_second, m.push_speed),
            *self._homing(at_second),
        ]

    def path_plan(self, times: np.ndarray, points: np.ndarray) -> list[Segment]:
        path = TimedPath("stroke", np.asarray(times, dtype=float), np.asarray(points, dtype=float))
        return [path, *self._homing(path.end)]

    def _homing(self, end_of_stroke: np.ndarray) -> list[Segment]:
        m = self._motion
        lifted = np.array([end_of_stroke[0], end_of_stroke[1], m.safe_height])
        return [
            CartesianLine("lift", end_of_stroke, lifted, m.move_speed),
            CartesianLine("return", lifted, self._home, m.move_speed),
            JointHold("home", self._home_joints, 0.0, converge=True),
            JointHold("rest", self._home_joints, self._lead_s, converge=False),
        ]

    def start(self, segments: Sequence[Segment], now_s: float) -> None:
        if self.busy:
            raise RuntimeError("the arm is already executing an action")
        self._segments = list(segments)
        self._index = 0
        self._segment_start = now_s
        self._stroke_done = False

    def update(self, now_s: float, ee: np.ndarray, joints: np.ndarray) -> tuple[ServoTarget, list[Milestone]]:
        """The servo target at ``now_s`` and the milestones finished since the last call."""
        finished: list[Milestone] = []
        while self.busy and self._done(self._segments[self._index], now_s - self._segment_start, ee, joints):
            finished.append(self._segments[self._index].tag)
            self._stroke_done = self._stroke_done or finished[-1] == "stroke"
            self._index += 1
            self._segment_start = now_s
        if not self.busy:
            return ServoTarget(joints=self._home_joints), finished
        segment = self._segments[self._index]
        elapsed = now_s - self._segment_start
        if isinstance(segment, JointHold):
            return ServoTarget(joints=segment.joints), finished
        return ServoTarget(ee=segment.target(elapsed)), finished

    def _done(self, segment: Segment, elapsed: float, ee: np.ndarray, joints: np.ndarray) -> bool:
        m = self._motion
        if elapsed < segment.duration:
            return False
        if elapsed >= segment.duration + m.segment_timeout_ms / 1000.0:
            return True
        if isinstance(segment, JointHold):
            return not segment.converge or float(np.max(np.abs(joints - segment.joints))) < m.joint_tolerance
        return float(np.linalg.norm(ee - segment.end)) < m.reach_tolerance
