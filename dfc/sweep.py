"""Parameter and seed sweeps: one spec file, many ``dfc run``s, locally or on Dask, resumable.

    sweep = load_sweep("experiments/smoke.yaml")          # DiagnosticError (file:line) for a bad spec
    result = run_sweep(sweep, Path("out/sweeps/smoke"), workers=2)
    result.failed, result.rows                              # also OUT/summary.csv, OUT/summary.json

A run is one point of the grid (the cartesian product of the ``grid`` axes, first axis slowest) with one
seed; its id is ``p<point>-seed<seed>`` (``p000-seed1``), and ``OUT/manifest.json`` maps ids to values.
Each run writes ``OUT/<id>/run.h5`` (the layout of ``dfc run --record``) and, last and atomically,
``OUT/<id>/done.json`` (or ``failed.json``). A run counts as complete when its ``done.json`` reads, was
written for the same settings and its ``run.h5`` has the size recorded there; everything else is run
(again). ``docs/sweep.md`` describes the spec, the outputs and the metrics.
"""

from __future__ import annotations

import csv
import datetime as _dt
import fnmatch
import itertools
import json
import math
import os
import re
import signal
import socket
import threading
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Annotated, Any, Callable, Iterator, Literal, Mapping, Optional, Sequence

from pydantic import Field, StringConstraints, ValidationError, field_validator, model_validator

from dfc.adapters.world import EVENT_KINDS
from dfc.lang.diagnostics import DiagnosticError, Diagnostics, Location, did_you_mean
from dfc.lang.errors import validation_diagnostics
from dfc.lang.overrides import COMMAND_LINE
from dfc.lang.schema import NAME_PATTERN, PATH_PATTERN, PositiveDuration, Strict
from dfc.lang.yamlsource import SourceMap, read_yaml_file
from dfc.runtime.job import Job
from dfc.units import format_duration, parse_duration_ms

PRESET_AXIS = "preset"
WORLD_AXIS = "world."
FILE_SUFFIXES = (".yaml", ".yml", ".json", ".csv", ".h5")
"""A world option whose text ends with one of these names a file, relative to the spec."""

# ----------------------------------------------------------------------------------------------
# The spec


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
    def _one_kind(self) -> "Metric":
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
        if self.event is not None and self.event not in EVENT_KINDS:
            hint = did_you_mean(self.event, EVENT_KINDS) or f"one of: {', '.join(EVENT_KINDS)}"
            raise ValueError(f"`{self.event}` is not a world event kind ({hint})")
        return self

    def columns(self, name: str) -> list[str]:
        return [f"{name}.{kind}" for kind in EVENT_KINDS] if self.world == "events" else [name]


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
    noise: Literal["numpy", "torch", "pool"] = "numpy"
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

    @property
    def name(self) -> str:
        return self.spec.name or self.file.stem

    @property
    def metrics(self) -> dict[str, Metric]:
        if self.spec.metrics is not None:
            return dict(self.spec.metrics)
        return dict(DEFAULT_WORLD_METRICS) if self.spec.world else {}

    def runs(self) -> list[Run]:
        points = list(itertools.product(*self.spec.grid.values())) or [()]
        width = max(3, len(str(len(points) - 1)))
        return [
            Run(f"p{i:0{width}d}-seed{seed}", i, dict(zip(self.spec.grid, values)), seed)
            for i, values in enumerate(points)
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
    try:
        spec = SweepSpec.model_validate(data)
    except ValidationError as exc:
        validation_diagnostics(exc, data, source, diag, SweepSpec)
        raise DiagnosticError(diag) from None
    base = file.parent
    architecture = _existing(base / spec.architecture, source.value(("architecture",)), diag, "the architecture")
    presets = [_preset(p, base, architecture, source.value(("presets", i)), diag) for i, p in enumerate(spec.presets)]
    axes = _check_grid(spec, base, architecture, source, diag)
    if len(set(spec.seeds)) != len(spec.seeds):
        diag.error("a seed is listed twice", source.value(("seeds",)), hint="each seed once")
    for key in ("objects", "options", "bindings"):
        if getattr(spec, key) and not spec.world:
            diag.error(f"`{key}` needs `world`", source.key((key,)), hint="add e.g. `world: panda`")
    for key in ("bindings", "inputs"):
        if getattr(spec, key):
            _existing(base / getattr(spec, key), source.value((key,)), diag, f"the {key} file")
    for key, value in spec.options.items():
        if _is_file(value):
            _existing(base / value, source.value(("options", key)), diag, f"the file of option `{key}`")
    if spec.world and _world_file(spec.world):
        _existing(base / _world_file(spec.world), source.value(("world",)), diag, "the world's file")
    diag.raise_if_errors()
    return Sweep(spec, file, source, architecture, presets, axes)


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


def _is_file(value: Any) -> bool:
    return isinstance(value, str) and value.endswith(FILE_SUFFIXES)


def _world_file(world: str) -> str:
    """The file of a ``file.py:function`` world, else ``""``."""
    module, sep, _ = world.rpartition(":")
    return module if sep and module.endswith(".py") else ""


def _world(world: Optional[str], base: Path) -> Optional[str]:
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
                if _is_file(v):
                    _existing(base / v, source.value(("grid", key, i)), diag, f"the file of option `{option}`")
        elif "." not in key and did_you_mean(key, [PRESET_AXIS]):
            diag.error(f"`{key}` is not a grid axis", where, hint=f"did you mean `{PRESET_AXIS}` (an axis of preset files)? a parameter of the architecture is written module.parameter")
        elif re.fullmatch(PATH_PATTERN, key):
            axes[key] = list(values)
        else:
            hint = did_you_mean(key, [PRESET_AXIS]) or "an axis is a parameter path (habituation.tau_build), `preset` or `world.<option>`"
            diag.error(f"`{key}` is not a grid axis", where, hint=hint)
    return axes


# ----------------------------------------------------------------------------------------------
# Tasks: what a worker needs for one run


@dataclass
class Task:
    """One run, ready for a worker: its job (absolute paths), its settings and where to write."""

    run: Run
    job: Job
    directory: Path
    settings: dict[str, Any]
    metrics: dict[str, dict[str, Any]]
    extra_probes: list[str]
    places: dict[str, str] = field(default_factory=dict)
    """Override text (as the loader reports it) -> its place in the spec."""
    probe_places: dict[str, str] = field(default_factory=dict)
    """Probe (of ``probes`` or of a metric) -> its place in the spec."""


def settings_of(sweep: Sweep, run: Run) -> dict[str, Any]:
    """What determines a run's result, as written in the spec (JSON): compared on resumption."""
    spec = sweep.spec
    data = {
        "architecture": spec.architecture, "presets": spec.presets, "parameters": spec.parameters, "values": dict(run.values),
        "seed": run.seed, "duration": format_duration(spec.duration), "dt": format_duration(spec.dt) if spec.dt is not None else None,
        "dtype": spec.dtype, "noise": spec.noise, "world": spec.world, "objects": spec.objects, "options": spec.options,
        "bindings": spec.bindings, "inputs": spec.inputs, "probes": spec.probes, "every": spec.every,
    }
    return json.loads(json.dumps(data, sort_keys=True))


def task_for(sweep: Sweep, run: Run, out: Path) -> Task:
    spec, base = sweep.spec, sweep.file.parent
    overrides, places, presets = [], {}, list(sweep.presets)
    options: dict[str, Any] = {k: str((base / v).resolve()) if _is_file(v) else v for k, v in spec.options.items()}
    if spec.objects:
        options["objects"] = list(spec.objects)

    def override(key: str, value: Any, where: str) -> None:
        text = f"{key}={json.dumps(value)}"
        overrides.append(text)
        places[f"{COMMAND_LINE}: -p {text}"] = where

    for key, value in spec.parameters.items():
        override(key, value, sweep.where("parameters", key))
    for key, value in run.values.items():
        index = spec.grid[key].index(value)
        if key == PRESET_AXIS:
            presets.extend(sweep.axes[key][index])
        elif key.startswith(WORLD_AXIS):
            option = sweep.axes[key][index]
            options[key[len(WORLD_AXIS):]] = str((base / option).resolve()) if _is_file(option) else option
        else:
            override(key, value, sweep.where("grid", key, index))
    directory = (out / run.id).resolve()
    job = Job(
        sweep.architecture, duration=format_duration(spec.duration), overrides=overrides, presets=presets,
        dt=format_duration(spec.dt) if spec.dt is not None else None, seed=run.seed, dtype=spec.dtype, noise=spec.noise,
        inputs=(base / spec.inputs).resolve() if spec.inputs else None, record=directory / "run.h5", probes=list(spec.probes or []),
        every=spec.every, world=_world(spec.world, base), world_options=options, bindings=(base / spec.bindings).resolve() if spec.bindings else None,
        command=f"dfc sweep {sweep.file} (run {run.id})",
    )
    metrics = {name: m.model_dump(exclude_none=True) for name, m in sweep.metrics.items()}
    probes = list(dict.fromkeys(m.probe for m in sweep.metrics.values() if m.probe is not None))
    probe_places = {m.probe: sweep.where("metrics", name, "probe") for name, m in sweep.metrics.items() if m.probe is not None}
    probe_places.update({probe: sweep.where("probes", i) for i, probe in enumerate(spec.probes or [])})
    return Task(run, job, directory, settings_of(sweep, run), metrics, probes, places, probe_places)


# ----------------------------------------------------------------------------------------------
# A worker: one run


def run_task(task: Task) -> dict[str, Any]:
    """Run one task (in any process); returns its record. Never raises for a failure of the run."""
    import time

    from dfc.runtime.job import default_probes, execute, prepare, start

    os.environ["OPENBLAS_NUM_THREADS"] = "1"
    directory = task.directory
    directory.mkdir(parents=True, exist_ok=True)
    for name in ("done.json", "failed.json", "run.h5"):
        (directory / name).unlink(missing_ok=True)
    record = _record(task)
    record["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    began = time.perf_counter()
    try:
        try:
            prepared = prepare(task.job, Diagnostics())
            _check_probes(task, prepared.network)
            probes = list(task.job.probes) or default_probes(prepared.network)
            job = replace(task.job, probes=list(dict.fromkeys(probes + task.extra_probes)))
            session = start(job, prepared)
        except DiagnosticError as exc:
            return _failed(task, record, _located(exc.diagnostics, task), began)
        except (KeyError, ValueError) as exc:
            return _failed(task, record, f"error: {exc.args[0] if exc.args else exc}", began)
        cpu = time.process_time()
        outcome = execute(session, prepared.total)
        record.update(steps=outcome.steps, simulated_seconds=outcome.steps * session.dt_ms / 1000.0, wall_seconds=outcome.wall_seconds, cpu_seconds=time.process_time() - cpu)
        if outcome.code in (130, 143):
            return {**record, "status": "interrupted", "message": outcome.message}
        if outcome.code:
            return _failed(task, record, outcome.message, began)
        if session.attached is not None:
            record["world"] = dict(session.attached.world.status().counters)
        record["metrics"] = compute_metrics(job.record, {k: Metric(**v) for k, v in task.metrics.items()})
        record["metric_specs"] = task.metrics
        record["files"] = {"run.h5": {"bytes": job.record.stat().st_size}}
        return _write(directory / "done.json", {**record, "status": "done", "finished": _now()})
    except Exception as exc:  # noqa: BLE001 - a bug must not stop the other runs
        return _failed(task, record, f"internal error: {type(exc).__name__}: {exc} (a bug in dfc; please report it)", began)


def _check_probes(task: Task, network: Any) -> None:
    """Every probe of the spec names an element of the architecture (DiagnosticError at its place)."""
    diag = Diagnostics()
    for probe, place in task.probe_places.items():
        element = probe.partition(":")[0]
        if element not in network.nodes:
            hint = did_you_mean(element, network.nodes) or "probes are element paths such as `habituation.visual_memory`"
            diag.error(f"probe `{probe}`: the architecture has no element `{element}`", Location(place), hint=hint)
    diag.raise_if_errors()


def _record(task: Task) -> dict[str, Any]:
    return {"run": task.run.id, "values": dict(task.run.values), "seed": task.run.seed, "settings": task.settings, "steps": 0, "wall_seconds": 0.0}


def _located(diagnostics: Diagnostics, task: Task) -> str:
    """Errors as ``file:line: error: ...``; an override's error points at its place in the spec, and an
    error found elsewhere (a module file) is followed by what this run sets and where."""
    errors = [d for d in diagnostics.sorted() if d.severity == "error"]
    lines = [replace(d, location=Location(task.places[d.location.file])).format() if d.location.file in task.places else d.format() for d in errors]
    if task.places and any(d.location.file not in task.places for d in errors):
        sets = [f"{text.removeprefix(f'{COMMAND_LINE}: -p ').replace('=', ' = ', 1)} ({place})" for text, place in task.places.items()]
        lines.append("    this run sets: " + "; ".join(sets))
    return "\n".join(lines)


def _failed(task: Task, record: dict[str, Any], message: str, began: float) -> dict[str, Any]:
    import time

    if not record["wall_seconds"]:
        record["wall_seconds"] = time.perf_counter() - began
    return _write(task.directory / "failed.json", {**record, "status": "failed", "message": message, "finished": _now()})


def _write(path: Path, data: Mapping[str, Any]) -> dict[str, Any]:
    """Write JSON atomically: a temporary file, then a rename."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=2, default=_json_default) + "\n")
    os.replace(tmp, path)
    return dict(data)


def _json_default(value: Any) -> Any:
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"cannot write {type(value).__name__} as JSON")


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


# ----------------------------------------------------------------------------------------------
# Metrics, from a recording


def compute_metrics(recording: Path, metrics: Mapping[str, Metric]) -> dict[str, Any]:
    """Each metric's value (``None`` where undefined, e.g. a threshold never crossed). Times in seconds."""
    import h5py
    import numpy as np

    out: dict[str, Any] = {}
    with h5py.File(recording, "r") as f:
        time_s = f["time"][:] / 1000.0
        events = f["world/events"][:] if "world/events" in f else np.zeros(0)
        rows = [(float(e["time_ms"]) / 1000.0, _text(e["kind"]), _text(e["object"]), _text(e["detail"])) for e in events]

        for name, m in metrics.items():
            if m.probe is not None:
                if m.probe not in f["probes"]:
                    raise KeyError(f"metric `{name}`: probe `{m.probe}` is not in the recording")
                data = f["probes"][m.probe][:]
                values = getattr(np, m.cells)(data.reshape(len(data), -1), axis=1) if data.ndim > 1 else data
                out[name] = _probe_value(values, time_s, m)
            else:
                out.update(_world_value(name, m, _selected(m, rows)))
    return out


def _selected(m: Metric, events: list[tuple[float, str, str, str]]) -> list[tuple[float, str, str, str]]:
    """The events a world metric looks at: of its ``object``, before its ``until`` (if any)."""
    end = math.inf
    if m.until == "first_exploitation":
        first = _first_exploitation(events)
        end = math.inf if first is None else first
    elif m.until is not None:
        end = parse_duration_ms(m.until) / 1000.0
    return [e for e in events if (m.object is None or e[2] == m.object) and e[0] < end]


def _first_exploitation(events: list[tuple[float, str, str, str]]) -> Optional[float]:
    return next((t for t, k, _, d in events if k == "action_start" and d.startswith("exploit")), None)


def _text(value: Any) -> str:
    return value.decode() if isinstance(value, bytes) else str(value)


def _world_value(name: str, m: Metric, events: list[tuple[float, str, str, str]]) -> dict[str, Any]:
    """A world metric from the (time s, kind, object, detail) of the run's events."""
    kinds = [e[1] for e in events]
    if m.event is not None:
        return {name: kinds.count(m.event)}
    if m.world == "events":
        return {f"{name}.{kind}": kinds.count(kind) for kind in EVENT_KINDS}
    if m.world in ("goals_discovered", "actions"):
        return {name: kinds.count("goal_discovered" if m.world == "goals_discovered" else "action_end")}
    if m.world == "first_discovery":
        return {name: next((t for t, k, _, _ in events if k == "goal_discovered"), None)}
    return {name: _first_exploitation(events)}


def _probe_value(values: Any, time_s: Any, m: Metric) -> Optional[float]:
    import numpy as np

    if len(values) == 0:
        return None
    threshold = m.above if m.above is not None else m.last_above
    if threshold is not None:
        hits = np.flatnonzero(values > threshold)
        return float(time_s[hits[0] if m.above is not None else hits[-1]]) if len(hits) else None
    value = float(values[-1] if m.stat == "final" else getattr(np, m.stat)(values))
    return value if math.isfinite(value) else None


# ----------------------------------------------------------------------------------------------
# State of an output directory

State = Literal["done", "todo", "failed", "stale"]


def run_state(directory: Path, settings: Mapping[str, Any]) -> tuple[State, Optional[dict[str, Any]]]:
    """``done`` (complete, same settings), ``stale`` (complete, other settings), ``failed`` (its last try
    failed) or ``todo`` (never run, interrupted or damaged); with the record found, if any."""
    record = _read_json(directory / "done.json")
    if record is not None and record.get("status") == "done":
        if record.get("settings") != settings:
            return "stale", record
        h5 = directory / "run.h5"
        expected = record.get("files", {}).get("run.h5", {}).get("bytes")
        if h5.is_file() and h5.stat().st_size == expected:
            return "done", record
        return "todo", None
    failed = _read_json(directory / "failed.json")
    return ("failed", failed) if failed is not None and failed.get("settings") == settings else ("todo", None)


def _read_json(path: Path) -> Optional[dict[str, Any]]:
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


# ----------------------------------------------------------------------------------------------
# Running a sweep


@dataclass
class SweepResult:
    """What a sweep did: every run's row (as in the summary) and the counts."""

    rows: list[dict[str, Any]]
    ran: int = 0
    skipped: int = 0
    interrupted: bool = False

    @property
    def failed(self) -> list[dict[str, Any]]:
        return [r for r in self.rows if r["status"] == "failed"]


class StaleRuns(ValueError):
    """The output directory holds completed runs recorded with other settings."""


def plan(sweep: Sweep, out: Path, force: bool = False, only: Sequence[str] = ()) -> list[tuple[Run, State]]:
    """Every run with its state; ``only`` (glob patterns of run ids) restricts what will be run."""
    out_runs = []
    for run in sweep.runs():
        state, _ = run_state(out / run.id, settings_of(sweep, run))
        if force and state != "todo":
            state = "todo"
        out_runs.append((run, state))
    if only:
        out_runs = [(r, s) for r, s in out_runs if any(fnmatch.fnmatchcase(r.id, p) for p in only)]
    return out_runs


Report = Callable[[dict[str, Any]], None]


def run_sweep(
    sweep: Sweep,
    out: Path,
    workers: int = 1,
    dask: Optional[str] = None,
    force: bool = False,
    only: Sequence[str] = (),
    report: Optional[Report] = None,
    started: Optional[Callable[[int, int], None]] = None,
) -> SweepResult:
    """Run every run not complete yet; write the manifest and the summary. ``dask``: ``"local"`` (a
    ``LocalCluster`` of ``workers`` processes) or a scheduler address; else ``workers`` processes (1: in
    this process). ``report`` gets each finished run's record; ``started(to_run, skipped)`` is called first.
    Raises ``StaleRuns`` (before running anything) if completed runs were recorded with other settings."""
    planned = plan(sweep, out, force, only)
    stale = [run.id for run, state in planned if state == "stale"]
    if stale:
        listed = ", ".join(stale[:5]) + (f" and {len(stale) - 5} more" if len(stale) > 5 else "")
        raise StaleRuns(f"{out} holds run(s) {listed} recorded with other settings than {sweep.file} now gives; use --force to redo them, or another --out")
    out.mkdir(parents=True, exist_ok=True)
    write_manifest(sweep, out)
    tasks = [task_for(sweep, run, out) for run, state in planned if state != "done"]
    skipped = len(planned) - len(tasks)
    if started is not None:
        started(len(tasks), skipped)
    os.environ["OPENBLAS_NUM_THREADS"] = "1"  # inherited by worker processes before they import numpy
    interrupted = False
    workers = max(1, min(workers, len(tasks)))
    try:
        with _sigterm_interrupts():
            if not tasks:
                pass
            elif dask:
                interrupted = _on_dask(tasks, dask, workers, report)
            elif workers == 1:
                for task in tasks:
                    record = run_task(task)
                    if report is not None:
                        report(record)
                    if record["status"] == "interrupted":
                        interrupted = True
                        break
            else:
                interrupted = _on_processes(tasks, workers, report)
    except KeyboardInterrupt:
        interrupted = True
    rows = write_summary(sweep, out)
    return SweepResult(rows, ran=len(tasks), skipped=skipped, interrupted=interrupted)


@contextmanager
def _sigterm_interrupts() -> Iterator[None]:
    """SIGTERM stops a sweep as Ctrl-C does (the summary is written), in the main thread."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def interrupt(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _lost(task: Task, exc: BaseException) -> dict[str, Any]:
    """The record of a run whose worker died (the run itself could not say why)."""
    record = _record(task)
    task.directory.mkdir(parents=True, exist_ok=True)
    return _write(task.directory / "failed.json", {**record, "status": "failed", "message": f"the worker running it died: {type(exc).__name__}: {exc}", "finished": _now()})


def _outcome(future: Any, task: Task, report: Optional[Report]) -> bool:
    """Report a finished future's run (a future that raised: its worker died, a failed run); True if the
    run was interrupted (its worker got SIGINT/SIGTERM)."""
    try:
        record = future.result()
    except Exception as exc:  # noqa: BLE001 - e.g. BrokenProcessPool, KilledWorker
        record = _lost(task, exc)
    if report is not None:
        report(record)
    return record["status"] == "interrupted"


def _on_processes(tasks: list[Task], workers: int, report: Optional[Report]) -> bool:
    """A pool of ``workers`` spawned processes, given one run each at a time: once a run is interrupted
    (Ctrl-C reaches the workers too) no other starts; a pool broken by a dying worker is replaced.
    True if a run was interrupted."""
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    def new_pool() -> ProcessPoolExecutor:
        return ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"))

    def submit(task: Task) -> None:
        nonlocal pool
        try:
            running[pool.submit(run_task, task)] = task
        except BrokenProcessPool:  # its runs in progress are reported failed; the others go on
            pool.shutdown(wait=False)
            pool = new_pool()
            running[pool.submit(run_task, task)] = task

    pool, running, queue, interrupted = new_pool(), {}, iter(tasks), False
    try:
        for task in itertools.islice(queue, workers):
            submit(task)
        while running:
            finished, _ = wait(running, return_when=FIRST_COMPLETED)
            for future in finished:
                interrupted |= _outcome(future, running.pop(future), report)
                task = None if interrupted else next(queue, None)
                if task is not None:
                    submit(task)
        return interrupted
    except KeyboardInterrupt:  # a terminal's Ctrl-C reaches the workers too; `kill -INT` only this process
        for process in list(getattr(pool, "_processes", {}).values()):
            if process.is_alive():
                os.kill(process.pid, signal.SIGINT)  # each run in progress stops after its step, unrecorded as done
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _on_dask(tasks: list[Task], address: str, workers: int, report: Optional[Report]) -> bool:
    from dask.distributed import Client, LocalCluster, as_completed

    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None) if address == "local" else None
    client = Client(cluster if cluster is not None else address)
    try:
        futures = {client.submit(run_task, task, pure=False): task for task in tasks}
        return any([_outcome(future, futures[future], report) for future in as_completed(futures)])
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


# ----------------------------------------------------------------------------------------------
# Manifest and summary


def write_manifest(sweep: Sweep, out: Path) -> None:
    runs = {run.id: {"point": run.point, "values": dict(run.values), "seed": run.seed} for run in sweep.runs()}
    _write(out / "manifest.json", {"name": sweep.name, "spec": str(sweep.file), "axes": list(sweep.spec.grid), "seeds": sweep.spec.seeds, "runs": runs})


def summary_columns(sweep: Sweep) -> list[str]:
    metrics = [c for name, m in sweep.metrics.items() for c in m.columns(name)]
    return ["run", "status", *sweep.spec.grid, "seed", "steps", "wall_s", *metrics, "message"]


def summary_rows(sweep: Sweep, out: Path) -> list[dict[str, Any]]:
    """One row per run of the spec, from what ``out`` holds now (``pending``: not run, or interrupted)."""
    metrics = {name: m.model_dump(exclude_none=True) for name, m in sweep.metrics.items()}
    rows = []
    for run in sweep.runs():
        state, record = run_state(out / run.id, settings_of(sweep, run))
        row: dict[str, Any] = {"run": run.id, "status": state if state in ("done", "failed") else "pending", **run.values, "seed": run.seed}
        if record is not None and state in ("done", "failed"):
            row.update(steps=record.get("steps", 0), wall_s=round(float(record.get("wall_seconds", 0.0)), 3))
            values = record.get("metrics", {})
            row["message"] = record.get("message", "")
            if state == "done" and record.get("metric_specs") != metrics:  # metrics changed since: recompute, the run stays
                try:
                    values = compute_metrics(out / run.id / "run.h5", sweep.metrics)
                except (KeyError, OSError) as exc:
                    values, row["message"] = {}, f"metrics: {exc.args[0] if exc.args else exc}"
            row.update(values)
        rows.append(row)
    return rows


def write_summary(sweep: Sweep, out: Path) -> list[dict[str, Any]]:
    """``OUT/summary.csv`` and ``OUT/summary.json``: one row per run."""
    columns = summary_columns(sweep)
    rows = summary_rows(sweep, out)
    table = [{c: row.get(c) for c in columns} for row in rows]
    _write(out / "summary.json", {"name": sweep.name, "spec": str(sweep.file), "columns": columns, "rows": table})
    tmp = out / "summary.csv.tmp"
    with tmp.open("w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(columns)
        writer.writerows([[_cell(row.get(c)) for c in columns] for row in table])
    os.replace(tmp, out / "summary.csv")
    return table


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, dict)):
        return json.dumps(value)
    return str(value)


__all__ = [
    "Metric", "Run", "StaleRuns", "Sweep", "SweepResult", "SweepSpec", "Task", "compute_metrics", "load_sweep",
    "plan", "run_state", "run_sweep", "run_task", "settings_of", "summary_rows", "task_for", "write_summary",
]
