"""Input schedules: drive an architecture's input ports without a robot.

A schedule is YAML (or CSV for 0-D ports). In YAML, each port has a list of events; an event sets the
port from ``at`` until ``until`` (or for ``for``), repeated ``count`` times ``every`` period::

    inputs:
      stimulus:                                     # a [100] port
        - {at: 0 s, until: 2 s, bump: {center: 50, sigma: 3, amplitude: 5}}
        - {at: 4 s, for: 1 s, bumps: [{center: 20, sigma: 3, amplitude: 5}, {center: 80, sigma: 3, amplitude: 5}]}
      end_of_action:                                # a 0-D port
        - {at: 5 s, for: 1 s, every: 5 s, count: 10, value: 1}

Outside every event a port keeps its default. Overlapping events add. A bump is not normalised: its peak
is ``amplitude`` at ``center`` (cell indices, one per dimension); ``cyclic`` wraps distances. CSV: a
header ``time_ms`` (or ``time_s``) followed by port names; each row sets those 0-D ports from that time
until the next row.

Every number must be finite (NaN or infinity is an error naming the file and line, as the step would
carry it into the fields), and a schedule expands to at most ``MAX_EVENTS`` intervals (``count`` times
``every`` included), read from at most ``MAX_FILE_BYTES`` of text.
"""

from __future__ import annotations

import csv
import heapq
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Optional, Sequence

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, ValidationError, model_validator

from dfc.lang.diagnostics import Diagnostics, DiagnosticError, Location
from dfc.lang.errors import validation_diagnostics
from dfc.lang.schema import Duration, PerDimBool, PerDimFloat, PerDimPositive
from dfc.lang.yamlsource import MAX_FILE_BYTES, read_yaml_file

MAX_EVENTS = 1_000_000  # intervals of one schedule, repeats included: far beyond a day of 1 s events


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", populate_by_name=True, allow_inf_nan=False)


class Bump(_Strict):
    """A Gaussian over the port's cells: amplitude * prod_d exp(-(x_d - center_d)^2 / (2 sigma_d^2))."""

    center: PerDimFloat
    sigma: PerDimPositive
    amplitude: float = 1.0
    cyclic: PerDimBool = Field(default_factory=lambda: [False])


class Event(_Strict):
    at: Duration = Field(description="when the event starts")
    until: Optional[Duration] = Field(None, description="when it ends (default: at the next event of this port)")
    for_: Optional[Duration] = Field(None, alias="for", description="its duration (instead of `until`)")
    every: Optional[Duration] = Field(None, description="repeat with this period")
    count: int = Field(1, ge=1, description="how many times (with `every`)")
    value: Optional[Any] = Field(None, description="a number (every cell) or nested lists of the port's shape")
    bump: Optional[Bump] = None
    bumps: Optional[list[Bump]] = None

    @model_validator(mode="after")
    def _check(self) -> "Event":
        given = [k for k in ("value", "bump", "bumps") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError("an event has exactly one of `value`, `bump`, `bumps`")
        if self.until is not None and self.for_ is not None:
            raise ValueError("give `until` or `for`, not both")
        if self.count > 1 and self.every is None:
            raise ValueError("`count` needs `every`")
        if self.count > 1 and self.every <= 0:
            raise ValueError("`every` must be a positive duration when `count` repeats the event")
        if self.count > MAX_EVENTS:
            raise ValueError(f"`count` {self.count:,} exceeds dfc's limit of {MAX_EVENTS:,} events per schedule")
        end = self.until if self.until is not None else (self.at + self.for_ if self.for_ is not None else None)
        if end is not None and end <= self.at:
            raise ValueError("an event must end after it starts")
        return self


_EVENTS = TypeAdapter(list[Event])


def bump_array(bump: Bump, shape: Sequence[int]) -> np.ndarray:
    nd = len(shape)
    if not nd:
        return np.array(bump.amplitude)
    pick = lambda values, a: values[a] if len(values) > 1 else values[0]  # noqa: E731
    out = np.array(bump.amplitude, dtype=float)
    for a, n in enumerate(shape):
        d = np.arange(n) - pick(bump.center, a)
        if pick(bump.cyclic, a):
            d = np.minimum(np.abs(d), n - np.abs(d))
        with np.errstate(over="ignore"):  # a centre far outside the port: d**2 = inf, exp(-inf) = 0
            out = np.multiply.outer(out, np.exp(-(d**2) / (2 * pick(bump.sigma, a) ** 2)))
    return out


@dataclass
class _Interval:
    start: float
    end: float  # ms; inf = open
    value: np.ndarray


class PortSchedule:
    """The value of one port over time: a default plus intervals (added where they overlap).

    Interval i is active at t when start_i <= t < end_i. Times asked in increasing order (a run) cost
    O(log n) per interval that starts or ends, not O(n) per step: a sweep over the intervals sorted by
    start, with a heap of the active ones' ends; an earlier time starts the sweep again.
    """

    def __init__(self, port: str, shape: tuple[int, ...], default: float, intervals: list[_Interval]):
        self.port = port
        self.shape = shape
        self.default = np.full(shape, default, dtype=float)
        self.intervals = sorted(intervals, key=lambda iv: iv.start)
        self._rewind()

    def _rewind(self) -> None:
        self._time = -math.inf
        self._next = 0  # the first interval not started yet
        self._ends: list[tuple[float, int]] = []  # heap of (end, index) of the started ones
        self._active: set[int] = set()
        self._changed = True
        self._cache = self.default

    def __call__(self, time_ms: float) -> np.ndarray:
        if time_ms < self._time:
            self._rewind()
        self._time = time_ms
        while self._next < len(self.intervals) and self.intervals[self._next].start <= time_ms:
            heapq.heappush(self._ends, (self.intervals[self._next].end, self._next))
            self._active.add(self._next)
            self._next += 1
            self._changed = True
        while self._ends and self._ends[0][0] <= time_ms:
            self._active.discard(heapq.heappop(self._ends)[1])
            self._changed = True
        if self._changed:
            active = sorted(self._active)
            self._cache = self.default.copy() if not active else sum((self.intervals[i].value for i in active), np.zeros(self.shape))
            self._changed = False
        return self._cache

    def change_times(self) -> list[float]:
        times = {iv.start for iv in self.intervals} | {iv.end for iv in self.intervals if math.isfinite(iv.end)}
        return sorted(times)


class Schedule:
    """All scheduled ports: ``schedule(t) -> {port: value}``."""

    def __init__(self, ports: Mapping[str, PortSchedule], source: str = ""):
        self.ports = dict(ports)
        self.source = source

    def values(self, time_ms: float) -> dict[str, np.ndarray]:
        return {name: port(time_ms) for name, port in self.ports.items()}


def _event_value(event: Event, shape: tuple[int, ...], where: Location, diag: Diagnostics, port: str) -> Optional[np.ndarray]:
    if event.value is not None:
        try:
            value = np.asarray(event.value, dtype=float)
        except (TypeError, ValueError):
            diag.error(f"port `{port}`: `value` must be a number or nested lists of numbers", where)
            return None
        if not np.all(np.isfinite(value)):
            diag.error(f"port `{port}`: `value` holds NaN or infinity", where, hint="every value a schedule sets must be a finite number")
            return None
        if value.ndim and value.shape != shape:
            diag.error(f"port `{port}` has shape {list(shape)} but the value has shape {list(value.shape)}", where, hint="give a number (every cell) or an array of the port's shape")
            return None
        return np.broadcast_to(value, shape).astype(float)
    bumps = [event.bump] if event.bump is not None else list(event.bumps or [])
    if not shape:
        diag.error(f"port `{port}` is 0-D; a bump needs a port with cells", where, hint="use `value:`")
        return None
    for b in bumps:
        if len(b.center) not in (1, len(shape)) or len(b.sigma) not in (1, len(shape)):
            diag.error(f"port `{port}` has {len(shape)} dimension(s); give one center/sigma per dimension", where)
            return None
    return sum((bump_array(b, shape) for b in bumps), np.zeros(shape))


def load_schedule(path: str | Path, ports: Mapping[str, tuple[tuple[int, ...], float]]) -> Schedule:
    """Read a schedule for these ``ports`` (name -> (shape, default)). Raises DiagnosticError."""
    path = Path(path)
    diag = Diagnostics()
    if path.suffix.lower() == ".csv":
        return _load_csv(path, ports, diag)
    data, source = read_yaml_file(path, diag)
    diag.raise_if_errors()
    if not isinstance(data, dict) or not isinstance(data.get("inputs"), dict):
        diag.error("a schedule is a mapping with `inputs:` (port -> list of events)", source.value(()))
        raise DiagnosticError(diag)
    for key in data:
        if key not in ("inputs", "description"):
            diag.error(f"unknown key `{key}` in schedule", source.key((key,)), hint="a schedule has `description` and `inputs`")
    result: dict[str, PortSchedule] = {}
    total = 0
    for port, raw_events in data["inputs"].items():
        if port not in ports:
            from dfc.lang.diagnostics import did_you_mean

            hint = did_you_mean(str(port), ports) or f"input ports: {', '.join(sorted(ports)) or 'none'}"
            diag.error(f"the architecture has no input port `{port}`", source.key(("inputs", port)), hint=hint)
            continue
        try:
            events = _EVENTS.validate_python(raw_events)
        except ValidationError as exc:
            validation_diagnostics(exc, raw_events, source, diag, list[Event], ("inputs", port))
            continue
        shape, default = ports[port]
        intervals = []
        total += sum(event.count for event in events)
        if total > MAX_EVENTS:
            diag.error(f"the schedule repeats to more than {MAX_EVENTS:,} events (dfc's limit)", source.key(("inputs", port)),
                       hint="lower `count`, or run several shorter schedules")
            break
        for i, event in enumerate(events):
            where = source.value(("inputs", port, i))
            value = _event_value(event, shape, where, diag, port)
            if value is None:
                continue
            nxt = events[i + 1].at if i + 1 < len(events) else math.inf
            if event.until is not None:
                length = event.until - event.at
            elif event.for_ is not None:
                length = event.for_
            else:
                length = (nxt - event.at) if math.isfinite(nxt) else math.inf
            for k in range(event.count):
                start = event.at + k * (event.every or 0.0)
                intervals.append(_Interval(start, start + length, value))
        result[port] = PortSchedule(port, shape, default, intervals)
    diag.raise_if_errors()
    return Schedule(result, str(path))


def _load_csv(path: Path, ports: Mapping[str, tuple[tuple[int, ...], float]], diag: Diagnostics) -> Schedule:
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            diag.error(f"the schedule is {size / 1e6:.1f} MB; dfc reads files of at most {MAX_FILE_BYTES / 1e6:.1f} MB", Location(str(path)),
                       hint="split it into shorter schedules")
            raise DiagnosticError(diag)
        rows = list(csv.reader(path.read_text(encoding="utf-8").splitlines()))
    except UnicodeDecodeError as exc:
        diag.error(f"{path} is not UTF-8 text (byte {exc.start} is 0x{exc.object[exc.start]:02x})", Location(str(path)),
                   hint="a CSV schedule is text: a header `time_ms,port,...` and one row of numbers per line")
        raise DiagnosticError(diag) from None
    except csv.Error as exc:
        diag.error(f"cannot read the CSV: {exc}", Location(str(path)), hint="a CSV schedule is text: a header `time_ms,port,...` and one row of numbers per line")
        raise DiagnosticError(diag) from None
    except OSError as exc:
        diag.error(f"cannot read {path}: {exc.strerror or exc}", Location(str(path)))
        raise DiagnosticError(diag) from None
    if not rows:
        diag.error("the schedule is empty", Location(str(path)))
        raise DiagnosticError(diag)
    header = [h.strip() for h in rows[0]]
    unit = {"time_ms": 1.0, "time_s": 1000.0}.get(header[0] if header else "")
    if unit is None:
        diag.error("the first column must be `time_ms` or `time_s`", Location(str(path), 1, 1))
        raise DiagnosticError(diag)
    for col, name in enumerate(header[1:], start=2):
        if name not in ports:
            diag.error(f"the architecture has no input port `{name}`", Location(str(path), 1, col))
        elif ports[name][0]:
            diag.error(f"port `{name}` is not 0-D; use a YAML schedule for ports with cells", Location(str(path), 1, col))
    diag.raise_if_errors()
    times, values = [], []
    for line, row in enumerate(rows[1:], start=2):
        if not row or all(not c.strip() for c in row):
            continue
        if len(row) != len(header):
            diag.error(f"the row has {len(row)} cells, the header {len(header)}", Location(str(path), line, 1))
            continue
        try:
            numbers = [float(c) for c in row]
        except ValueError:
            diag.error("every cell must be a number", Location(str(path), line, 1))
            continue
        bad = next((col for col, x in enumerate(numbers, start=1) if not math.isfinite(x)), None)
        if bad is not None:
            diag.error(f"`{row[bad - 1].strip()}` is not a finite number", Location(str(path), line, bad),
                       hint="every time and value of a schedule must be a finite number")
            continue
        times.append(numbers[0] * unit)
        values.append(numbers[1:])
    diag.raise_if_errors()
    result = {}
    for j, name in enumerate(header[1:]):
        intervals = [
            _Interval(t, times[i + 1] if i + 1 < len(times) else math.inf, np.array(values[i][j]))
            for i, t in enumerate(times)
        ]
        result[name] = PortSchedule(name, (), ports[name][1], intervals)
    return Schedule(result, str(path))
