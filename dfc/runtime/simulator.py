"""The simulator: steps a compiled architecture (or the reference interpreter) in fixed dt.

    sim = Simulator(dfc.compile(arch), schedule=load_schedule(...), recorder=Recorder(...), probes=["u"])
    sim.run(duration="2 s")

Each step of dt runs from simulated time t to t + dt: input ports take their values at t (arrays,
callables ``f(t_ms)`` or a schedule), the architecture steps, probes record the state at t + dt.
SIGINT/SIGTERM end the run after the current step with the recording flushed and closed. A non-finite
value stops the run with an error naming the element and the step: a value given to an input port is
checked before the step it enters (naming the port and the time), a floating-point overflow or invalid
operation raises during the step that makes it, and a NaN that appears without one (native kernels) is
found by a check every ``check_every`` steps. The recording notes the step of the first one.
"""

from __future__ import annotations

import math
import signal
import threading
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Callable, Iterator, Optional, Sequence, Union

import numpy as np

from dfc.runtime.checkpoint import CheckpointError, check_compatible, load_checkpoint, save_checkpoint
from dfc.runtime.recording import Recorder
from dfc.runtime.schedule import PortSchedule, Schedule
from dfc.runtime.stepper import Stepper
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
        stepper: Stepper,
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
        self._inputs_checked: dict[str, Any] = {}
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
        self._inputs_checked.pop(port, None)
        if not callable(source):
            self._check_input(port, source, self.time_ms)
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
                value = source(time_ms)
                if value is not self._inputs_checked.get(port) or not (isinstance(source, PortSchedule) or _read_only(value)):
                    self._check_input(port, value, time_ms)  # a schedule's or a read-only value is checked once
                    self._inputs_checked[port] = value
                self.stepper.set_input(port, value)

    def _check_input(self, port: str, value: Any, time_ms: float) -> None:
        """A value for an input port must be finite: the step it would enter is not taken."""
        where = non_finite_at(value)
        if where is not None:
            step = self.stepper.step_index + 1
            self._note(step, time_ms, f"input port `{port}`")
            raise SimulationError(f"input port `{port}` was given {where} for step {step} (t = {time_ms / 1000:g} s); the step was not taken")

    def _note(self, step: int, time_ms: float, where: str) -> None:
        if self.recorder is not None:
            self.recorder.note_non_finite(step, time_ms, where)

    def _record(self) -> None:
        if self.recorder is None:
            return
        self.recorder.record(self.time_ms, self._probe_values())

    def _probe_values(self) -> dict[str, np.ndarray]:
        """Each probe's value now: a stepper with ``live_views`` (the compiled step) keeps its arrays in place,
        so their views are found once; the reference interpreter's arrays are looked up each step."""
        if self._probe_views is not None:
            return self._probe_views
        squeeze = self.stepper.batch == 1
        values = {}
        for name, (element, output) in self.probes.items():
            value = self.stepper.read(element, output)
            values[name] = value[0, ...] if squeeze else value  # a view, also of a 0-D element
        if self.stepper.live_views:
            self._probe_views = values
        return values

    def _all_finite(self) -> bool:
        """A quick test: the sum over each buffer that holds a checked value is finite (a compiled step's
        buffers stay put, so they are found once). A sum that overflows only sends ``_non_finite`` looking."""
        if self._finite_owners is None:
            if not self.stepper.live_views:  # the reference interpreter: its arrays may be new each step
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
                return _named(element, output)
        return None

    def _diverged(self) -> str:
        """The element a step that raised a floating-point error made non-finite. The error may come from
        an intermediate (a convolution, a sigmoid) before any state is written, so the step is finished
        with errors ignored (the run stops anyway) and the element holding a non-finite value named;
        failing that, the element with the largest magnitude, which is the one running away."""
        where = self._non_finite()
        if where is None:
            with np.errstate(all="ignore"):
                self.stepper.step()
            self.stepper.step_index -= 1  # the failed step is not counted as done
            where = self._non_finite()
        if where is None:
            largest = max(self._checked(), key=lambda pair: float(np.max(np.abs(self.stepper.read(*pair)), initial=0.0)), default=None)
            where = _named(*largest) if largest is not None else "an intermediate value"
        return where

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
        stepper, check_every, every = self.stepper, self.check_every, self.every
        # the architecture's step with floating-point errors raised (the decorator form of ``np.errstate`` makes
        # one context per call, like a ``with`` block, without the block's method calls)
        guarded_step = np.errstate(over="raise", invalid="raise", divide="raise")(stepper.step)
        with self._signals():
            for _ in range(steps):
                if before_step is not None:
                    before_step(self)
                if self.inputs:
                    self._apply_inputs(stepper.step_index * self.dt_ms)
                try:
                    guarded_step()
                except FloatingPointError as exc:
                    step, time_ms = stepper.step_index + 1, self.time_ms + self.dt_ms
                    where = self._diverged()
                    self._note(step, time_ms, f"`{where}`")
                    raise SimulationError(f"non-finite value in `{where}` at step {step} (t = {time_ms / 1000:g} s): {exc}") from None
                index = stepper.step_index
                if index % check_every == 0 and not self._all_finite():
                    where = self._non_finite()
                    if where:
                        self._note(index, self.time_ms, f"`{where}`")
                        raise SimulationError(f"non-finite value in `{where}` found at step {index} (t = {self.time_ms / 1000:g} s)")
                if index % every == 0 and self.recorder is not None:
                    self._record()
                if after_step is not None:
                    after_step(self)
                if callback is not None and stepper.step_index % callback_every == 0:
                    callback(self)
                if self._stop_signal is not None:
                    raise RunInterrupted(self._stop_signal, stepper.step_index, self.time_ms)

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
        """Continue from a checkpoint; ``CheckpointError`` (naming the file) if it is damaged or does not
        fit this architecture."""
        state, _ = load_checkpoint(path)
        check_compatible(state, self.stepper.state_dict(), path)
        try:
            self.stepper.load_state_dict(state)
        except (KeyError, TypeError, ValueError, IndexError, AttributeError, OverflowError) as exc:
            raise CheckpointError(f"the checkpoint's state does not load ({type(exc).__name__}: {str(exc)[:160]}); its noise state or seeds are damaged", path) from None


def _read_only(value: Any) -> bool:
    return isinstance(value, np.ndarray) and not value.flags.writeable


def _named(element: str, output: str) -> str:
    return element + ("" if output in ("activation", "output") else f" ({output})")


def non_finite_at(value: Any) -> Optional[str]:
    """None if every number of ``value`` is finite, else what is wrong (``NaN at [3]``). ``isfinite``
    raises no floating-point error and needs no ``errstate`` (≈ 2 µs for 100 values)."""
    if isinstance(value, (int, float)):
        if math.isfinite(value):
            return None
        array = np.asarray(float(value))
    else:
        array = np.asarray(value)
        if array.dtype.kind not in "fc" or np.isfinite(array).all():
            return None
    bad = ~np.isfinite(array)
    index = np.unravel_index(int(np.argmax(bad)), array.shape) if array.ndim else ()
    first = array[index] if array.ndim else array[()]
    kind = "NaN" if np.isnan(first) else "an infinity"
    count = int(bad.sum())
    at = f" at {list(map(int, index))}" if array.ndim else ""
    return f"{kind}{at}" + (f" ({count} non-finite values)" if count > 1 else "")
