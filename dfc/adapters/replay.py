"""A robot-free world that replays scripted outcomes: the paper's appendix simulations without a robot.

The world acts on a clock: one action per ``action_period`` (``ee_moving`` during its first
``action_duration``, ``end_of_action`` for 1 s at its end). What an action yields is scripted:

* while the architecture explores (its ``explore`` output > 0.8), an exploration action can discover
  a goal (``discoveries``: the n-th exploration yields goal (colour, angle) with a first error): the goal
  is perceived for 2 s, a DMP is created (one-hot pulse on ``dmp_created``) and the first error is
  delivered;
* ``introductions`` deliver a goal at a given time whatever the architecture does (the paper's
  persistence simulations start with two known goals);
* while it exploits (``exploit`` > 0.8), the action is a trial on the current goal (the arg-max > 0.8 of
  ``current_goal``, matched to a scripted goal within 3 cells); every ``trials_per_sample``-th trial of
  a selection delivers the goal's next replayed error sample ("once a goal is selected, the robot performs
  four trials without success before receiving a sample", appendix "Persistence in the Locus Coeruleus").

An error is a bump of height = error at (goal, colour) for 1 s with ``error_time`` on, delivered
``error_lead`` before ``end_of_action`` (the paper computes the error while the arm returns home).
The script is YAML (``--world-option script=FILE``)::

    action_period: 5 s
    action_duration: 3 s
    trials_per_sample: 5
    objects: [{colour: 24, from: 0 s}, {colour: 80, from: 0 s, until: 120 s}]
    discoveries: [{exploration: 2, colour: 24, goal: 87, error: 0.55}]
    goals: [{colour: 24, goal: 87, errors: [0.55, 0.5, 0.3]}]
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Optional, Sequence

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from dfc.adapters.world import ChannelSpec, EventField, EventSchema, WorldEvent, WorldStatus
from dfc.lang.diagnostics import DiagnosticError, Diagnostics
from dfc.lang.errors import validation_diagnostics
from dfc.lang.schema import Duration
from dfc.lang.yamlsource import read_yaml_file
from dfc.runtime.schedule import Bump, bump_array

SIGMA = 3.0
DMP_SLOTS = 20
REPLAY_EVENTS = EventSchema(
    kinds=("action_start", "action_end", "goal_discovered", "error"),
    fields=(EventField("field_position", "the goal's position in the goal field", "cells (0..100)"),),
)
"""The replay's events: the actions, the scripted discoveries and the errors delivered for a goal."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", populate_by_name=True)


class ObjectInView(_Strict):
    colour: float = Field(ge=0, le=100)
    from_: Duration = Field(0.0, alias="from")
    until: Optional[Duration] = None


class Discovery(_Strict):
    exploration: int = Field(ge=1, description="the n-th exploratory action yields this goal")
    colour: float = Field(ge=0, le=100)
    goal: float = Field(ge=0, le=100)
    error: float = Field(ge=0, le=1)


class Introduction(_Strict):
    at: Duration = Field(description="when the goal is perceived (whatever the architecture is doing)")
    colour: float = Field(ge=0, le=100)
    goal: float = Field(ge=0, le=100)
    error: float = Field(ge=0, le=1)


class ScriptedGoal(_Strict):
    colour: float = Field(ge=0, le=100)
    goal: float = Field(ge=0, le=100)
    errors: list[float] = Field(min_length=1, description="error samples, replayed in order (the last repeats)")


class Script(_Strict):
    description: str = ""
    action_period: Duration = 5000.0
    action_duration: Duration = 3000.0
    error_lead: Duration = 250.0
    trials_per_sample: int = Field(5, ge=1)
    objects: list[ObjectInView] = Field(default_factory=list)
    discoveries: list[Discovery] = Field(default_factory=list)
    introductions: list[Introduction] = Field(default_factory=list)
    goals: list[ScriptedGoal] = Field(default_factory=list)


def load_script(path: str | Path) -> Script:
    diag = Diagnostics()
    data, source = read_yaml_file(Path(path), diag)
    diag.raise_if_errors()
    try:
        return Script.model_validate(data)
    except ValidationError as exc:
        validation_diagnostics(exc, data, source, diag, Script)
        raise DiagnosticError(diag) from None


@dataclass
class _Pulse:
    start: float
    end: float
    value: np.ndarray


@dataclass
class _GoalState:
    goal: ScriptedGoal
    trials: int = 0
    samples: int = 0


class ReplayWorld:
    """See the module docstring. Implements ``dfc.adapters.world.World``."""

    event_schema = REPLAY_EVENTS

    def __init__(self, script: Script):
        self.script = script
        self.sensors = {
            "visible_objects": ChannelSpec((100,), "bumps at the colours in view"),
            "object_position": ChannelSpec((100, 100), "always empty (no arm)"),
            "goal_perceived": ChannelSpec((100, 100), "a discovered goal, for 2 s"),
            "end_of_action": ChannelSpec((), "1 for 1 s at the end of each action"),
            "ee_moving": ChannelSpec((), "1 during an action's movement"),
            "error": ChannelSpec((100, 100), "error bump of the current goal, for 1 s"),
            "error_time": ChannelSpec((), "1 while an error is delivered"),
            "dmp_created": ChannelSpec((DMP_SLOTS,), "one-hot pulse when a goal is discovered"),
        }
        self.actuators = {
            "explore": ChannelSpec((), "the explore node"),
            "exploit": ChannelSpec((), "the exploit node"),
            "current_goal": ChannelSpec((100, 100), "the goal being learned"),
        }
        self.reset(0)

    def reset(self, seed: int) -> None:
        self.time_ms = 0.0
        self.pulses: dict[str, list[_Pulse]] = {name: [] for name in ("goal_perceived", "end_of_action", "error", "error_time", "dmp_created")}
        self.commands: dict[str, np.ndarray] = {name: np.zeros(spec.shape) for name, spec in self.actuators.items()}
        self.events: list[WorldEvent] = [WorldEvent(0.0, "action_start")]
        self.scheduled: list[WorldEvent] = []  # events of the future (an error delivered later): released in time order
        self.action_index = 0
        self.explorations = 0
        self.pending = sorted(self.script.introductions, key=lambda i: i.at)
        self.goals = [_GoalState(g) for g in self.script.goals]
        self._selected: Optional[_GoalState] = None
        self.counters = {"actions": 0.0, "goals_discovered": 0.0, "exploitations": 0.0, "samples": 0.0}
        self._outcome_done = False

    # ------------------------------------------------------------------------------------------
    def _bump(self, goal: float, colour: float, amplitude: float) -> np.ndarray:
        return bump_array(Bump(center=[goal, colour], sigma=[SIGMA], amplitude=amplitude), (100, 100))

    def _active(self, name: str) -> np.ndarray:
        """Pulses on a channel: bumps add up; on/off signals (0-D, one-hot) are on if any pulse is."""
        shape = self.sensors[name].shape
        total = np.zeros(shape)
        for p in self.pulses[name]:
            if p.start <= self.time_ms < p.end:
                total = total + p.value if len(shape) == 2 else np.maximum(total, p.value)
        return total

    def sense(self) -> Mapping[str, np.ndarray]:
        t = self.time_ms
        visible = np.zeros(100)
        for obj in self.script.objects:
            if obj.from_ <= t and (obj.until is None or t < obj.until):
                visible += bump_array(Bump(center=[obj.colour], sigma=[SIGMA]), (100,))
        phase = t - self.action_index * self.script.action_period
        out = {name: self._active(name) for name in self.pulses}
        out["visible_objects"] = visible
        out["object_position"] = np.zeros((100, 100))
        out["ee_moving"] = np.array(1.0 if 0.0 <= phase < self.script.action_duration else 0.0)
        return out

    def actuate(self, commands: Mapping[str, np.ndarray]) -> None:
        for name, value in commands.items():
            self.commands[name] = np.array(value, dtype=float)  # a copy: the views change at the next step

    def _current_goal(self) -> Optional[_GoalState]:
        field_ = self.commands["current_goal"]
        if field_.max() <= 0.8:
            return None
        row, col = np.unravel_index(int(np.argmax(field_)), field_.shape)
        best = min(self.goals, key=lambda g: abs(g.goal.goal - row) + abs(g.goal.colour - col), default=None)
        if best is None or abs(best.goal.goal - row) > 3 or abs(best.goal.colour - col) > 3:
            return None
        return best

    def _deliver_error(self, goal: float, colour: float, value: float, at: float) -> None:
        self.pulses["error"].append(_Pulse(at, at + 1000.0, self._bump(goal, colour, value)))
        self.pulses["error_time"].append(_Pulse(at, at + 1000.0, np.array(1.0)))
        self.scheduled.append(WorldEvent(at, "error", fields={"field_position": goal}, value=value, detail=f"colour {colour:g}"))

    def _discover(self, colour: float, goal: float, error: float, t: float, error_at: float) -> None:
        """A new goal: perceived for 2 s, a DMP created (1 s pulse), its first error delivered."""
        index = int(self.counters["goals_discovered"])
        self.pulses["goal_perceived"].append(_Pulse(t, t + 2000.0, self._bump(float(int(goal)), float(int(colour)), 1.0)))
        one_hot = np.zeros(DMP_SLOTS)
        one_hot[min(index, DMP_SLOTS - 1)] = 1.0
        self.pulses["dmp_created"].append(_Pulse(t, t + 1000.0, one_hot))
        self._deliver_error(goal, colour, error, error_at)
        self.counters["goals_discovered"] += 1
        self.events.append(WorldEvent(t, "goal_discovered", fields={"field_position": goal}, value=error, detail=f"colour {colour:g}"))

    def _outcome(self) -> None:
        """The action's movement is over: what did it yield?"""
        t = self.time_ms
        end = self.action_index * self.script.action_period + self.script.action_period - 1000.0
        error_at = max(t, end - self.script.error_lead)
        explore = float(self.commands["explore"]) > 0.8
        exploit = float(self.commands["exploit"]) > 0.8
        if explore and not exploit:
            self.explorations += 1
            for d in self.script.discoveries:
                if d.exploration == self.explorations:
                    self._discover(d.colour, d.goal, d.error, t, error_at)
        elif exploit:
            state = self._current_goal()
            self.counters["exploitations"] += 1
            if state is not self._selected:  # a new selection: its trials count from zero
                self._selected = state
                if state is not None:
                    state.trials = 0
            if state is not None:
                state.trials += 1
                if state.trials % self.script.trials_per_sample == 0:
                    value = state.goal.errors[min(state.samples, len(state.goal.errors) - 1)]
                    state.samples += 1
                    self.counters["samples"] += 1
                    self._deliver_error(state.goal.goal, state.goal.colour, value, error_at)

    def advance(self, dt_ms: float) -> None:
        self.time_ms += dt_ms
        while self.pending and self.pending[0].at <= self.time_ms:
            i = self.pending.pop(0)
            self._discover(i.colour, i.goal, i.error, self.time_ms, self.time_ms + 250.0)
            self.pulses["end_of_action"].append(_Pulse(self.time_ms + 1250.0, self.time_ms + 2250.0, np.array(1.0)))
        period = self.script.action_period
        start = self.action_index * period
        if not self._outcome_done and self.time_ms >= start + self.script.action_duration:
            self._outcome()
            self._outcome_done = True
        if self.time_ms >= start + period - 1000.0 and not any(p.start >= start for p in self.pulses["end_of_action"]):
            eoa = start + period - 1000.0
            self.pulses["end_of_action"].append(_Pulse(eoa, eoa + 1000.0, np.array(1.0)))
            self.events.append(WorldEvent(eoa, "action_end"))
            self.counters["actions"] += 1
        if self.time_ms >= start + period:
            self.action_index += 1
            self._outcome_done = False
            self.events.append(WorldEvent(self.time_ms, "action_start"))
        for name in self.pulses:
            self.pulses[name] = [p for p in self.pulses[name] if p.end > self.time_ms]
        due = [e for e in self.scheduled if e.time_ms <= self.time_ms]
        if due:
            self.scheduled = [e for e in self.scheduled if e.time_ms > self.time_ms]
            self.events.extend(due)
        self.events.sort(key=lambda e: e.time_ms)  # stable: same-time events keep their order

    def drain_events(self) -> Sequence[WorldEvent]:
        events, self.events = self.events, []
        return events

    def object_poses(self) -> Mapping[str, np.ndarray]:
        return {}

    def status(self) -> WorldStatus:
        return WorldStatus(dict(self.counters))

    def close(self) -> None:
        pass


EVENT_SCHEMA = REPLAY_EVENTS


def make_world(script: str | Path | None = None, **overrides: Any) -> ReplayWorld:
    """The replay world of a script file; options override script entries (e.g. trials_per_sample=3)."""
    base = load_script(script).model_dump(by_alias=True) if script else {}
    try:
        return ReplayWorld(Script.model_validate({**base, **overrides}))
    except ValidationError as exc:
        raise ValueError(f"bad replay script option: {exc.errors()[0]['loc']}: {exc.errors()[0]['msg']}") from None


__all__ = ["ReplayWorld", "Script", "load_script", "make_world"]
