"""One run of an architecture, the way ``dfc run`` does it and ``dfc sweep`` repeats it.

    job = Job(Path("examples/detection.yaml"), duration="2 s", seed=1, record=Path("run.h5"))
    prepared = prepare(job, Diagnostics())        # load, build the network, compile, read the schedule
    session = start(job, prepared)                # simulator, world, recorder
    outcome = execute(session, prepared.total)    # step; close the world and the recording

``prepare`` raises ``DiagnosticError`` for a bad architecture, preset, override or schedule; ``start``
raises ``DiagnosticError``, ``KeyError`` or ``ValueError`` for a bad probe, world, bindings or checkpoint.
``execute`` never raises for a failure of the run itself: its ``Outcome`` carries the exit code and the
message, and the recording keeps every step up to the failure.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Optional, Protocol, Sequence

from dfc.lang.diagnostics import Diagnostics
from dfc.semantics import philox


def default_probes(network: Any) -> list[str]:
    """Without --probe: every 0-D and 1-D dynamic element and every top-level port (2-D fields are big);
    when that is nothing (an architecture of 2-D fields only), every dynamic element and port of any
    dimension, so that a recording is never empty."""
    from dfc.lang.kinds import KINDS
    wanted = [
        node for node in network.nodes.values()
        if node.element is not None
        and ("activation" in KINDS[node.kind].state or (node.kind in ("input_port", "output_port") and not node.element.module))
    ]
    small = [node.id for node in wanted if len(node.shape) <= 1]
    return small or [node.id for node in wanted]


@dataclass
class Job:
    """What defines one run: the options of ``dfc run``. Exactly one of ``duration`` and ``steps``."""

    file: Path
    duration: Optional[str] = None
    steps: Optional[int] = None
    overrides: Sequence[str] = ()
    presets: Sequence[str | Path] = ()
    dt: Optional[str] = None
    seed: Optional[int] = None
    dtype: Optional[str] = None
    batch: int = 1
    noise: str = "philox"
    reference: bool = False
    inputs: Optional[Path] = None
    record: Optional[Path] = None
    probes: Sequence[str] = ()
    """Probes to record; empty: ``default_probes`` when recording."""
    every: int = 1
    world: Optional[str] = None
    world_options: Mapping[str, Any] = field(default_factory=dict)
    bindings: Optional[Path] = None
    load_state: Optional[Path] = None
    save_state: Optional[Path] = None
    command: str = ""
    """The command line stored in the recording's attributes."""


@dataclass
class Prepared:
    """A loaded and compiled architecture, ready to be stepped ``total`` times."""

    architecture: Any
    network: Any
    stepper: Any
    schedule: Any
    total: int


@dataclass
class Session:
    """A simulator with its world and recorder attached."""

    sim: Any
    attached: Any
    recorder: Any
    probes: list[str]
    dt_ms: float
    save_state: Optional[Path] = None
    file: Optional[str] = None
    """The architecture file: a non-finite value is that file's error."""


@dataclass
class Outcome:
    """How a run ended: ``code`` 0 (done), 1 (failed), 130/143 (SIGINT/SIGTERM); ``message`` says why."""

    code: int
    message: str
    steps: int
    """Steps stepped by this process (a run resumed from a checkpoint started at ``step_index - steps``)."""
    wall_seconds: float
    step_index: int = 0
    """The run's step count at its end."""


class Progress(Protocol):
    def start(self) -> None: ...
    def update(self, sim: Any, attached: Any) -> None: ...
    def stop(self) -> None: ...


def prepare(job: Job, diag: Diagnostics) -> Prepared:
    """Load the architecture with its presets and overrides, compile it, read the input schedule."""
    import dfc
    from dfc.graph.network import build_network
    from dfc.lang.loader import load
    from dfc.runtime.schedule import load_schedule
    from dfc.units import parse_duration_ms

    arch = load(job.file, list(job.overrides), [str(p) for p in job.presets], diag)
    if job.dt is not None:
        arch.dt_ms = parse_duration_ms(job.dt)
    net = build_network(arch, diag)
    options = dict(dtype=job.dtype, batch=job.batch, seed=job.seed, noise=job.noise)
    stepper = dfc.ReferenceInterpreter(net, **options) if job.reference else dfc.compile(net, **options)
    ports = {p: (tuple(n.shape), float(n.spec.default)) for p, n in stepper.input_ports.items()}
    schedule = load_schedule(job.inputs, ports) if job.inputs else None
    total = job.steps if job.steps is not None else int(round(parse_duration_ms(job.duration) / arch.dt_ms))
    return Prepared(arch, net, stepper, schedule, total)


def start(job: Job, prepared: Prepared) -> Session:
    """The simulator, its world (bindings checked) and, if ``job.record``, the recorder."""
    from dfc.adapters.world import GENERIC_EVENTS, schema_of
    from dfc.runtime.files import check_writable
    from dfc.runtime.recording import Recorder, architecture_attributes
    from dfc.runtime.simulator import Simulator

    stepper = prepared.stepper
    probes = list(job.probes) if job.probes else (default_probes(prepared.network) if job.record else [])
    sim = Simulator(stepper, schedule=prepared.schedule, probes=probes, every=job.every)
    attached = recorder = None
    try:
        if job.save_state:
            check_writable(Path(job.save_state), "checkpoint")
        if job.world:
            from dfc.adapters.binding import attach_world

            attached = attach_world(sim, job.world, job.world_options, job.bindings, prepared.architecture)
        if job.load_state:
            sim.load_state(job.load_state)
        if job.record:
            attributes = architecture_attributes(prepared.architecture, stepper.noise.seeds, stepper.dtype, job.batch, job.noise, command=job.command)
            attributes["sigmoid_form"] = getattr(stepper, "sigmoid_form", "reference")  # the logistic's rounding (docs/speed.md)
            if job.noise == "philox":
                attributes["philox_version"] = philox.VERSION  # the normals' transform (docs/semantics.md)
            events = schema_of(attached.world) if attached is not None else GENERIC_EVENTS
            recorder = Recorder(job.record, attributes, sim.probe_shapes(), dtype=stepper.dtype, events=events)
    except BaseException:
        if attached is not None:
            attached.close()
        raise
    if recorder is not None:
        sim.recorder = recorder
        if attached is not None:
            attached.recorder = recorder
    return Session(sim, attached, recorder, probes, float(prepared.architecture.dt_ms), job.save_state, str(job.file))


def execute(session: Session, total: int, progress: Optional[Callable[[], Progress]] = None) -> Outcome:
    """Step ``total`` times; world failures, non-finite values, a recording that cannot be written and
    SIGINT/SIGTERM end the run cleanly.

    The world and the recording are closed in every case (the recording's ``summary`` attribute says
    how many steps were done); the checkpoint is written only if the run completed. The first failure
    is the one reported: a failure while closing does not replace it."""
    from dfc.adapters.world import WorldError
    from dfc.runtime.files import FileError
    from dfc.runtime.simulator import RunInterrupted, SimulationError

    sim, attached, recorder = session.sim, session.attached, session.recorder
    first_step = sim.step_index
    started = time.perf_counter()
    bar = progress() if progress is not None else None
    code, message = 0, ""

    def failed(text: str) -> None:
        nonlocal code, message
        if not code:
            code, message = 1, text

    try:
        if bar is not None:
            bar.start()
        sim.run(
            steps=total,
            callback=(lambda s: bar.update(s, attached)) if bar is not None else None,
            callback_every=max(1, int(round(200.0 / session.dt_ms))),
            before_step=attached.before_step if attached is not None else None,
            after_step=attached.after_step if attached is not None else None,
        )
    except RunInterrupted as exc:
        code = 130 if exc.signum == 2 else 143
        message = str(exc)
    except SimulationError as exc:
        failed(f"{session.file + ': ' if session.file else ''}error: {exc}\n    hint: a value diverged or a NaN came in: check the named element's "
               "parameters (tau, kernel strength, gains) or the named input")
    except WorldError as exc:
        failed(f"error: {exc}")
    except FileError as exc:  # the recording cannot be written (a full disk)
        failed(str(exc))
    except Exception as exc:  # noqa: BLE001 - end cleanly, keep the recording
        failed(_internal(exc))
    finally:
        if bar is not None:
            bar.stop()
        elapsed = time.perf_counter() - started
        done = sim.step_index
        if attached is not None:
            try:
                attached.close()
            except Exception as exc:  # noqa: BLE001 - the recording must still be closed with its summary
                failed(f"error: closing the world failed: {type(exc).__name__}: {exc}")
        if session.save_state and code == 0:
            try:
                sim.save_state(session.save_state)
            except FileError as exc:
                failed(str(exc))
        if recorder is not None:
            try:
                resumed = {"first_step": first_step} if first_step else {}
                recorder.close(summary={"steps": done - first_step, **resumed, "wall_seconds": elapsed, "exit_code": code})
            except FileError as exc:
                failed(str(exc))
            except Exception as exc:  # noqa: BLE001
                failed(_internal(exc))
    return Outcome(code, message, done - first_step, elapsed, done)


def _internal(exc: BaseException) -> str:
    return f"internal error: {type(exc).__name__}: {exc} (a bug in dfc; please report it)"


__all__ = ["Job", "Outcome", "Prepared", "Session", "default_probes", "execute", "prepare", "start"]
