"""A sweep spec: its schema (pydantic), its checks with file:line diagnostics, its runs and their settings."""

from __future__ import annotations

import itertools
import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal, Mapping, Optional, Sequence

from pydantic import Field, StringConstraints, ValidationError, ValidationInfo, field_validator, model_validator

from dfc.compiler.sigmoid import sigmoid_form
from dfc.lang.diagnostics import DiagnosticError, Diagnostics, Location, did_you_mean
from dfc.lang.errors import validation_diagnostics
from dfc.lang.schema import NAME_PATTERN, PATH_PATTERN, PositiveDuration, Strict
from dfc.lang.yamlsource import SourceMap, read_yaml_file
from dfc.runtime.events import GENERIC_EVENTS
from dfc.semantics import philox
from dfc.units import format_duration, parse_duration_ms

RESERVED_COLUMNS = ("run", "status", "seed", "steps", "wall_s", "message")
"""Summary columns dfc writes for every run: no metric may take these names."""
PRESET_AXIS = "preset"
WORLD_AXIS = "world."
FILE_SUFFIXES = (".yaml", ".yml", ".json", ".csv", ".h5")
"""A world option whose text ends with one of these names a file, relative to the spec."""


class Metric(Strict):
    """One number per run, computed from its recording. Exactly one of ``probe``, ``world``, ``event``."""

    probe: Optional[str] = Field(None, description="a recorded probe, element[:output]")
    stat: Optional[Literal["final", "mean", "max", "min"]] = Field(None, description="over the recorded steps")
    above: Optional[float] = Field(None, description="time (s) of the first recorded step where the probe exceeds this")
    last_above: Optional[float] = Field(None, description="time (s) of the last recorded step where the probe exceeds this")
    cells: Literal["max", "mean", "min", "sum"] = Field("max", description="how a field probe's cells make one value per step")
    world: Optional[Literal["goals_discovered", "first_discovery", "first_exploitation", "actions", "events"]] = None
    event: Optional[str] = Field(None, description="the number of world events of this kind")
    object: Optional[str] = Field(None, description="count only the world events of this object (e.g. cube)")
    until: Optional[str] = Field(None, description="count only the world events before this time, or before `first_exploitation`")

    @field_validator("until")
    @classmethod
    def _until(cls, value: Optional[str]) -> Optional[str]:
        if value is not None and value != "first_exploitation":
            try:
                parse_duration_ms(value)
            except ValueError:
                raise ValueError(f"must be a duration such as `300 s`, or `first_exploitation`, not {value!r}") from None
        return value

    @model_validator(mode="after")
    def _one_kind(self, info: ValidationInfo) -> "Metric":
        given = [k for k in ("probe", "world", "event") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError("a metric has exactly one of `probe`, `world` or `event`, e.g. `{probe: u, stat: max}` or `{world: goals_discovered}`")
        of_probe = [k for k in ("stat", "above", "last_above") if getattr(self, k) is not None]
        if self.probe is not None and len(of_probe) != 1:
            raise ValueError("a probe metric has one of `stat: final|mean|max|min`, `above: <threshold>` or `last_above: <threshold>`")
        if self.probe is None and of_probe:
            raise ValueError(f"`{of_probe[0]}` goes with `probe`")
        if self.probe is not None and (self.object is not None or self.until is not None):
            raise ValueError("`object` and `until` go with `world` and `event` metrics")
        kinds = (info.context or {}).get("event_kinds")  # the spec's world's (load_sweep gives them)
        if self.event is not None and kinds is not None and self.event not in kinds:
            hint = did_you_mean(self.event, kinds) or f"one of: {', '.join(kinds)}"
            raise ValueError(f"`{self.event}` is not a world event kind ({hint})")
        return self

    def columns(self, name: str, kinds: Sequence[str]) -> list[str]:
        """The summary's columns of this metric: one per event kind of the world (``kinds``) for ``world: events``."""
        return [f"{name}.{kind}" for kind in kinds] if self.world == "events" else [name]


MetricName = Annotated[str, StringConstraints(pattern=NAME_PATTERN)]
DEFAULT_WORLD_METRICS = {
    "goals_discovered": Metric(world="goals_discovered"),
    "first_exploitation_s": Metric(world="first_exploitation"),
    "actions": Metric(world="actions"),
    "events": Metric(world="events"),
}
"""The metrics of a world sweep that gives none."""


class SweepSpec(Strict):
    """A sweep spec file. Paths are relative to the spec file."""

    name: Optional[str] = Field(None, description="the sweep's name (default: the file's stem)")
    description: str = ""
    architecture: str = Field(description="the architecture file")
    presets: list[str] = Field(default_factory=list, description="preset files (or names in the architecture's presets/) for every run")
    parameters: dict[str, Any] = Field(default_factory=dict, description="overrides for every run, as `-p`")
    grid: dict[str, list[Any]] = Field(default_factory=dict, description="axis -> values; one run per combination and seed")
    seeds: list[Annotated[int, Field(ge=0)]] = Field([1], description="a list, or {from: 1, count: 10}")
    duration: PositiveDuration
    dt: Optional[PositiveDuration] = None
    dtype: Optional[Literal["float64", "float32"]] = None
    noise: Literal["philox", "numpy", "torch", "pool"] = "philox"
    world: Optional[str] = Field(None, description="drive each run with a world, e.g. panda or replay")
    objects: Optional[list[str]] = Field(None, description="panda world: the objects, e.g. [cube, cylinder, ball]")
    options: dict[str, Any] = Field(default_factory=dict, description="world options, as --world-option")
    bindings: Optional[str] = None
    inputs: Optional[str] = Field(None, description="an input schedule (YAML or CSV)")
    probes: Optional[list[str]] = Field(None, description="default: those of `dfc run --record`")
    every: int = Field(1, ge=1, description="record every N steps")
    metrics: Optional[dict[MetricName, Metric]] = None

    @field_validator("seeds", mode="before")
    @classmethod
    def _seeds(cls, value: Any) -> Any:
        if isinstance(value, dict):
            if set(value) != {"from", "count"} or not all(isinstance(value[k], int) and not isinstance(value[k], bool) for k in value):
                raise ValueError("a seed range is `{from: 1, count: 10}` (two integers)")
            if value["count"] < 1:
                raise ValueError("a seed range needs `count` of 1 or more")
            return list(range(value["from"], value["from"] + value["count"]))
        if not isinstance(value, list) or not value:
            raise ValueError("must be a list of integers, e.g. [1, 2, 3], or a range such as {from: 1, count: 10}")
        return value

    @field_validator("objects", mode="before")
    @classmethod
    def _objects(cls, value: Any) -> Any:
        return split_objects(value)


def split_objects(value: Any) -> Any:
    """``"cube, ball"`` -> ``["cube", "ball"]``, as ``dfc run --object``."""
    return [name.strip() for name in value.split(",") if name.strip()] if isinstance(value, str) else value


@dataclass(frozen=True)
class Run:
    """One run: a point of the grid (its values, by axis) and a seed."""

    id: str
    point: int
    values: Mapping[str, Any]
    seed: int
    positions: Mapping[str, int] = field(default_factory=dict)
    """Axis -> the index of this run's value in the spec's list (values such as 1 and true compare equal)."""


@dataclass
class Sweep:
    """A validated spec with its file's positions (for messages) and its files resolved."""

    spec: SweepSpec
    file: Path
    source: SourceMap
    architecture: Path
    presets: list[Path]
    axes: dict[str, list[Any]]
    """Grid axes, preset values resolved to lists of files."""
    event_kinds: tuple[str, ...] = ()
    """The event kinds of the spec's world (its ``EventSchema``, the adapter's ``failure`` included)."""

    @property
    def name(self) -> str:
        return self.spec.name or self.file.stem

    @property
    def metrics(self) -> dict[str, Metric]:
        if self.spec.metrics is not None:
            return dict(self.spec.metrics)
        return dict(DEFAULT_WORLD_METRICS) if self.spec.world else {}

    def runs(self) -> list[Run]:
        axes = list(self.spec.grid)
        points = list(itertools.product(*(range(len(v)) for v in self.spec.grid.values()))) or [()]
        return [  # three digits at least, never more for a given point: a grid that grows keeps its ids
            Run(f"p{i:03d}-seed{seed}", i, {a: self.spec.grid[a][k] for a, k in zip(axes, index)}, seed, dict(zip(axes, index)))
            for i, index in enumerate(points)
            for seed in self.spec.seeds
        ]

    def where(self, *path: Any) -> str:
        return str(self.source.value(path))


def load_sweep(path: str | Path) -> Sweep:
    """Read and check a sweep spec; every problem is a diagnostic with file:line (``DiagnosticError``)."""
    file = Path(path)
    diag = Diagnostics()
    data, source = read_yaml_file(file, diag)
    diag.raise_if_errors()
    if not isinstance(data, dict):
        diag.error("a sweep spec is a mapping with at least `architecture` and `duration`", source.value(()), hint="see docs/sweep.md")
        raise DiagnosticError(diag)
    base = file.parent
    kinds = _event_kinds(data.get("world"), base)
    try:
        spec = SweepSpec.model_validate(data, context={"event_kinds": kinds})
    except ValidationError as exc:
        validation_diagnostics(exc, data, source, diag, SweepSpec)
        raise DiagnosticError(diag) from None
    architecture = _existing(base / spec.architecture, source.value(("architecture",)), diag, "the architecture")
    presets = [_preset(p, base, architecture, source.value(("presets", i)), diag) for i, p in enumerate(spec.presets)]
    axes = _check_grid(spec, base, architecture, source, diag)
    for name in spec.metrics or {}:
        if name in RESERVED_COLUMNS or name in spec.grid:
            diag.error(f"metric `{name}` has the name of a summary column ({'a grid axis' if name in spec.grid else 'one dfc writes'})",
                       source.key(("metrics", name)), hint="give the metric another name, e.g. `" + name + "_value`")
    if len(set(spec.seeds)) != len(spec.seeds):
        diag.error("a seed is listed twice", source.value(("seeds",)), hint="each seed once")
    for key in ("objects", "options", "bindings"):
        if getattr(spec, key) and not spec.world:
            diag.error(f"`{key}` needs `world`", source.key((key,)), hint="add e.g. `world: panda`")
    for key in ("bindings", "inputs"):
        if getattr(spec, key):
            _existing(base / getattr(spec, key), source.value((key,)), diag, f"the {key} file")
    for key, value in spec.options.items():
        if is_file_option(value):
            _existing(base / value, source.value(("options", key)), diag, f"the file of option `{key}`")
    if spec.world and _world_file(spec.world):
        _existing(base / _world_file(spec.world), source.value(("world",)), diag, "the world's file")
    diag.raise_if_errors()
    return Sweep(spec, file, source, architecture, presets, axes, kinds or ())


def _event_kinds(world: Any, base: Path) -> Optional[tuple[str, ...]]:
    """The kinds of event a spec's world reports (its module's schema, read without building the world; the
    adapter's ``failure`` alone without a world); None when the world cannot be loaded (a run says why)."""
    from dfc.adapters.binding import world_event_schema

    if not world:
        return GENERIC_EVENTS.all_kinds
    try:
        return world_event_schema(str(world), base).all_kinds
    except ValueError:
        return None


def _existing(path: Path, where: Location, diag: Diagnostics, what: str) -> Path:
    if not path.is_file():
        diag.error(f"{what} {os.path.normpath(path)} does not exist", where, hint="paths in a sweep spec are relative to the spec file")
    return path.resolve()


def _preset(value: Any, base: Path, architecture: Path, where: Location, diag: Diagnostics) -> Path:
    """A preset file relative to the spec, or a bare name found in the architecture's ``presets/``."""
    if not isinstance(value, str):
        diag.error(f"a preset is a file name, not {value!r}", where)
        return base
    if "/" in value or value.endswith((".yaml", ".yml")):
        return _existing(base / value, where, diag, "the preset")
    path = architecture.parent / "presets" / f"{value}.yaml"
    if not path.is_file():
        known = sorted(p.stem for p in path.parent.glob("*.yaml"))
        hint = did_you_mean(value, known) or (f"presets of the architecture: {', '.join(known)}" if known else "a bare name is a file of the architecture's presets/; otherwise give a path relative to the spec")
        diag.error(f"the architecture has no preset `{value}` ({path} does not exist)", where, hint=hint)
    return path.resolve()


def is_file_option(value: Any) -> bool:
    """A world option or grid value naming a file (relative to the spec)."""
    return isinstance(value, str) and value.endswith(FILE_SUFFIXES)


def _world_file(world: str) -> str:
    """The file of a ``file.py:function`` world, else ``""``."""
    module, sep, _ = world.rpartition(":")
    return module if sep and module.endswith(".py") else ""


def resolve_world(world: Optional[str], base: Path) -> Optional[str]:
    """A ``file.py:function`` world with its file resolved against the spec's directory."""
    if world and _world_file(world):
        return f"{(base / _world_file(world)).resolve()}:{world.rpartition(':')[2]}"
    return world


def _check_grid(spec: SweepSpec, base: Path, architecture: Path, source: SourceMap, diag: Diagnostics) -> dict[str, list[Any]]:
    axes: dict[str, list[Any]] = {}
    for key, values in spec.grid.items():
        where = source.key(("grid", key))
        if not values:
            diag.error(f"grid axis `{key}` has no values", where, hint="list at least one value, e.g. `[2 s, 4 s]`")
        if len({json.dumps(v, sort_keys=True) for v in values}) != len(values):
            diag.error(f"grid axis `{key}` lists a value twice", source.value(("grid", key)), hint="each value once: the runs would be the same")
        if key == PRESET_AXIS:
            axes[key] = [[_preset(p, base, architecture, source.value(("grid", key, i)), diag) for p in (v if isinstance(v, list) else [v])] for i, v in enumerate(values)]
        elif key.startswith(WORLD_AXIS):
            option = key[len(WORLD_AXIS):]
            if not spec.world:
                diag.error(f"grid axis `{key}` needs `world`", where, hint="add e.g. `world: panda`")
            if not re.fullmatch(NAME_PATTERN, option):
                diag.error(f"`{key}` does not name a world option", where, hint="write `world.<option>`, e.g. `world.objects`")
            axes[key] = [split_objects(v) if option == "objects" else v for v in values]
            for i, v in enumerate(values):
                if is_file_option(v):
                    _existing(base / v, source.value(("grid", key, i)), diag, f"the file of option `{option}`")
        elif "." not in key and did_you_mean(key, [PRESET_AXIS]):
            diag.error(f"`{key}` is not a grid axis", where, hint=f"did you mean `{PRESET_AXIS}` (an axis of preset files)? a parameter of the architecture is written module.parameter")
        elif re.fullmatch(PATH_PATTERN, key):
            axes[key] = list(values)
        else:
            hint = did_you_mean(key, [PRESET_AXIS]) or "an axis is a parameter path (habituation.tau_build), `preset` or `world.<option>`"
            diag.error(f"`{key}` is not a grid axis", where, hint=hint)
    return axes



def settings_of(sweep: Sweep, run: Run) -> dict[str, Any]:
    """What determines a run's result, as written in the spec (JSON): compared on resumption."""
    spec = sweep.spec
    data = {
        "architecture": spec.architecture, "presets": spec.presets, "parameters": spec.parameters, "values": dict(run.values),
        "seed": run.seed, "duration": format_duration(spec.duration), "dt": format_duration(spec.dt) if spec.dt is not None else None,
        "dtype": spec.dtype, "noise": spec.noise, "world": spec.world, "objects": spec.objects, "options": spec.options,
        "bindings": spec.bindings, "inputs": spec.inputs, "probes": spec.probes, "every": spec.every,
        "sigmoid_form": sigmoid_form(None),  # the logistic's rounding ($DFC_SIGMOID; runs recorded without it: tanh)
    }
    if spec.noise == "philox":  # the normals' transform (philox runs recorded without it: version 1)
        data["philox_version"] = philox.VERSION
    return json.loads(json.dumps(data, sort_keys=True))
