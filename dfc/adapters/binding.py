"""Bind a world to an architecture: which sensor feeds which input port, which output port drives which
actuator; then step both in lock-step.

A bindings file (YAML)::

    world: panda                        # a registered world, or module:function
    description: The curiosity architecture on the simulated Panda.
    options: {objects: [cube]}          # default world options (the command line adds or overrides)
    sensors:                            # world sensor -> architecture input port
      visible_objects: visible_objects
    actuators:                          # world actuator <- architecture output port
      motor_command: motor_command

Every name and shape is checked before the run starts; a mismatch is an error naming the bindings file
and line. Each tick: sensors -> input ports, one architecture step, output ports -> actuators, then the
world advances by dt (a physics world runs its substeps and keeps any fractional remainder). World
events go to the recording's ``/world/events``, object poses to ``/world/objects`` at the record rate.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Optional

import numpy as np

from dfc.adapters.world import World, WorldError
from dfc.lang.diagnostics import DiagnosticError, Diagnostics, Location, did_you_mean
from dfc.lang.yamlsource import SourceMap, read_yaml, read_yaml_file

WORLDS: dict[str, str] = {
    "panda": "sim.panda:make_world",
    "replay": "dfc.adapters.replay:make_world",
}
"""Registered worlds: name -> "module:factory"; a factory takes keyword options and returns a World."""


@dataclass
class Bindings:
    world: str
    sensors: dict[str, str]
    actuators: dict[str, str]
    options: dict[str, Any] = field(default_factory=dict)
    description: str = ""
    file: str = ""
    source: Optional[SourceMap] = None

    def where(self, *path: Any) -> Location:
        return self.source.value(path) if self.source is not None else Location(self.file)


def load_bindings(path: str | Path) -> Bindings:
    diag = Diagnostics()
    data, source = read_yaml_file(Path(path), diag)
    diag.raise_if_errors()
    if not isinstance(data, dict):
        diag.error("a bindings file is a mapping with `world`, `sensors` and `actuators`", source.value(()))
        raise DiagnosticError(diag)
    for key in data:
        if key not in ("world", "description", "options", "sensors", "actuators"):
            diag.error(f"unknown key `{key}` in bindings", source.key((key,)), hint=did_you_mean(str(key), ["world", "description", "options", "sensors", "actuators"]))
    for key in ("sensors", "actuators", "options"):
        if key in data and not isinstance(data[key], dict):
            diag.error(f"`{key}` must be a mapping", source.value((key,)))
    if not isinstance(data.get("world"), str):
        diag.error("`world` must name a world, e.g. `world: panda`", source.value(("world",)))
    diag.raise_if_errors()
    return Bindings(
        world=data["world"],
        sensors={str(k): str(v) for k, v in (data.get("sensors") or {}).items()},
        actuators={str(k): str(v) for k, v in (data.get("actuators") or {}).items()},
        options=dict(data.get("options") or {}),
        description=str(data.get("description", "")),
        file=str(path),
        source=source,
    )


def make_world(name: str, options: Mapping[str, Any]) -> World:
    target = WORLDS.get(name, name)
    if ":" not in target:
        raise ValueError(f"unknown world `{name}`; registered worlds: {', '.join(sorted(WORLDS))} (or give module:function)")
    module_name, _, function = target.partition(":")
    try:
        factory: Callable[..., World] = getattr(importlib.import_module(module_name), function)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"cannot load world `{name}` ({target}): {exc}") from None
    return factory(**options)


def check_bindings(bindings: Bindings, world: World, stepper: Any) -> None:
    """Every sensor/actuator and port exists and their shapes agree (DiagnosticError otherwise)."""
    diag = Diagnostics()
    ports = stepper.input_ports
    outputs = {n.id: n for n in stepper.network.nodes.values() if n.kind == "output_port" and n.element is not None and not n.element.module}
    for sensor, port in bindings.sensors.items():
        where = bindings.where("sensors", sensor)
        if sensor not in world.sensors:
            diag.error(f"the {bindings.world} world has no sensor `{sensor}`", where, hint=did_you_mean(sensor, world.sensors) or f"sensors: {', '.join(sorted(world.sensors))}")
        elif port not in ports:
            diag.error(f"the architecture has no input port `{port}`", where, hint=did_you_mean(port, ports) or f"input ports: {', '.join(sorted(ports))}")
        elif tuple(world.sensors[sensor].shape) != tuple(ports[port].shape):
            diag.error(f"sensor `{sensor}` gives shape {list(world.sensors[sensor].shape)} but port `{port}` has shape {list(ports[port].shape)}", where, hint="bind it to a port of the same shape")
    for actuator, port in bindings.actuators.items():
        where = bindings.where("actuators", actuator)
        if actuator not in world.actuators:
            diag.error(f"the {bindings.world} world has no actuator `{actuator}`", where, hint=did_you_mean(actuator, world.actuators) or f"actuators: {', '.join(sorted(world.actuators))}")
        elif port not in outputs:
            diag.error(f"the architecture has no output port `{port}`", where, hint=did_you_mean(port, outputs) or f"output ports: {', '.join(sorted(outputs))}")
        elif tuple(world.actuators[actuator].shape) != tuple(outputs[port].shape):
            diag.error(f"actuator `{actuator}` expects shape {list(world.actuators[actuator].shape)} but port `{port}` has shape {list(outputs[port].shape)}", where, hint="bind it to a port of the same shape")
    diag.raise_if_errors()


class AttachedWorld:
    """A world stepped with a simulator: ``before_step``/``after_step`` are the simulator's hooks."""

    def __init__(self, world: World, bindings: Bindings, sim: Any, seed: int, record_every: int = 1):
        self.world = world
        self.bindings = bindings
        self.recorder = None
        self.record_every = record_every
        self.dt_ms = sim.dt_ms
        if sim.stepper.batch != 1:
            raise ValueError("a world drives one instance; run it with --batch 1")
        self.events: list[Any] = []
        world.reset(seed)

    def before_step(self, sim: Any) -> None:
        observation = self.world.sense()
        for sensor, port in self.bindings.sensors.items():
            sim.stepper.set_input(port, observation[sensor])

    def after_step(self, sim: Any) -> None:
        commands = {actuator: sim.stepper.read(port, "output")[0] for actuator, port in self.bindings.actuators.items()}
        self.world.actuate(commands)
        self.world.advance(self.dt_ms)
        events = list(self.world.drain_events())
        self.events.extend(events)
        if self.recorder is not None:
            if events:
                self.recorder.world_events(events)
            if sim.step_index % self.record_every == 0:
                poses = {name: pose for name, pose in self.world.object_poses().items()}
                if poses:
                    self.recorder.object_poses(poses)

    def status_text(self) -> str:
        counters = self.world.status().counters
        return "  ".join(f"{k.replace('_', ' ')} {v:g}" for k, v in counters.items() if k in ("goals_discovered", "actions", "exploitations"))

    def summary(self) -> str:
        counters = self.world.status().counters
        return ", ".join(f"{v:g} {k.replace('_', ' ')}" for k, v in counters.items())

    def close(self) -> None:
        self.world.close()


def default_bindings_path(architecture_file: str, world: str) -> Path:
    return Path(architecture_file).resolve().parent / "bindings" / f"{world}.yaml"


def _option_value(text: Any) -> Any:
    if not isinstance(text, str):
        return text
    if "," in text and not text.strip().startswith("["):
        return [_option_value(part.strip()) for part in text.split(",") if part.strip()]
    value, _ = read_yaml(text, "<option>", Diagnostics())
    return value


def attach_world(sim: Any, world_name: str, options: Mapping[str, Any], bindings_path: Optional[Path], architecture: Any) -> AttachedWorld:
    """Build the world, check its bindings against the architecture, attach it to ``sim``."""
    path = Path(bindings_path) if bindings_path else default_bindings_path(architecture.file, world_name)
    if not path.exists():
        raise ValueError(f"no bindings for world `{world_name}`: {path} does not exist (give --bindings FILE)")
    bindings = load_bindings(path)
    if bindings.world != world_name:
        raise ValueError(f"{path} binds world `{bindings.world}`, not `{world_name}`")
    merged = {**bindings.options, **{k: _option_value(v) for k, v in options.items()}}
    try:
        world = make_world(world_name, merged)
    except TypeError as exc:
        raise ValueError(f"bad option for world `{world_name}`: {exc}") from None
    try:
        check_bindings(bindings, world, sim.stepper)
    except DiagnosticError:
        world.close()
        raise
    seed = int(sim.stepper.noise.seeds[0])
    return AttachedWorld(world, bindings, sim, seed, record_every=sim.every)


__all__ = ["AttachedWorld", "Bindings", "WorldError", "attach_world", "check_bindings", "load_bindings", "make_world", "WORLDS"]
