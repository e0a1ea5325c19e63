"""The simulator: steps a compiled architecture (or the reference interpreter) in fixed dt.

    sim = Simulator(dfc.compile(arch), schedule=load_schedule(...), recorder=Recorder(...), probes=["u"])
    sim.run(duration="2 s")

Each step of dt runs from simulated time t to t + dt: input ports take their values at t (arrays,
callables ``f(t_ms)`` or a schedule), the architecture steps, probes record the state at t + dt.
SIGINT/SIGTERM end the run after the current step with the recording flushed and closed. A non-finite
value stops the run with an error naming the element and the step.
"""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Callable, Iterator, Optional, Sequence, Union

import numpy as np

from dfc.runtime.checkpoint import check_compatible, load_checkpoint, save_checkpoint
from dfc.runtime.recording import Recorder
from dfc.runtime.schedule import Schedule
from dfc.units import parse_duration_ms

InputSource = Union[float, np.ndarray, Callable[[float], Any]]


class SimulationError(RuntimeError):
    """The run cannot go on (e.g. a value became NaN or infinite)."""


class RunInterrupted(RuntimeError):
    """SIGINT/SIGTERM ended the run; every completed step is recorded."""

    def __init__(self, signum: int, steps: int, time_ms: float):
        self.signum = signum
        self.steps = steps
        self.time_ms = time_ms
        super().__init__(f"interrupted by {signal.Signals(signum).name} after {steps} steps (t = {time_ms / 1000:g} s)")


def parse_probe(text: str) -> tuple[str, Optional[str]]:
    element, _, output = text.partition(":")
    return element, (output or None)


class Simulator:
    def __init__(
        self,
        stepper: Any,
        schedule: Optional[Schedule] = None,
        recorder: Optional[Recorder] = None,
        probes: Sequence[str] = (),
        every: int = 1,
        check_every: int = 256,
    ):
        self.stepper = stepper
        self.network = stepper.network
        self.dt_ms = float(self.network.dt_ms)
        self.inputs: dict[str, InputSource] = {}
        self.recorder = recorder
        self.every = max(1, int(every))
        self.check_every = max(1, int(check_every))
        self.probes = {name: parse_probe(name) for name in probes}
        for name, (element, output) in self.probes.items():
            stepper.read(element, output)  # fails early, naming the probe
        if schedule is not None:
            for port, values in schedule.ports.items():
                self.set_input(port, values)
        self._stop_signal: Optional[int] = None
        self._finite_checks: Optional[list[tuple[str, str]]] = None
        self._finite_owners: Optional[list[np.ndarray]] = None
        self._probe_views: Optional[dict[str, np.ndarray]] = None

    # ------------------------------------------------------------------------------------------
    @property
    def step_index(self) -> int:
        return self.stepper.step_index

    @property
    def time_ms(self) -> float:
        return self.stepper.step_index * self.dt_ms

    def set_input(self, port: str, source: InputSource) -> None:
        """A constant (array or number) or a callable of the time in ms, applied before every step."""
        ports = self.stepper.input_ports
        if port not in ports:
            raise KeyError(f"`{port}` is not an input port; ports: {', '.join(sorted(ports)) or 'none'}")
        self.inputs[port] = source
        if not callable(source):
            self.stepper.set_input(port, source)

    def read(self, element: str, output: Optional[str] = None) -> np.ndarray:
        return self.stepper.read(element, output)

    def probe_shapes(self) -> dict[str, tuple[int, ...]]:
        out = {}
        for name, (element, output) in self.probes.items():
            shape = tuple(self.stepper.read(element, output).shape)
            out[name] = shape[1:] if self.stepper.batch == 1 else shape
        return out

    def reset(self, seeds: Optional[Sequence[int]] = None) -> None:
        self.stepper.reset(seeds)
        for port, source in self.inputs.items():
            if not callable(source):
                self.stepper.set_input(port, source)

    # ------------------------------------------------------------------------------------------
    def _apply_inputs(self, time_ms: float) -> None:
        for port, source in self.inputs.items():
            if callable(source):
                self.stepper.set_input(port, source(time_ms))

    def _record(self) -> None:
        if self.recorder is None:
            return
        self.recorder.record(self.time_ms, self._probe_values())

    def _probe_values(self) -> dict[str, np.ndarray]:
        """Each probe's value now: a compiled step's live arrays stay put, so their views are found once (and
        read without ``read()``'s hand-over of a port's array to the caller); the reference interpreter's
        arrays are looked up each step."""
        if self._probe_views is not None:
            return self._probe_views
        squeeze = self.stepper.batch == 1
        live = hasattr(self.stepper, "ns")
        values = {}
        for name, (element, output) in self.probes.items():
            value = self.stepper.ns[self.stepper.location(element, output)] if live else self.stepper.read(element, output)
            values[name] = value[0, ...] if squeeze else value  # a view, also of a 0-D element
        if live:
            self._probe_views = values
        return values

    def _all_finite(self) -> bool:
        """A quick test: the sum over each buffer that holds a checked value is finite (a compiled step's
        buffers stay put, so they are found once). A sum that overflows only sends ``_non_finite`` looking."""
        if self._finite_owners is None:
            if not hasattr(self.stepper, "ns"):  # the reference interpreter: its arrays may be new each step
                return False
            owners: dict[int, np.ndarray] = {}
            for element, output in self._checked():
                base = self.stepper.read(element, output)
                while isinstance(base.base, np.ndarray):
                    base = base.base
                owners[id(base)] = base
            self._finite_owners = [o for o in owners.values() if o.dtype.kind == "f"]
        with np.errstate(all="ignore"):
            return all(np.isfinite(np.add.reduce(o, axis=None)) for o in self._finite_owners)

    def _non_finite(self) -> Optional[str]:
        """The first element whose state, output or input is not finite."""
        for element, output in self._checked():
            if not np.isfinite(self.stepper.read(element, output)).all():
                return f"{element}" + ("" if output in ("activation", "output") else f" ({output})")
        return None

    def _checked(self) -> list[tuple[str, str]]:
        """The (element, output) pairs the stepper has, found once (a failed lookup costs a KeyError)."""
        if self._finite_checks is None:
            self._finite_checks = []
            for node in self.network.nodes.values():
                if node.element is None:
                    continue
                for output in ("activation", "sigmoid", "input", "output", "weights"):
                    try:
                        self.stepper.read(node.id, output)
                    except (KeyError, AttributeError):
                        continue
                    self._finite_checks.append((node.id, output))
        return self._finite_checks

    def step(self) -> None:
        self.run(steps=1)

    def run(
        self,
        steps: Optional[int] = None,
        duration: Union[str, float, None] = None,
        callback: Optional[Callable[["Simulator"], None]] = None,
        callback_every: int = 50,
        before_step: Optional[Callable[["Simulator"], None]] = None,
        after_step: Optional[Callable[["Simulator"], None]] = None,
    ) -> None:
        """Run ``steps`` steps or ``duration`` (``"10 s"`` or ms). ``before_step``/``after_step`` let a
        world adapter act around each step."""
        if (steps is None) == (duration is None):
            raise ValueError("give either steps or duration")
        if duration is not None:
            ms = parse_duration_ms(duration) if isinstance(duration, str) else float(duration)
            steps = int(round(ms / self.dt_ms))
        assert steps is not None
        with self._signals():
            for _ in range(steps):
                if before_step is not None:
                    before_step(self)
                self._apply_inputs(self.time_ms)
                try:
                    with np.errstate(over="raise", invalid="raise", divide="raise"):
                        self.stepper.step()
                except FloatingPointError as exc:
                    where = self._non_finite() or "an intermediate value"
                    raise SimulationError(f"non-finite value in `{where}` at step {self.stepper.step_index + 1} (t = {self.time_ms / 1000:g} s): {exc}") from None
                if self.stepper.step_index % self.check_every == 0 and not self._all_finite():
                    where = self._non_finite()
                    if where:
                        raise SimulationError(f"non-finite value in `{where}` found at step {self.stepper.step_index} (t = {self.time_ms / 1000:g} s)")
                if self.stepper.step_index % self.every == 0:
                    self._record()
                if after_step is not None:
                    after_step(self)
                if callback is not None and self.stepper.step_index % callback_every == 0:
                    callback(self)
                if self._stop_signal is not None:
                    raise RunInterrupted(self._stop_signal, self.stepper.step_index, self.time_ms)

    @contextmanager
    def _signals(self) -> Iterator[None]:
        """Turn SIGINT/SIGTERM into a clean stop after the current step (main thread only)."""
        if threading.current_thread() is not threading.main_thread():
            yield
            return
        self._stop_signal = None

        def handler(signum: int, frame: Any) -> None:
            self._stop_signal = signum

        previous = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
        try:
            yield
        finally:
            for s, h in previous.items():
                signal.signal(s, h)

    # ------------------------------------------------------------------------------------------
    def save_state(self, path: str | Path) -> None:
        arch = self.network.architecture
        save_checkpoint(path, self.stepper.state_dict(), {"architecture": arch.name, "time_ms": self.time_ms, "inputs": sorted(self.inputs)})

    def load_state(self, path: str | Path) -> None:
        state, _ = load_checkpoint(path)
        check_compatible(state, self.stepper.state_dict())
        self.stepper.load_state_dict(state)

