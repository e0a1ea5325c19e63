"""Bind a world to an architecture: which sensor feeds which input port, which output port drives which
actuator; then step both in lock-step.

A bindings file (YAML)::

    world: panda                        # registered, module:function or file.py:function (relative to this file)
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
import importlib.util
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Optional

import numpy as np

from dfc.adapters.world import GENERIC_EVENTS, EventSchema, World, WorldError, WorldEvent
from dfc.lang.diagnostics import DiagnosticError, Diagnostics, Location, did_you_mean
from dfc.lang.yamlsource import SourceMap, read_yaml, read_yaml_file
from dfc.runtime.simulator import non_finite_at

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
        """Where the value at ``path`` was written."""
        return self.source.value(path) if self.source is not None else Location(self.file)

    def where_key(self, *path: Any) -> Location:
        """Where the key introducing ``path`` was written (e.g. a sensor's name)."""
        return self.source.key(path) if self.source is not None else Location(self.file)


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
    for key, other in (("sensors", "input port"), ("actuators", "output port")):
        for channel, port in (data.get(key) or {}).items() if isinstance(data.get(key), dict) else ():
            if not isinstance(port, str) or not port.strip():
                diag.error(
                    f"`{key}: {channel}` must name an {other} of the architecture, got {_shown(port)}",
                    source.value((key, channel)),
                    hint=f"write `{channel}: <{other.replace(' ', '_')} name>`",
                )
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


def world_target(name: str, base: Optional[Path] = None) -> str:
    """``module:function`` of a world: a registered name, ``module:function`` as given, or ``file.py:function``
    with the file resolved against ``base`` (default: the current directory)."""
    target = WORLDS.get(name, name)
    module, sep, function = target.rpartition(":")
    if sep and module.endswith(".py"):
        path = Path(module).expanduser()
        if not path.is_absolute():
            path = (base if base is not None else Path.cwd()) / path
        return f"{path.resolve()}:{function}"
    return target


def _load_module(module_name: str) -> Any:
    if not module_name.endswith(".py"):
        return importlib.import_module(module_name)
    path = Path(module_name)
    if not path.is_file():
        raise ImportError(f"{path} does not exist")
    name = f"dfc_world_{path.stem}_{abs(hash(str(path))):x}"
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)  # type: ignore[union-attr]
    except BaseException:
        del sys.modules[name]
        raise
    return module


def make_world(name: str, options: Mapping[str, Any], base: Optional[Path] = None) -> World:
    """Build a world: ``name`` is registered (``WORLDS``), ``module:function`` or ``path/to/file.py:function``."""
    target = world_target(name, base)
    if ":" not in target:
        raise ValueError(f"unknown world `{name}`; registered worlds: {', '.join(sorted(WORLDS))} (or give module:function or file.py:function)")
    module_name, _, function = target.rpartition(":")
    try:
        factory: Callable[..., World] = getattr(_load_module(module_name), function)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"cannot load world `{name}` ({target}): {exc}") from None
    return factory(**options)


def world_event_schema(name: str, base: Optional[Path] = None) -> EventSchema:
    """The events world ``name`` reports, without building it: its module's ``EVENT_SCHEMA`` (the generic
    schema, only ``failure``, when the module gives none). ValueError when the world cannot be loaded."""
    target = world_target(name, base)
    if ":" not in target:
        raise ValueError(f"unknown world `{name}`; registered worlds: {', '.join(sorted(WORLDS))} (or give module:function or file.py:function)")
    try:
        module = _load_module(target.rpartition(":")[0])
    except ImportError as exc:
        raise ValueError(f"cannot load world `{name}` ({target}): {exc}") from None
    schema = getattr(module, "EVENT_SCHEMA", None)
    return schema if isinstance(schema, EventSchema) else GENERIC_EVENTS


def _shown(value: Any) -> str:
    return "nothing" if value is None else f"`{value!r}`" if not isinstance(value, str) else f"`{value}`"


def _dtype(spec: Any) -> Optional[np.dtype]:
    try:
        return np.dtype(getattr(spec, "dtype", "float64"))
    except TypeError:
        return None


def _not_a_port(network: Any, name: str, wanted: str) -> str:
    """What ``name`` is when it is an element but not a top-level ``wanted`` ("input port"/"output port")."""
    node = network.nodes[name]
    kind = node.kind.replace("_", " ")
    module = node.element.module if node.element is not None else ""
    where = f" inside module `{module}`" if module else ""
    return f"`{name}` is {'an' if kind[0] in 'aeiou' else 'a'} {kind}{where}, not a top-level {wanted}"


@dataclass(frozen=True)
class _Side:
    """The words of one side of a bindings file: sensors -> input ports, or actuators <- output ports."""

    section: str  # "sensors"
    channel: str  # "sensor"
    port: str  # "input port"
    other_port: str  # "output port"
    shape_verb: str  # "gives"
    other_section: str  # "actuators"
    wrong_kind: str  # "a sensor feeds an input port"
    other_use: str  # "to drive a world actuator with `{port}`"


_SENSORS = _Side("sensors", "sensor", "input port", "output port", "gives", "actuators", "a sensor feeds an input port", "to drive a world actuator with `{port}`")
_ACTUATORS = _Side("actuators", "actuator", "output port", "input port", "expects", "sensors", "an actuator is driven by an output port", "to feed `{port}` from a world sensor")


def _check_side(diag: Diagnostics, bindings: Bindings, side: _Side, channels: Mapping[str, Any], ports: Mapping[str, Any], others: Mapping[str, Any], network: Any) -> dict[str, Any]:
    """Names, kinds and shapes of one side; returns {channel: spec} of the bindings that passed."""
    passed: dict[str, Any] = {}
    for name, port in getattr(bindings, side.section).items():
        where = bindings.where(side.section, name)
        listing = f"{side.port}s: {', '.join(sorted(ports))}"
        if name not in channels:
            diag.error(f"the {bindings.world} world has no {side.channel} `{name}`", bindings.where_key(side.section, name), hint=did_you_mean(name, channels) or f"its {side.channel}s: {', '.join(sorted(channels))}")
        elif port in others:
            diag.error(f"`{port}` is an {side.other_port} of the architecture; {side.wrong_kind}", where, hint=f"{side.other_use.format(port=port)}, bind it under `{side.other_section}:`; {listing}")
        elif port not in ports and port in network.nodes:
            hint = f"add a top-level `{port.rsplit('.', 1)[-1]}: {{kind: output_port}}` coupled from `{port}`, and bind that; {listing}" if side is _ACTUATORS else f"{side.channel}s feed the architecture's top-level {side.port}s: {', '.join(sorted(ports))}"
            diag.error(_not_a_port(network, port, side.port), where, hint=hint)
        elif port not in ports:
            diag.error(f"the architecture has no {side.port} `{port}`", where, hint=did_you_mean(port, ports) or listing)
        elif tuple(channels[name].shape) != tuple(ports[port].shape):
            shape = list(channels[name].shape)
            diag.error(f"{side.channel} `{name}` {side.shape_verb} shape {shape} but port `{port}` has shape {list(ports[port].shape)}", where, hint=f"bind `{name}` to an {side.port} of shape {shape}, or give `{port}` that shape in the architecture")
        else:
            passed[name] = channels[name]
    return passed


def check_bindings(bindings: Bindings, world: World, stepper: Any) -> None:
    """Every sensor/actuator and port exists, is the right kind, and their shapes and dtypes agree
    (``DiagnosticError`` naming the bindings file and line otherwise)."""
    diag = Diagnostics()
    network = stepper.network
    inputs = stepper.input_ports
    outputs = {n.id: n for n in network.nodes.values() if n.kind == "output_port" and n.element is not None and not n.element.module}
    arch_dtype = np.dtype(getattr(stepper, "dtype", np.float64))
    sensors = _check_side(diag, bindings, _SENSORS, world.sensors, inputs, outputs, network)
    actuators = _check_side(diag, bindings, _ACTUATORS, world.actuators, outputs, inputs, network)
    fed: dict[str, str] = {}
    for sensor, port in bindings.sensors.items():
        if sensor not in world.sensors or port not in inputs:
            continue
        if port in fed:
            first = bindings.where("sensors", fed[port])
            diag.error(f"input port `{port}` is already fed by sensor `{fed[port]}` (line {first.line}); an input port takes one sensor", bindings.where("sensors", sensor), hint="remove one of the two bindings")
        fed.setdefault(port, sensor)
    for sensor, spec in sensors.items():
        dtype = _dtype(spec)
        if dtype is None or dtype.kind not in "biuf":
            diag.error(f"sensor `{sensor}` gives {getattr(spec, 'dtype', '?')} values; an input port takes real numbers (bool, int or float), cast to {arch_dtype.name}", bindings.where("sensors", sensor), hint=f"declare `{sensor}` as a float channel (ChannelSpec(..., dtype=\"float64\")) and convert its values in the world")
    for actuator, spec in actuators.items():
        dtype = _dtype(spec)
        if dtype is None or dtype.kind != "f":
            diag.error(f"actuator `{actuator}` takes {getattr(spec, 'dtype', '?')} values but output ports give {arch_dtype.name} floats", bindings.where("actuators", actuator), hint=f"declare `{actuator}` as a float channel and convert (e.g. threshold) its values inside the world")
    diag.raise_if_errors()


def _read_only(array: np.ndarray) -> np.ndarray:
    view = array.view()
    view.flags.writeable = False
    return view


class AttachedWorld:
    """A world stepped with a simulator: ``before_step``/``after_step`` are the simulator's hooks.

    Any exception a world method raises mid-run becomes a ``WorldError`` naming the world, the method and
    the time; the events the world emitted up to then are recorded first (and a ``failure`` event, if the
    world did not emit one), so the run ends with ``error: ...`` and a readable recording.
    """

    def __init__(self, world: World, bindings: Bindings, sim: Any, seed: int, record_every: int = 1):
        self.world = world
        self.bindings = bindings
        self.recorder = None
        self.record_every = record_every
        self.dt_ms = sim.dt_ms
        if sim.stepper.batch != 1:
            raise ValueError("a world drives one instance; run it with --batch 1")
        self.events: list[Any] = []
        self.world_time_ms = 0.0
        self._outputs: Any = None  # (stepper, actuator -> its live output array)
        self._finite: dict[str, np.ndarray] = {}  # sensor -> the last value found finite
        self._shapes: dict[str, tuple[int, ...]] = {}  # sensor -> that value's (declared) shape
        world.reset(seed)

    def _call(self, method: str, *args: Any) -> Any:
        try:
            return getattr(self.world, method)(*args)
        except WorldError:
            raise
        except Exception as exc:  # a world's failure, not dfc's: end the run cleanly
            raise WorldError(f"the `{self.bindings.world}` world failed in {method}() at t = {self.world_time_ms / 1000:g} s: {type(exc).__name__}: {exc}") from exc

    def _record_events(self, events: list[Any]) -> None:
        self.events.extend(events)
        if self.recorder is not None and events:
            self.recorder.world_events(events)

    def _failed(self, failure: WorldError) -> None:
        """Record what the world emitted before failing, plus a ``failure`` event (the caller re-raises)."""
        try:
            events = list(self.world.drain_events())
        except Exception:  # noqa: BLE001 - the world is broken; keep what we have
            events = []
        if not any(e.kind == "failure" for e in events):
            events.append(WorldEvent(self.world_time_ms, "failure", detail=str(failure)))
        self._record_events(events)

    def before_step(self, sim: Any) -> None:
        try:
            observation = self._call("sense")
            stepper = sim.stepper
            set_input, finite, shapes = stepper.set_input, self._finite, self._shapes
            for sensor, port in self.bindings.sensors.items():
                try:
                    value = observation[sensor]
                except KeyError:
                    value = None
                # the same read-only array as last step was checked then (``_sensor_value``'s first test, inlined)
                if value is None or value is not finite.get(sensor) or value.flags.writeable or value.shape != shapes[sensor]:
                    value = self._sensor_value(observation, sensor, port, stepper.step_index + 1)
                set_input(port, value)
        except WorldError as exc:
            self._failed(exc)
            raise

    def _sensor_value(self, observation: Mapping[str, Any], sensor: str, port: str, step: int) -> np.ndarray:
        """The sensor's value, checked: declared shape, real numbers, all finite (a NaN or an infinity
        stops the run before the step it would enter, naming the sensor, the port and the time)."""
        if sensor not in observation:
            raise WorldError(f"the `{self.bindings.world}` world's sense() at t = {self.world_time_ms / 1000:g} s gave no value for sensor `{sensor}` (it gave: {', '.join(sorted(observation)) or 'nothing'})")
        value = np.asarray(observation[sensor])
        if value is self._finite.get(sensor) and not value.flags.writeable and value.shape == self._shapes[sensor]:
            return value  # the same read-only array as last step: checked then
        spec = self.world.sensors[sensor]
        if value.shape != tuple(spec.shape) or value.dtype.kind not in "biuf":
            raise WorldError(f"the `{self.bindings.world}` world's sensor `{sensor}` gave a {value.dtype.name} array of shape {list(value.shape)} at t = {self.world_time_ms / 1000:g} s; it declares shape {list(spec.shape)} of real numbers")
        bad = non_finite_at(value)
        if bad is not None:
            if self.recorder is not None:
                self.recorder.note_non_finite(step, self.world_time_ms, f"input port `{port}` (sensor `{sensor}`)")
            raise WorldError(f"the `{self.bindings.world}` world's sensor `{sensor}` gave {bad} for input port `{port}` at t = {self.world_time_ms / 1000:g} s (step {step}); the step was not taken")
        self._finite[sensor] = value
        self._shapes[sensor] = value.shape
        return value

    def after_step(self, sim: Any) -> None:
        if self._outputs is None or self._outputs[0] is not sim.stepper:
            # read-only views of the live output arrays, made once per stepper (World.actuate: valid until the next step)
            self._outputs = (sim.stepper, {actuator: _read_only(sim.stepper.read(port, "output")[0, ...]) for actuator, port in self.bindings.actuators.items()})
        commands = dict(self._outputs[1])
        try:
            self._call("actuate", commands)
            self._call("advance", self.dt_ms)
        except WorldError as exc:
            self._failed(exc)
            raise
        self.world_time_ms += self.dt_ms
        try:
            events = list(self._call("drain_events"))
            self._record_events(events)
            if self.recorder is not None and sim.step_index % self.record_every == 0:
                poses = dict(self._call("object_poses"))
                if poses:
                    self.recorder.object_poses(poses)
        except WorldError as exc:
            self._failed(exc)
            raise

    def status_text(self) -> str:
        counters = self.world.status().counters
        return "  ".join(f"{k.replace('_', ' ')} {v:g}" for k, v in counters.items() if k in ("goals_discovered", "actions", "exploitations"))

    def summary(self) -> str:
        counters = self.world.status().counters
        return ", ".join(f"{v:g} {k.replace('_', ' ')}" for k, v in counters.items())

    def close(self) -> None:
        self.world.close()


def default_bindings_path(architecture_file: str, world: str) -> Path:
    """``bindings/<world>.yaml`` next to the architecture; for ``pkg.mod:function`` or ``dir/mod.py:function``
    the module's last name (``mod``)."""
    name = world
    if ":" in world:
        module = world.rpartition(":")[0]
        name = Path(module).stem if module.endswith(".py") else module.rpartition(".")[2]
    return Path(architecture_file).resolve().parent / "bindings" / f"{name}.yaml"


def _option_value(text: Any) -> Any:
    """A command-line option value as YAML (``3000``, ``true``, ``{push_speed: 0.2}``); ``a,b`` is a list."""
    if not isinstance(text, str):
        return text
    if "," in text and not text.strip().startswith(("[", "{")):
        return [_option_value(part.strip()) for part in text.split(",") if part.strip()]
    value, _ = read_yaml(text, "<option>", Diagnostics())
    return value


def attach_world(sim: Any, world_name: str, options: Mapping[str, Any], bindings_path: Optional[Path], architecture: Any) -> AttachedWorld:
    """Build the world, check its bindings against the architecture, attach it to ``sim``."""
    path = Path(bindings_path) if bindings_path else default_bindings_path(architecture.file, world_name)
    if not path.exists():
        raise ValueError(f"no bindings for world `{world_name}`: {path} does not exist (give --bindings FILE)")
    bindings = load_bindings(path)
    if world_target(bindings.world, path.resolve().parent) != world_target(world_name):
        diag = Diagnostics()
        diag.error(f"this bindings file binds world `{bindings.world}`, but the run asks for world `{world_name}`", bindings.where("world"), hint=f"run with --world {bindings.world}, or give a bindings file for `{world_name}` (--bindings FILE)")
        raise DiagnosticError(diag)
    merged = {**bindings.options, **{k: _option_value(v) for k, v in options.items()}}
    try:
        world = make_world(world_name, merged)
    except TypeError as exc:  # the factory's keyword arguments
        raise ValueError(f"bad option for world `{world_name}`: {exc} (options come from `options:` in {path} and from --object/--world-option)") from None
    try:
        check_bindings(bindings, world, sim.stepper)
    except DiagnosticError:
        world.close()
        raise
    seed = int(sim.stepper.noise.seeds[0])
    try:
        return AttachedWorld(world, bindings, sim, seed, record_every=sim.every)
    except ValueError:
        world.close()
        raise
    except Exception as exc:  # e.g. the physics server cannot start: a setup error, no run
        world.close()
        raise ValueError(f"the `{world_name}` world could not start (reset failed): {type(exc).__name__}: {exc}") from exc


__all__ = ["AttachedWorld", "Bindings", "WorldError", "attach_world", "check_bindings", "load_bindings", "make_world", "world_target", "WORLDS"]
