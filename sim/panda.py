"""``PandaWorld``: the paper's robot side (Gazebo world, perception, motion, DMP and skills nodes) as one in-process
PyBullet world stepped in lock-step with the compiled architecture (``dfc.adapters.world.World``).

Clock. ``advance(dt_ms)`` moves the world to ``t + dt_ms``: it runs every physics step (``physics_hz``, 240 Hz by
default) whose time is not later than that, counting whole steps from the reset, so there is no drifting
accumulator: after any sequence of calls the physics clock is ``floor(t * physics_hz / 1000)`` steps and a
fractional remainder of at most one step is carried to the next call. The controller, the respawn and
introduction checks and the demonstration recorder run on physics steps that are multiples of
``physics_hz / control_hz`` (``/ demo_hz``), so what happens does not depend on how ``t`` is chopped into ticks,
only on when the commands arrive. Events carry the physics time of the control update that produced them.

One action, seen from the channels::

    command tick     motor_command peak (2 explore poses, or 1 exploit pose); the arm starts at the next control update
    action_start     objects latched (camera: one frame), ee_moving = 1
    ... stroke ...   EE trajectory recorded at demo_hz from rest to the end of the stroke; final EE x, y measured
    back home        outcome perceived (camera: one frame): goal_perceived for 2 s; learning -> error, error_time
                     (1 s), dmp_created (1 s)
    + error_lead_ms  action_end: ee_moving = 0, end_of_action = 1 for 1 s (cube/cylinder respawn window)

See ``docs/sim.md`` for the channel contract and every choice made.
"""

from __future__ import annotations

import functools
import math
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Iterator, Literal, Mapping, Sequence

import numpy as np
import pybullet

from dfc.adapters.world import ChannelSpec, WorldError, WorldEvent, WorldStatus
from sim.channels import (
    MotorCommandDecoder,
    MotorPose,
    gauss1d,
    gauss2d,
    one_hot,
    peak_cell,
    selected_position_field,
    selection_midpoint,
)
from sim.config import WorldConfig, objects_present_at_start, world_config
from sim.controller import ArmController, Milestone
from sim.events import PANDA_EVENTS, panda_event
from sim.fixed_goals import FixedGoals
from sim.perception import (
    CameraPerception,
    GoalDetector,
    GroundTruthPerception,
    ObjectPercept,
    PerceivedGoal,
    Perception,
)
from sim.models import warm_up
from sim.scene import PandaScene
from sim.skills import LearnedGoal, SkillLibrary

FIELD = 100
ON = 0.8
"""Threshold above which the LC nodes (``explore``, ``exploit``) and peaks count as on (the paper's plugins)."""


def _channels(config: WorldConfig) -> tuple[dict[str, ChannelSpec], dict[str, ChannelSpec]]:
    goals = config.learning.max_goals
    sensors = {
        "visible_objects": ChannelSpec((FIELD,), "bump (1, sigma 3) at the colour code of every object seen"),
        "object_position": ChannelSpec(
            (FIELD, FIELD), "PosToField: workspace bump (row y, col x) of the selected object"
        ),
        "goal_perceived": ChannelSpec((FIELD, FIELD), "bumps (row goal, col object) of the last action's outcome, 2 s"),
        "ee_moving": ChannelSpec((), "1 while an action executes"),
        "end_of_action": ChannelSpec((), "1 for 1 s once the arm is back home after an action"),
        "error": ChannelSpec((FIELD, FIELD), "bump of height = forward-model error at (goal, object), 1 s"),
        "error_time": ChannelSpec((), "1 during the error pulse (the paper's updating_lp)"),
        "dmp_created": ChannelSpec((goals,), "one-hot pulse (1 s) at the index of a DMP just created"),
    }
    actuators = {
        "motor_command": ChannelSpec((FIELD, FIELD), "MotorTwoDim: peak > 0.8 -> end-effector pose (row y, col x)"),
        "exploit": ChannelSpec((), "LC exploit node output (> 0.8 = on)"),
        "explore": ChannelSpec((), "LC explore node output (> 0.8 = on)"),
        "object_decision": ChannelSpec((FIELD,), "object selection over the colour axis, read by object_position"),
        "current_goal": ChannelSpec((FIELD, FIELD), "goal being exploited (row goal, col object), peak > 0.8"),
        "dmp_neurons": ChannelSpec((goals,), "DMP neuron outputs; arg-max > 0.8 picks the DMP to execute"),
    }
    return sensors, actuators


@dataclass(frozen=True)
class _Request:
    """An action the commands asked for, started at the next control update."""

    kind: Literal["explore", "exploit"]
    first: MotorPose
    second: MotorPose | None = None
    dmp_goal: LearnedGoal | None = None
    trained_goal: LearnedGoal | None = None
    scripted: str | None = None
    """The fixed goal (``sim.fixed_goals``) whose scripted stroke replaced the architecture's explore poses."""


@dataclass
class _Action:
    request: _Request
    start_step: int
    demo: list[np.ndarray] = field(default_factory=list)
    ee_final: np.ndarray | None = None


class _Pulse:
    """A sensor value that holds until a time, then reads as zero."""

    def __init__(self, zero: np.ndarray) -> None:
        self._zero = zero
        self._value = zero
        self.until_ms = -math.inf

    def set(self, value: np.ndarray | float, now_ms: float, duration_ms: float) -> None:
        self._value = _frozen(value)
        self.until_ms = now_ms + duration_ms

    def read(self, now_ms: float) -> np.ndarray:
        return self._value if now_ms < self.until_ms else self._zero


def _frozen(array: np.ndarray | float) -> np.ndarray:
    array = np.array(array, dtype=float)
    array.setflags(write=False)
    return array


_MOVING = {True: _frozen(1.0), False: _frozen(0.0)}


@functools.lru_cache(maxsize=64)
def _colour_bumps(colours: tuple[int, ...]) -> np.ndarray:
    """``visible_objects``: a bump per colour code (read-only; the same array while the colours stay)."""
    field_ = np.zeros(FIELD)
    for colour in colours:
        field_ += gauss1d(FIELD, colour)
    return _frozen(field_)


COUNTERS = ("actions", "explorations", "exploitations", "goals_discovered", "errors", "respawns", "rejected_poses")


class PandaWorld:
    """The Panda push world. Build with ``make_world(**options)`` and call ``reset(seed)`` before use."""

    def __init__(self, config: WorldConfig) -> None:
        self.config = config
        self.sensors, self.actuators = _channels(config)
        self.event_schema = PANDA_EVENTS
        self._zeros = {name: _frozen(np.zeros(spec.shape)) for name, spec in {**self.sensors, **self.actuators}.items()}
        self._physics_ms = 1000.0 / config.physics_hz
        self._control_every = config.physics_hz // config.control_hz
        self._demo_every = config.physics_hz // config.demo_hz
        self._counters = dict.fromkeys(COUNTERS, 0)
        self.scene: PandaScene | None = None
        self._failed: str | None = None

    # ------------------------------------------------------------------------------------------- protocol
    def reset(self, seed: int) -> None:
        """Build the scene: arm at home, the objects not scheduled for later on the table (jittered by ``seed``)."""
        cfg = self.config
        if self.scene is None or not self.scene.client.connected():
            self.scene = PandaScene(cfg)
        self._failed = None
        rng = np.random.default_rng(seed)
        jitter = cfg.spawn_jitter
        self._spawn = {
            spec.name: (spec.spawn_xy[0] + float(rng.uniform(-jitter, jitter)),
                        spec.spawn_xy[1] + float(rng.uniform(-jitter, jitter)))
            for spec in cfg.objects
        }
        present = objects_present_at_start(cfg)
        with self._physics("reset"):
            self.scene.build({name: self._spawn[name] for name in present})
        self._perception: Perception = (
            CameraPerception(self.scene, cfg.camera, cfg.visible_box)
            if cfg.perception == "camera"
            else GroundTruthPerception(self.scene, cfg.visible_box)
        )
        self._controller = ArmController(cfg.motion, self.scene.home_joints, cfg.error_lead_ms)
        self._skills = SkillLibrary(cfg.learning, seed)
        self._fixed = (
            FixedGoals(cfg.fixed_goals, {spec.name: spec for spec in cfg.objects}, cfg.workspace) if cfg.fixed_goals else None
        )
        warm_up()
        self._decoder = MotorCommandDecoder(cfg.workspace)
        self._detector = GoalDetector(cfg.learning.motion_threshold)
        self._commands = {name: self._zeros[name] for name in self.actuators}
        self._position_key: tuple[float, Any] = (math.nan, None)  # (midpoint, visible) of ``_position_field``
        self._counters = dict.fromkeys(COUNTERS, 0)
        self._time_ms = 0.0
        self._step = 0
        self._wake()
        self._events: list[WorldEvent] = []
        self._first_pose: MotorPose | None = None
        self._request: _Request | None = None
        self._action: _Action | None = None
        self._introductions = sorted(cfg.introductions)
        self._seen: dict[str, float] = {}
        self._goal_pulse = _Pulse(self._zeros["goal_perceived"])
        self._error_pulse = _Pulse(self._zeros["error"])
        self._error_time = _Pulse(self._zeros["error_time"])
        self._dmp_pulse = _Pulse(self._zeros["dmp_created"])
        self._end_of_action = _Pulse(self._zeros["end_of_action"])
        with self._physics("reset"):
            self._refresh_percepts()
        for name in present:
            self._event("object_introduced", 0.0, object=name)

    def sense(self) -> dict[str, np.ndarray]:
        self._check_ready()
        now = self._time_ms
        if self._perception.per_tick and not self._asleep:  # asleep, nothing moves: the percepts stand
            with self._physics("sense"):
                self._refresh_percepts()
        return {
            "visible_objects": self._visible_field,
            "object_position": self._object_position(),
            "goal_perceived": self._goal_pulse.read(now),
            "ee_moving": _MOVING[self._action is not None],
            "end_of_action": self._end_of_action.read(now),
            "error": self._error_pulse.read(now),
            "error_time": self._error_time.read(now),
            "dmp_created": self._dmp_pulse.read(now),
        }

    def _object_position(self) -> np.ndarray:
        """``object_position_field`` of this tick, made again only when the selection midpoint or the visible
        objects (a new list at each perception) changed."""
        midpoint = selection_midpoint(self._commands["object_decision"])
        if midpoint != self._position_key[0] or self._visible is not self._position_key[1]:
            self._position_field = selected_position_field(self.config.workspace, midpoint, self._visible)
            self._position_key = (midpoint, self._visible)
        return self._position_field

    def actuate(self, commands: Mapping[str, np.ndarray]) -> None:
        self._check_ready()
        for name, value in commands.items():
            if value is self._commands.get(name):
                continue  # the binding's view of the same buffer as last tick: checked then
            if name not in self.actuators:
                raise ValueError(f"unknown actuator {name!r}; the Panda world's actuators are {sorted(self.actuators)}")
            array = np.asarray(value)  # read before the next architecture step (the binding's contract)
            if array.dtype.kind != "f":
                array = array.astype(float)
            if array.shape != self.actuators[name].shape:
                raise ValueError(f"actuator {name!r} expects shape {self.actuators[name].shape}, got {array.shape}")
            self._commands[name] = array
        pose = self._decoder.decode(self._commands["motor_command"])
        if pose is None or self._action is not None or self._request is not None:
            return
        if float(self._commands["exploit"]) > ON:
            self._first_pose = None
            self._request = self._exploitation_request(pose)
            if self._request is None:
                self._counters["rejected_poses"] += 1
        elif self._first_pose is None:
            self._first_pose = pose
        else:
            self._request = self._exploration_request(self._first_pose, pose)
            self._first_pose = None

    def advance(self, dt_ms: float) -> None:
        self._check_ready()
        if dt_ms < 0:
            raise ValueError(f"dt_ms must be >= 0, got {dt_ms}")
        target_ms = self._time_ms + dt_ms
        last_step = math.floor(target_ms * self.config.physics_hz / 1000.0 + 1e-9)
        if self._asleep and self._request is None and self._action is None and self._step < last_step and not (
            self._introductions and self._introductions[0][0] <= target_ms + self._physics_ms
        ):
            # asleep with nothing asked and nothing due: each control update of the loop below would find nothing to
            # do (no introduction due, no respawn check while asleep, still resting) and no physics step would run
            self._step = last_step
            self._time_ms = target_ms
            return
        every, step_physics = self._control_every, self.scene.step
        try:  # the hot loop of the world: the _physics guard spelled out, its lookups hoisted
            while self._step < last_step:
                if self._step % every == 0:
                    self._control_update()
                    self._asleep = self._resting()
                if not self._asleep:
                    step_physics()
                self._step += 1
        except pybullet.error as exc:
            raise self._physics_failure("advance", exc) from exc
        self._time_ms = target_ms

    def _wake(self) -> None:
        self._rest_since, self._asleep = self._step, False

    def _resting(self) -> bool:
        """At rest for ``rest_ms`` in a row (checked at the control rate; see ``WorldConfig.sleep_at_rest``)."""
        cfg = self.config
        if not cfg.sleep_at_rest:
            return False
        if self._action is not None or self._request is not None:
            self._wake()
            return False
        if self._asleep:  # nothing moves while the physics sleeps
            return True
        if not self.scene.at_rest(cfg.rest_speed, cfg.rest_spin):
            self._wake()
            return False
        return (self._step - self._rest_since) * self._physics_ms >= cfg.rest_ms

    def drain_events(self) -> list[WorldEvent]:
        events, self._events = self._events, []
        return events

    def object_poses(self) -> dict[str, np.ndarray]:
        """Every configured object; NaN while it is not on the table (not yet introduced)."""
        self._check_ready()
        with self._physics("object_poses"):
            return {
                name: self.scene.object_pose(name) if name in self.scene.present else np.full(7, np.nan)
                for name in self.scene.object_names
            }

    def status(self) -> WorldStatus:
        return WorldStatus(counters={name: float(count) for name, count in self._counters.items()})

    def close(self) -> None:
        if self.scene is not None:
            try:
                self.scene.close()
            except pybullet.error:
                pass
            self.scene = None

    # ------------------------------------------------------------------------------------------ internals
    @property
    def learned_goals(self) -> Sequence[LearnedGoal]:
        return tuple(self._skills.goals)

    @contextmanager
    def _physics(self, operation: str) -> Iterator[None]:
        """Turn any PyBullet failure into a ``WorldError`` (and a ``failure`` event); the world stays failed."""
        try:
            yield
        except pybullet.error as exc:
            raise self._physics_failure(operation, exc) from exc

    def _physics_failure(self, operation: str, exc: Exception) -> WorldError:
        connected = self.scene is not None and self.scene.client.connected()
        self._failed = (
            f"the physics simulation (PyBullet) failed during {operation}() at t = {self._time_ms / 1000:g} s "
            f"(physics server {'still connected' if connected else 'disconnected'}): {exc}"
        )
        self._events.append(WorldEvent(self._time_ms, "failure", detail=self._failed))
        return WorldError(self._failed)

    def _check_ready(self) -> None:
        if self._failed is not None:
            raise WorldError(self._failed)
        if self.scene is None:
            raise RuntimeError("the world is not built (or was closed): call reset(seed) first")

    def _now_ms(self) -> float:
        return self._step * self._physics_ms

    def _event(self, kind: str, time_ms: float, **fields: Any) -> None:
        self._events.append(panda_event(time_ms, kind, **fields))

    def _refresh_percepts(self) -> dict[str, ObjectPercept]:
        self._percepts = self._perception.perceive()
        for percept in self._percepts.values():
            if percept.visible:
                self._seen[percept.name] = percept.colour_code
        # what sense() reports of them, made here once rather than at every tick
        self._visible = [(p.colour_code, p.x, p.y) for p in self._percepts.values() if p.visible]
        self._visible_field = self._visible_objects()
        return self._percepts

    def _visible_objects(self) -> np.ndarray:
        if self.config.accumulate_seen:
            colours = tuple(self._seen.values())
        else:
            colours = tuple(p.colour_code for p in self._percepts.values() if p.visible)
        return _colour_bumps(tuple(int(c) for c in colours))

    def _exploitation_request(self, pose: MotorPose) -> _Request | None:
        """Which DMP runs and which models train: ``dmp_neurons`` picks the DMP, ``current_goal`` the models; each
        falls back on the other. None when neither designates a learned goal."""
        goals = self._skills.goals
        goal_cell = peak_cell(self._commands["current_goal"], ON)
        tolerance = self.config.learning.exploit_tolerance
        trained = None if goal_cell is None else self._skills.find(goal_cell[1], goal_cell[0], tolerance)
        dmp_cell = peak_cell(self._commands["dmp_neurons"], ON)
        executed = goals[dmp_cell[0]] if dmp_cell is not None and dmp_cell[0] < len(goals) else trained
        if executed is None:
            return None
        return _Request("exploit", pose, dmp_goal=executed, trained_goal=trained or executed)

    def _exploration_request(self, first: MotorPose, second: MotorPose) -> _Request:
        """The architecture's two poses, or, while a fixed goal is pending, the scripted stroke for it."""
        target = None if self._fixed is None else self._fixed.target(self._percepts, second)
        if target is None:
            return _Request("explore", first, second)
        name = self._fixed.pending(target.name)
        return _Request("explore", *self._fixed.stroke(target, name), scripted=name)

    def _goals_seen(self, outcome: list[PerceivedGoal], request: _Request) -> list[PerceivedGoal]:
        """The goals an outcome shows the architecture: with fixed goals, only known ones and the scripted one."""
        if self._fixed is None:
            return outcome
        return [
            g for g in outcome
            if self._skills.find(g.colour_code, g.field_position) is not None
            or (request.scripted is not None and self._fixed.accepts(g, request.scripted))
        ]

    # ----------------------------------------------------------------------------------- control update
    def _control_update(self) -> None:
        now = self._now_ms()
        self._introduce_due(now)
        self._respawn_out_of_reach(now)
        if self._request is not None and self._action is None:
            self._start_action(now)
        action = self._action
        if action is None:
            return
        scene = self.scene
        ee = scene.ee_position()
        if self._controller.recording and (self._step - action.start_step) % self._demo_every == 0:
            action.demo.append(ee)
        target, milestones = self._controller.update(now / 1000.0, ee, scene.joint_positions())
        for milestone in milestones:
            self._on_milestone(milestone, now, ee)
        if target.ee is not None:
            scene.command_ee(target.ee)
        else:
            scene.command_joints(target.joints)

    def _introduce_due(self, now: float) -> None:
        changed = False
        while self._introductions and self._introductions[0][0] <= now and self._action is None:
            _, name = self._introductions.pop(0)
            self.scene.place(name, self._spawn[name])
            self._event("object_introduced", now, object=name)
            changed = True
        if changed:
            self._wake()
            self._refresh_percepts()

    def _respawn_out_of_reach(self, now: float) -> None:
        if self._asleep:  # nothing has moved since the last check
            return
        eoa = self._end_of_action.until_ms > now
        respawned = False
        for name in self.scene.present:
            rule = self.scene.spec(name).respawn
            x, y, z = self.scene.object_position(name)
            if not rule.out_of_reach(x, y, z) or (rule.after_action_only and not eoa):
                continue
            if self._action is not None:
                self._detector.freeze(name, (x, y))
            self.scene.place(name, rule.respawn_xy)
            self._counters["respawns"] += 1
            self._event("respawn", now, object=name, detail=f"from ({x:.3f}, {y:.3f}, {z:.3f})")
            self._wake()
            respawned = True
        if respawned:
            self._refresh_percepts()

    def _start_action(self, now: float) -> None:
        request, self._request = self._request, None
        ee = self.scene.ee_position()
        self._detector.latch(self._refresh_percepts())
        if request.kind == "explore":
            first, second = (request.first.x, request.first.y), (request.second.x, request.second.y)
            segments = self._controller.push_plan(ee, first, second)
            self._counters["explorations"] += 1
        else:
            goal = np.array([request.first.x, request.first.y, self.config.motion.push_height])
            rollout = request.dmp_goal.dmp.rollout(ee, goal, dt=1.0 / self.config.control_hz)
            points = rollout.positions.copy()
            points[:, 2] = np.maximum(points[:, 2], self.config.motion.push_height)
            segments = self._controller.path_plan(rollout.times, points)
            self._counters["exploitations"] += 1
        self._controller.start(segments, now / 1000.0)
        self._action = _Action(request, start_step=self._step)
        self._counters["actions"] += 1
        detail = request.kind if request.dmp_goal is None else f"exploit dmp {request.dmp_goal.index}"
        self._event("action_start", now, ee_position=tuple(ee), detail=detail)

    def _on_milestone(self, milestone: Milestone, now: float, ee: np.ndarray) -> None:
        action = self._action
        if milestone == "stroke":
            action.ee_final = ee
        elif milestone == "home":
            outcome = self._goals_seen(self._detector.detect(self._refresh_percepts()), action.request)
            self._perceive_goals(outcome, now)
            if action.request.kind == "explore" and float(self._commands["explore"]) > ON:
                self._discover(outcome, action, now)
            elif action.request.kind == "exploit" and float(self._commands["exploit"]) > ON:
                self._practise(outcome, action, now)
        elif milestone == "rest":
            self._action = None
            self._first_pose = None
            self._end_of_action.set(1.0, now, self.config.end_of_action_ms)
            self._event("action_end", now, ee_position=tuple(ee), detail=action.request.kind)

    def _perceive_goals(self, outcome: list[PerceivedGoal], now: float) -> None:
        field_ = np.zeros((FIELD, FIELD))
        for goal in outcome:
            self._event(
                "goal_perceived", now, object=goal.name, goal_angle=goal.angle, field_position=goal.field_position,
                ee_position=tuple(self._action.ee_final), detail=f"moved {goal.displacement:.3f} m",
            )
            row, col = int(goal.field_position), int(goal.colour_code)
            if 0 < row < FIELD and 0 < col < FIELD:
                field_ += gauss2d(field_.shape, row, col)
        if outcome:
            self._goal_pulse.set(field_, now, self.config.goal_hold_ms)

    def _discover(self, outcome: list[PerceivedGoal], action: _Action, now: float) -> None:
        """A new goal from an exploratory push: the unknown goal of the object that moved most, if any."""
        unknown = [g for g in outcome if self._skills.find(g.colour_code, g.field_position) is None]
        if not unknown or self._skills.full or len(action.demo) < 3:
            return
        perceived = max(unknown, key=lambda g: g.displacement)
        ee_xy = (float(action.ee_final[0]), float(action.ee_final[1]))
        learned, error = self._skills.discover(perceived, np.array(action.demo), 1.0 / self.config.demo_hz, ee_xy)
        scripted = action.request.scripted
        if scripted is not None:
            self._fixed.discovered[(learned.object_name, scripted)] = learned.index
        self._counters["goals_discovered"] += 1
        self._dmp_pulse.set(one_hot(self.config.learning.max_goals, learned.index), now, self.config.dmp_pulse_ms)
        self._event(
            "goal_discovered", now, object=learned.object_name, goal_angle=learned.angle,
            field_position=learned.field_position, ee_position=tuple(action.ee_final), value=error,
            detail=f"dmp {learned.index}, {'' if scripted is None else f'goal {scripted}, '}{len(action.demo)} demonstration points",
        )
        self._pulse_error(learned, error, now, "first error of a new goal")

    def _practise(self, outcome: list[PerceivedGoal], action: _Action, now: float) -> None:
        """Exploitation: if the goal's object moved, train its models on the outcome (no pulse otherwise)."""
        goal = action.request.trained_goal
        moved = [g for g in outcome if g.name == goal.object_name]
        if not moved:
            return
        error = self._skills.practise(goal, moved[0], (float(action.ee_final[0]), float(action.ee_final[1])))
        self._pulse_error(goal, error, now, f"exploitation outcome {moved[0].field_position:.1f}")

    def _pulse_error(self, goal: LearnedGoal, error: float, now: float, detail: str) -> None:
        cfg = self.config
        bump = gauss2d((FIELD, FIELD), goal.field_position, goal.colour_code, error)
        self._error_pulse.set(bump, now, cfg.error_pulse_ms)
        self._error_time.set(1.0, now, cfg.error_pulse_ms)
        self._counters["errors"] += 1
        self._event(
            "error", now, object=goal.object_name, goal_angle=goal.angle, field_position=goal.field_position,
            value=error, detail=f"dmp {goal.index}: {detail}",
        )


EVENT_SCHEMA = PANDA_EVENTS
"""The events ``make_world``'s worlds report (read by a sweep before it builds a world)."""


def make_world(**options: Any) -> PandaWorld:
    """A Panda world from ``WorldConfig`` overrides (nested configs as dicts); call ``reset(seed)`` before use."""
    return PandaWorld(world_config(**options))
