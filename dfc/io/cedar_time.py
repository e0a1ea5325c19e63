"""Cedar's triggers -> one fixed dt, and which trigger steps each looped element.

Each Cedar ``LoopedTrigger`` is a thread that ticks every ``step size`` and hands its listeners a dt
that depends on ``loop mode``: ``fake deltaT`` gives ``fake Euler step size``; ``real deltaT`` gives the
measured wall-clock time since the last tick (nominally ``step size``, more when a tick overruns), which
cannot be reproduced, so the fixed ``fake Euler step size`` is used instead (as newer Cedar does when it
reads such files); ``Simulated`` gives ``simulated time``; the other modes ``step size``. dfc runs one dt
for the whole architecture: the triggers' fixed steps must agree, or ``--dt`` chooses.

Files without a fixed step: a wall-clock trigger (``real deltaT``, ``RealDT``, the old ``RealTime``) saved
without ``fake Euler step size`` gives its nominal ``step size``; one with no step size at all gives 20 ms,
current Cedar's default custom step (``previous custom step size``, cedar/processing/LoopedTrigger.cpp), and so
does a file with no trigger at all (a group template). A
number without a unit in a trigger of the old loop modes (``Fixed``, ``FixedAdaptive``, ``RealTime``,
``Simulated``: files of a Cedar before time units) is milliseconds, the unit of that Cedar's LoopedThread
(cedar/auxiliaries/LoopedThread.cpp: step size x 1000 us). Each choice is said in the report and the YAML.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

from dfc.io.cedar_json import CedarImportError, Group, Step, Trigger
from dfc.io.cedar_steps import CLASSES, is_plugin
from dfc.units import UnitError, format_duration, parse_duration_ms

WALL_CLOCK = ("real deltaT", "RealDT", "RealTime")
OLD_MODES = ("Fixed", "FixedAdaptive", "RealTime", "Simulated")
DEFAULT_STEP_MS = 20.0
WALL_CLOCK_NOTE = (
    "Cedar's `real deltaT` loop mode uses the measured wall-clock time of each tick as dt; that cannot be "
    "reproduced, so dfc integrates with the trigger's fixed step size instead."
)

NO_TRIGGER_NOTE = (
    "the file has no triggers (a group template, stepped by the architecture it is inserted into), so nothing gives a step; "
    "20 ms, current Cedar's default step (`previous custom step size`); pass --dt to choose another"
)


@dataclass
class TriggerInfo:
    name: str
    group: str
    mode: str
    key: str  # the parameter dt was read from
    value: str
    dt_ms: Optional[float]  # None: no time unit or missing
    listeners: list[str] = field(default_factory=list)
    note: str = ""  # how dt was read when the file gives no fixed step with a unit

    def describe(self) -> str:
        where = f" in group `{self.group}`" if self.group else ""
        got = format_duration(self.dt_ms) if self.dt_ms is not None else "no usable duration"
        mode = f"loop mode `{self.mode}`" if self.mode else "no loop mode"
        said = f"trigger `{self.name}`{where} ({mode}): `{self.key}` = {self.value!r} -> {got}"
        return f"{said} ({self.note})" if self.note else said


@dataclass
class Timing:
    dt_ms: float
    triggers: list[TriggerInfo]
    driver: dict[str, Optional[TriggerInfo]]  # looped step path -> the trigger that steps it
    undriven: set[str]  # looped steps of subgroups that no trigger reaches (Cedar never steps them)
    lines: list[str]  # how dt was chosen, for the YAML header and the CLI

    def tick_ms(self, step: Step) -> float:
        """The period of the trigger that steps ``step`` (dt when it has none or no fixed period)."""
        info = self.driver.get(step.path)
        return info.dt_ms if info is not None and info.dt_ms is not None else self.dt_ms


def _info(trigger: Trigger) -> TriggerInfo:
    mode = str(trigger.params.get("loop mode", ""))
    if mode in ("real deltaT", "fake deltaT", "RealDT", "FakeDT", "RealTime"):
        keys = ("fake Euler step size", "step size")
    elif mode == "Simulated":
        keys = ("simulated time", "step size")
    else:
        keys = ("step size", "fake Euler step size")
    key = next((k for k in keys if k in trigger.params), keys[0])
    value = str(trigger.params.get(key, ""))
    note = ""
    try:
        dt: Optional[float] = parse_duration_ms(value)
    except UnitError:
        dt = _plain_number(value) if mode in OLD_MODES else None
        if dt is not None:
            note = "a number without a unit, from a Cedar before time units: milliseconds, the unit of its LoopedThread"
    if dt is not None and dt <= 0:
        dt = None
    if mode in WALL_CLOCK and key == "step size" and dt is not None:
        note = "; ".join(x for x in (note, "no `fake Euler step size` in the file: the trigger's nominal step size") if x)
    if mode in WALL_CLOCK and not any(k in trigger.params for k in keys):
        dt, note = DEFAULT_STEP_MS, "no step size in the file: 20 ms, current Cedar's default step (`previous custom step size`)"
    return TriggerInfo(trigger.name, trigger.group.path, mode, key, value, dt, list(trigger.listeners), note)


def _plain_number(value: str) -> Optional[float]:
    try:
        number = float(value)
    except ValueError:
        return None
    return number if number > 0 and number == number and number != float("inf") else None


def looped(step: Step) -> bool:
    return is_plugin(step.cls) or CLASSES[step.cls].looped


def _looped_in(group: Group) -> list[Step]:
    return [s for g in group.walk() for s in g.steps.values() if looped(s)]


def resolve_timing(root: Group, dt_override_ms: Optional[float]) -> Timing:
    infos: list[TriggerInfo] = []
    driver: dict[str, Optional[TriggerInfo]] = {}
    lines: list[str] = []
    for group in root.walk():
        for trigger in group.triggers:
            info = _info(trigger)
            infos.append(info)
            for name in trigger.listeners:
                if name in group.steps:
                    driver.setdefault(group.steps[name].path, info)
                elif name in group.groups:
                    for step in _looped_in(group.groups[name]):
                        driver.setdefault(step.path, info)
                else:
                    lines.append(f"trigger `{info.name}` lists `{name}`, which is not an element of {group.label} (ignored)")
    # Cedar attaches the root's unclaimed looped elements to its default thread.
    default = next((i for i in infos if i.name == "default thread" and not i.group), None)
    undriven = set()
    for step in _looped_in(root):
        if step.path not in driver:
            driver[step.path] = default if step.group is root else None
            if step.group is not root:
                undriven.add(step.path)
    lines.extend(i.describe() for i in infos)
    if any(i.mode in WALL_CLOCK for i in infos):
        lines.append(WALL_CLOCK_NOTE)
    if dt_override_ms is not None:
        dt = dt_override_ms
        lines.append(f"dt = {format_duration(dt)}, given with --dt")
    elif not infos:
        dt = DEFAULT_STEP_MS
        lines.append(f"dt = {format_duration(dt)}: {NO_TRIGGER_NOTE}")
    else:
        fixed = sorted({i.dt_ms for i in infos if i.dt_ms is not None})
        if not fixed:
            detail = "; ".join(i.describe() for i in infos) or "the file has no triggers"
            raise CedarImportError(f"no trigger gives a step size with a time unit ({detail}); pass --dt, e.g. --dt '20 ms'")
        if len(fixed) > 1:
            raise CedarImportError(
                "the triggers have different step sizes ("
                + "; ".join(i.describe() for i in infos if i.dt_ms is not None)
                + "); dfc integrates everything with one dt: pass --dt"
            )
        dt = fixed[0]
        chosen = [i for i in infos if i.note and i.dt_ms == dt]
        why = f" ({chosen[0].note})" if chosen else ""
        lines.append(f"dt = {format_duration(dt)}, the triggers' fixed step size{why}")
    lines.append("dfc steps every element once per dt, synchronously; Cedar runs each trigger as its own thread (see docs/import-cedar.md).")
    return Timing(dt, infos, driver, undriven, lines)
