"""The simulation thread of ``dfc live``: steps the run in chunks, obeys the page, hands out frames.

Everything that changes the run (run, pause, step, reset, speed, a new parameter value) is a command
queued to this thread and done between two chunks, so the step, the world and the recording are only
ever touched by one thread. A chunk is as many steps as take ≈ ``CHUNK_SECONDS`` (at ``speed`` × real
time, at most as many as are due by the wall clock). Between chunks, when the page has drawn the last
frame (``want_frame``) and ``1 / refresh`` seconds have passed, the asked-for channels are copied
(``Snapshots``), encoded here (``frames.encode``, ≈ 1 ms for curiosity's 67 drawable elements) and given
to ``publish``, which hands the bytes to the server's thread. (Encoding there would cost more: each of
its NumPy calls would wait for this thread to let go of the GIL.)
"""

from __future__ import annotations

import math
import queue
import threading
import time
from typing import Any, Callable, Optional

from dfc.live.frames import Shown, Snapshots, encode, shown_elements
from dfc.live.tuning import Tuning, carry_state, retuned
from dfc.runtime.files import FileError

CHUNK_SECONDS = 0.02
CATCH_UP_SECONDS = 0.5
"""Behind the wall clock by more than this (a slow stretch, a compile), the run does not sprint to catch up."""


class LiveRun:
    """One run of ``dfc run``'s ``Session``, stepped on a thread of its own and steered by the page."""

    def __init__(self, job: Any, prepared: Any, session: Any, total: Optional[int] = None, refresh_hz: float = 20.0, speed: Optional[float] = 1.0, paused: bool = False):
        self.job, self.session = job, session
        self.network = prepared.network
        self.architecture = prepared.architecture
        self.sim, self.attached, self.recorder = session.sim, session.attached, session.recorder
        self.dt_ms = float(session.dt_ms)
        self.total = total
        self.refresh_hz = float(refresh_hz)
        self.speed = speed
        self.state = "paused" if paused else "running"
        self.message = ""
        self.shown: list[Shown] = shown_elements(prepared.network)
        self.snapshots = Snapshots(self.shown)
        self.wanted: tuple[tuple[str, str], ...] = ()
        self.tuning = Tuning.of(prepared.architecture)
        self.publish: Callable[[dict[str, Any], bytes], None] = lambda header, message: None
        self.frames = 0
        self.resets = 0
        self.frame_seconds = 0.0  # spent by this thread taking and encoding frames
        self.rate = 0.0  # steps/s over the last chunks
        self._commands: "queue.SimpleQueue[tuple[str, Any]]" = queue.SimpleQueue()
        self._frame_wanted = threading.Event()
        self._tune_lock = threading.Lock()
        self._stop = False
        self._dirty = True
        self._last_frame = 0.0
        self._step_seconds = 1e-3
        self._anchor = (time.perf_counter(), self.sim.step_index)
        self._started = time.perf_counter()
        self._thread = threading.Thread(target=self._main, name="dfc-live-simulation", daemon=True)

    # ------------------------------------------------------------------------------ the page's side
    def start(self) -> None:
        self._thread.start()

    def command(self, name: str, value: Any = None) -> None:
        """``run``, ``pause``, ``step`` (value: steps), ``reset``, ``speed`` (× real time, None: as fast as possible)."""
        if name not in ("run", "pause", "step", "reset", "speed"):
            raise ValueError(f"unknown command `{name}`")
        self._commands.put((name, value))

    def subscribe(self, wanted: list[tuple[str, str]]) -> None:
        """The (element, channel) pairs the page draws; the next frame carries them."""
        self.wanted = tuple((str(e), str(c)) for e, c in wanted)
        self._dirty = True
        self._frame_wanted.set()

    def want_frame(self) -> None:
        """The page has drawn the last frame: the next one may be taken (the thread wakes for it)."""
        self._frame_wanted.set()
        self._commands.put(("wake", None))

    def set_parameter(self, key: str, value: float) -> None:
        """Compile the run again with ``key = value`` and go on from the current state (blocks ≈ one compile).
        Raises ``KeyError``/``ValueError`` (the value is then not applied)."""
        with self._tune_lock:
            previous = dict(self.tuning.changed)
            self.tuning.set(key, float(value))
            self._apply(previous)

    def revert_parameters(self) -> None:
        """Every parameter back to the file's (and ``-p``'s) value, from the current state."""
        with self._tune_lock:
            previous = dict(self.tuning.changed)
            self.tuning.changed.clear()
            self._apply(previous)

    def _apply(self, previous: dict[str, float]) -> None:
        try:
            prepared = retuned(self.job, self.tuning)
            done: dict[str, Any] = {"event": threading.Event()}
            self._commands.put(("swap", (prepared, done)))
            while not done["event"].wait(0.2):
                if self._stop or not self._thread.is_alive():
                    raise ValueError("the run has stopped")
            if "error" in done:
                raise ValueError(done["error"])
        except BaseException:
            self.tuning.changed = previous
            raise

    def stop(self, timeout: float = 10.0) -> None:
        """End the thread; the world and the recording are closed (its summary says how many steps)."""
        self._stop = True
        self._commands.put(("wake", None))
        if self._thread.is_alive():
            self._thread.join(timeout)
        elif self._thread.ident is None:  # never started
            self._close()

    def status(self) -> dict[str, Any]:
        """The run's state for the page's header and ``/api/state``."""
        world = self.attached.world.status().counters if self.attached is not None else None
        return {
            "step": self.sim.step_index, "t_ms": self.sim.step_index * self.dt_ms, "total": self.total, "state": self.state,
            "message": self.message, "rate": self.rate, "speed": self.speed, "frames": self.frames, "frame_seconds": self.frame_seconds, "world": world,
            "events": len(self.attached.events) if self.attached is not None else 0, "resets": self.resets,
            "changed": dict(self.tuning.changed), "recording": str(self.job.record) if self.recorder is not None else None,
        }

    # ------------------------------------------------------------------------------ the thread's side
    def _main(self) -> None:
        try:
            while not self._stop:
                try:
                    self._turn()
                except Exception as exc:  # noqa: BLE001 - a bug of the view must not take the server down silently
                    self.state, self.message = "failed", f"internal error: {type(exc).__name__}: {exc} (a bug in dfc; please report it)"
        finally:
            self._close()

    def _turn(self) -> None:
        """Obey the queued commands, run one chunk if running, hand out a frame if one is due."""
        self._obey(block=self.state != "running")
        if self.state == "running" and not self._stop:
            steps = self._due()
            if steps > 0:
                self._advance(steps)
            else:
                self._obey(block=True, timeout=self._wait_seconds())
        self._frame()

    def _obey(self, block: bool, timeout: Optional[float] = None) -> None:
        wait = timeout if timeout is not None else 1.0 / self.refresh_hz
        while True:
            try:
                name, value = self._commands.get(block=block, timeout=wait) if block else self._commands.get_nowait()
            except queue.Empty:
                return
            block = False
            self._do(name, value)

    def _do(self, name: str, value: Any) -> None:
        self._dirty = self._dirty or name != "wake"
        if name == "run" and self.state in ("paused", "running"):
            self.state, self.message = "running", ""
            self._reanchor()
        elif name == "pause" and self.state == "running":
            self.state = "paused"
        elif name == "step" and self.state in ("paused", "running"):
            self.state = "paused"
            self._advance(max(1, int(value or 1)))
        elif name == "reset":
            self._reset()
        elif name == "speed":
            self.speed = None if value is None else float(value)
            self._reanchor()
        elif name == "swap":
            self._swap(*value)

    def _due(self) -> int:
        """Steps to run now: ≈ CHUNK_SECONDS of work, no more than the wall clock allows at ``speed``."""
        steps = max(1, int(CHUNK_SECONDS / self._step_seconds))
        if self.total is not None:
            steps = min(steps, self.total - self.sim.step_index)
        if self.speed is not None:
            wall, first = self._anchor
            allowed = int((time.perf_counter() - wall) * 1000.0 * self.speed / self.dt_ms) - (self.sim.step_index - first)
            if allowed * self.dt_ms / self.speed > CATCH_UP_SECONDS * 1000.0:
                self._reanchor()
                allowed = 1
            steps = min(steps, allowed)
        return steps

    def _wait_seconds(self) -> float:
        if self.speed is None:
            return 0.0
        wall, first = self._anchor
        next_due = wall + (self.sim.step_index - first + 1) * self.dt_ms / (1000.0 * self.speed)
        return min(max(next_due - time.perf_counter(), 0.0), 1.0 / self.refresh_hz)

    def _reanchor(self) -> None:
        self._anchor = (time.perf_counter(), self.sim.step_index)

    def _advance(self, steps: int) -> None:
        from dfc.adapters.world import WorldError
        from dfc.runtime.simulator import SimulationError

        attached = self.attached
        started = time.perf_counter()
        try:
            self.sim.run(steps=steps, before_step=attached.before_step if attached else None, after_step=attached.after_step if attached else None)
        except (SimulationError, WorldError) as exc:
            self.state, self.message = "failed", f"error: {exc}"
        except FileError as exc:  # the recording cannot be written (a full disk): the page says so
            self.state, self.message = "failed", str(exc)
        except Exception as exc:  # noqa: BLE001 - the page says what happened; the server stays up
            self.state, self.message = "failed", f"internal error: {type(exc).__name__}: {exc} (a bug in dfc; please report it)"
        took = time.perf_counter() - started
        self._dirty = True
        self._step_seconds = 0.7 * self._step_seconds + 0.3 * max(took / steps, 1e-7)
        self.rate = 1.0 / self._step_seconds
        if self.total is not None and self.sim.step_index >= self.total and self.state != "failed":
            self._end()

    def _end(self) -> None:
        self.state = "ended"
        self.message = f"the run reached its end ({self.total} steps); reset to run it again"
        self._close_recording()
        if self.session.save_state:
            self.sim.save_state(self.session.save_state)

    def _reset(self) -> None:
        if self.recorder is not None:
            self._close_recording()
            self.message = f"the recording {self.job.record} ended at the reset"
        try:
            self.sim.reset()
            if self.attached is not None:
                self.attached.world.reset(int(self.sim.stepper.noise.seeds[0]))
                self.attached.world_time_ms = 0.0
                self.attached.events.clear()
        except Exception as exc:  # noqa: BLE001 - e.g. the physics server died
            self.state, self.message = "failed", f"error: the reset failed: {type(exc).__name__}: {exc}"
            return
        self.resets += 1
        if self.state in ("ended", "failed"):
            self.state = "paused"
        self._reanchor()

    def _swap(self, prepared: Any, done: dict[str, Any]) -> None:
        """Go on with a step compiled with new parameter values, from the current state."""
        from dfc.runtime.simulator import Simulator

        try:
            old = self.sim
            carry_state(old.stepper, prepared.stepper)
            sim = Simulator(prepared.stepper, schedule=prepared.schedule, probes=list(old.probes), every=old.every)
            sim.recorder = old.recorder
            for port, source in old.inputs.items():
                if port not in sim.inputs:
                    sim.set_input(port, source)
            self.sim = sim
        except (KeyError, ValueError) as exc:
            done["error"] = str(exc.args[0] if exc.args else exc)
        finally:
            done["event"].set()

    def _frame(self) -> None:
        if not self._frame_wanted.is_set() or (self.state != "running" and not self._dirty):
            return
        now = time.perf_counter()
        if now - self._last_frame < 1.0 / self.refresh_hz:
            return
        self._frame_wanted.clear()
        self._dirty = False
        self._last_frame = now
        arrays = self.snapshots.take(self.sim.stepper, self.wanted)
        header = {"type": "frame", **self.status()}
        message = encode(header, arrays)
        self.frames += 1
        self.frame_seconds += time.perf_counter() - now
        self.publish(header, message)

    def events(self, first: int = 0) -> list[dict[str, Any]]:
        """The world's events from number ``first`` on (``status()["events"]`` counts them), as JSON values."""
        if self.attached is None:
            return []
        return [{k: _plain(v) for k, v in _flat(e).items()} for e in self.attached.events[first:]]

    def _close_recording(self) -> None:
        if self.recorder is not None:
            try:
                self.recorder.close(summary={"steps": self.sim.step_index, "wall_seconds": time.perf_counter() - self._started, "exit_code": 1 if self.state == "failed" else 0})
            except FileError as exc:  # its last flush met a full disk: what was flushed before is kept
                self.state, self.message = "failed", str(exc)
            self.sim.recorder = None
            if self.attached is not None:
                self.attached.recorder = None
            self.recorder = None

    def _close(self) -> None:
        self._close_recording()
        if self.attached is not None:
            try:
                self.attached.close()
            except Exception:  # noqa: BLE001 - closing at exit: nothing more to do
                pass
            self.attached = None


def _flat(event: Any) -> dict[str, Any]:
    """An event's common values and its world's fields side by side (``goal_angle`` beside ``kind``)."""
    return {"time_ms": event.time_ms, "kind": event.kind, "object": event.object, **event.fields, "value": event.value, "detail": event.detail}


def _plain(value: Any) -> Any:
    """A value for JSON: NaN (an event field that does not apply) as null, tuples as lists."""
    if isinstance(value, float):
        return None if math.isnan(value) else value
    if isinstance(value, (tuple, list)):
        return [_plain(v) for v in value]
    return value


__all__ = ["LiveRun"]
