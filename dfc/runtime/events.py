"""World events and the schema a world gives them, as recorded under ``/world/events``.

A world reports what happened (an action started, a goal was found) as ``WorldEvent``s. Every event has a
time (ms of simulated time), a kind, an object, a value and a detail text; a world adds its own numeric fields
(the Panda: the goal's angle, its field position, the end effector's x, y, z) and says which in its
``EventSchema``. The recording stores the schema with the events (attributes ``kinds`` and ``fields`` of the
dataset), so a reader knows the kinds and fields without the world. A recording written before the schema
existed has the Panda's columns and no attributes: ``recorded_schema`` reads its kinds from its rows.

This module is below ``dfc.adapters`` (the recording needs it); ``dfc.adapters.world`` re-exports it.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any, Mapping, Optional

import h5py
import numpy as np

ADAPTER_KINDS = ("failure",)
"""Event kinds every world has: the adapter records a ``failure`` when the world fails mid-run."""

_HEAD = (("time_ms", "f8"), ("kind", h5py.string_dtype()), ("object", h5py.string_dtype()))
_TAIL = (("value", "f8"), ("detail", h5py.string_dtype()))
CORE_COLUMNS = tuple(name for name, _ in _HEAD + _TAIL)
object_setattr = object.__setattr__  # how the own __init__ of a frozen dataclass sets its attributes


@dataclass(frozen=True, init=False)
class WorldEvent:
    """Something that happened in the world, recorded beside the probes.

    ``time_ms`` is simulated time in milliseconds; ``fields`` holds the world's own numbers (named in its
    schema), given as a mapping or as keywords: ``WorldEvent(t, "error", value=0.6, field_position=37.0)``, and
    read as attributes (``event.field_position``) or with ``get`` (NaN when not given).
    What does not apply to an event is NaN (numbers) or empty (texts, fields)."""

    time_ms: float
    kind: str
    object: str
    value: float  # e.g. the forward-model error of an ``error`` event
    detail: str
    fields: Mapping[str, float] = field(hash=False)

    def __init__(self, time_ms: float, kind: str, object: str = "", value: float = math.nan, detail: str = "",  # noqa: A002
                 fields: Optional[Mapping[str, float]] = None, **numbers: float) -> None:
        for name, given in (("time_ms", float(time_ms)), ("kind", kind), ("object", object), ("value", float(value)), ("detail", detail)):
            object_setattr(self, name, given)
        object_setattr(self, "fields", {**{k: float(v) for k, v in (fields or {}).items()}, **{k: float(v) for k, v in numbers.items()}})

    def get(self, name: str) -> float:
        """A field of the world's schema (NaN when this event does not give it)."""
        return float(self.fields.get(name, math.nan))

    def __getattr__(self, name: str) -> float:
        """A field this event gives, as an attribute: ``event.field_position``."""
        try:
            return object.__getattribute__(self, "fields")[name]
        except (AttributeError, KeyError):
            raise AttributeError(f"a world event has no attribute or field `{name}`") from None


@dataclass(frozen=True)
class EventField:
    """A number a world adds to its events (NaN where it does not apply)."""

    name: str
    description: str = ""
    unit: str = ""


@dataclass(frozen=True)
class EventSchema:
    """The kinds of event a world reports and the numeric fields it adds to them, in recording order."""

    kinds: tuple[str, ...]
    fields: tuple[EventField, ...] = ()

    @property
    def all_kinds(self) -> tuple[str, ...]:
        """The world's kinds and the adapter's own (``failure``)."""
        return self.kinds + tuple(k for k in ADAPTER_KINDS if k not in self.kinds)

    @property
    def field_names(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.fields)

    def dtype(self) -> np.dtype:
        """The compound type of ``/world/events``: time_ms, kind, object, the world's fields, value, detail."""
        return np.dtype(list(_HEAD) + [(name, "f8") for name in self.field_names] + list(_TAIL))

    def check(self, event: WorldEvent) -> None:
        if event.kind not in self.all_kinds:
            raise ValueError(f"unknown world event kind {event.kind!r}; this world's kinds: {', '.join(self.all_kinds)}")
        unknown = sorted(set(event.fields) - set(self.field_names))
        if unknown:
            raise ValueError(f"world event {event.kind!r} has fields {unknown} that its world's schema does not name")

    def row(self, event: WorldEvent) -> tuple:
        """The event as one row of ``dtype()`` (checked against the schema)."""
        self.check(event)
        return (event.time_ms, event.kind, event.object, *(event.get(n) for n in self.field_names), event.value, event.detail)

    def attributes(self) -> dict[str, str]:
        """What the recording stores beside the events (JSON texts)."""
        return {"kinds": json.dumps(list(self.all_kinds)), "fields": json.dumps({f.name: {"description": f.description, "unit": f.unit} for f in self.fields})}


GENERIC_EVENTS = EventSchema(kinds=())
"""The schema of no world (a run without one): only the adapter's ``failure``."""

EARLIER_EVENTS = EventSchema(
    kinds=("action_start", "action_end", "goal_discovered", "goal_perceived", "error", "respawn", "object_introduced"),
    fields=tuple(EventField(name) for name in ("goal_angle", "field_position", "ee_x", "ee_y", "ee_z")),
)
"""What a world written before worlds gave a schema could report (dfc 0.1 fixed these kinds and fields for every
world), and the columns of a recording written then: a world without ``event_schema`` records with it."""


def schema_of(world: Any) -> EventSchema:
    """A world's ``event_schema``; ``EARLIER_EVENTS`` for a world written before worlds gave one."""
    schema = getattr(world, "event_schema", None)
    return schema if isinstance(schema, EventSchema) else EARLIER_EVENTS


def recorded_schema(dataset: Optional[Any]) -> EventSchema:
    """The schema a recording's ``/world/events`` was written with: from its attributes, or for a recording
    written before them, its columns and the kinds in its rows (in order of first appearance)."""
    if dataset is None:
        return GENERIC_EVENTS
    attrs = dataset.attrs
    names = [n for n in dataset.dtype.names if n not in CORE_COLUMNS]
    described = json.loads(attrs["fields"]) if "fields" in attrs else {}
    fields = tuple(EventField(n, **described.get(n, {})) for n in names)
    if "kinds" in attrs:
        kinds = tuple(json.loads(attrs["kinds"]))
    else:  # written before recordings stored the schema: the kinds of then, and any other its rows have
        seen = [k.decode() if isinstance(k, bytes) else str(k) for k in dataset["kind"][:]] if len(dataset) else []
        kinds = tuple(dict.fromkeys(EARLIER_EVENTS.kinds + tuple(seen)))
    return EventSchema(tuple(k for k in kinds if k not in ADAPTER_KINDS), fields)


__all__ = ["ADAPTER_KINDS", "CORE_COLUMNS", "EARLIER_EVENTS", "EventField", "EventSchema", "GENERIC_EVENTS", "WorldEvent", "recorded_schema", "schema_of"]
