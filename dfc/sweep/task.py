"""Tasks: what a worker needs for one run (absolute paths, settings, metrics), and the worker itself."""

from __future__ import annotations

import json
import os
import socket
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from dfc.lang.diagnostics import DiagnosticError, Diagnostics, Location, did_you_mean
from dfc.lang.overrides import COMMAND_LINE
from dfc.runtime.files import FileError, OutputLock, os_reason
from dfc.app.job import Job
from dfc.sweep.metrics import compute_metrics
from dfc.sweep.outputs import now, recording_record, write_json
from dfc.sweep.spec import PRESET_AXIS, WORLD_AXIS, Metric, Run, Sweep, is_file_option, resolve_world, settings_of
from dfc.units import format_duration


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


def task_for(sweep: Sweep, run: Run, out: Path) -> Task:
    spec, base = sweep.spec, sweep.file.parent
    overrides, places, presets = [], {}, list(sweep.presets)
    options: dict[str, Any] = {k: str((base / v).resolve()) if is_file_option(v) else v for k, v in spec.options.items()}
    if spec.objects:
        options["objects"] = list(spec.objects)

    def override(key: str, value: Any, where: str) -> None:
        text = f"{key}={json.dumps(value)}"
        overrides.append(text)
        places[f"{COMMAND_LINE}: -p {text}"] = where

    for key, value in spec.parameters.items():
        override(key, value, sweep.where("parameters", key))
    for key, value in run.values.items():
        index = run.positions[key]
        if key == PRESET_AXIS:
            presets.extend(sweep.axes[key][index])
        elif key.startswith(WORLD_AXIS):
            option = sweep.axes[key][index]
            options[key[len(WORLD_AXIS):]] = str((base / option).resolve()) if is_file_option(option) else option
        else:
            override(key, value, sweep.where("grid", key, index))
    directory = (out / run.id).resolve()
    job = Job(
        sweep.architecture, duration=format_duration(spec.duration), overrides=overrides, presets=presets,
        dt=format_duration(spec.dt) if spec.dt is not None else None, seed=run.seed, dtype=spec.dtype, noise=spec.noise,
        inputs=(base / spec.inputs).resolve() if spec.inputs else None, record=directory / "run.h5", probes=list(spec.probes or []),
        every=spec.every, world=resolve_world(spec.world, base), world_options=options, bindings=(base / spec.bindings).resolve() if spec.bindings else None,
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

    from dfc.app.job import default_probes, execute, prepare, start

    os.environ["OPENBLAS_NUM_THREADS"] = "1"
    directory = task.directory
    record = base_record(task)
    record["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    began = time.perf_counter()
    try:
        directory.mkdir(parents=True, exist_ok=True)
        OutputLock(directory / "run.h5", "run").release()  # another sweep running this run keeps its files
        for name in ("done.json", "failed.json", "run.h5"):
            (directory / name).unlink(missing_ok=True)
    except FileError as exc:
        return {**record, "status": "failed", "message": str(exc), "finished": now()}
    except OSError as exc:
        return _failed(task, record, f"{directory}: error: cannot prepare the run's directory: {os_reason(exc)}", began)
    try:
        try:
            prepared = prepare(task.job, Diagnostics())
            _check_probes(task, prepared)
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
        record["files"] = {"run.h5": recording_record(job.record)}
        done = {**record, "status": "done", "finished": now()}
    except Exception as exc:  # noqa: BLE001 - a bug must not stop the other runs
        return _failed(task, record, f"internal error: {type(exc).__name__}: {exc} (a bug in dfc; please report it)", began)
    try:
        return write_json(directory / "done.json", done)
    except OSError as exc:
        return _failed(task, record, f"{directory / 'done.json'}: error: cannot write it: {os_reason(exc)}", began)


def _check_probes(task: Task, prepared: Any) -> None:
    """Every probe of the spec names an element of the architecture and one of its outputs
    (DiagnosticError at the probe's place in the spec)."""
    diag = Diagnostics()
    for probe, place in task.probe_places.items():
        element, _, output = probe.partition(":")
        if element not in prepared.network.nodes:
            hint = did_you_mean(element, prepared.network.nodes) or "probes are element paths such as `habituation.visual_memory`"
            diag.error(f"probe `{probe}`: the architecture has no element `{element}`", Location(place), hint=hint)
            continue
        try:
            prepared.stepper.read(element, output or None)
        except KeyError as exc:
            diag.error(f"probe `{probe}`: {exc.args[0] if exc.args else exc}", Location(place), hint="write `element` or `element:output`")
    diag.raise_if_errors()


def base_record(task: Task) -> dict[str, Any]:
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
    return write_failed(task, {**record, "status": "failed", "message": message, "finished": now()})


def write_failed(task: Task, failed: dict[str, Any]) -> dict[str, Any]:
    """Write a failed run's ``failed.json``; if that fails too (the disk that filled up), the record comes
    back with why, so that the sweep still reports the run."""
    try:
        task.directory.mkdir(parents=True, exist_ok=True)
        return write_json(task.directory / "failed.json", failed)
    except OSError as exc:
        return {**failed, "message": f"{failed['message']}\n{task.directory / 'failed.json'}: error: cannot write it: {os_reason(exc)}"}
