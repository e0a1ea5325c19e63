"""Read Cedar's architecture JSON ("format 1") into a tree of groups, steps, connectors and connections.

The file is JSON whose objects repeat keys (every NeuralField of a group sits under the same key
``"cedar.dynamics.NeuralField"`` of ``steps``; several kernels under one ``lateral kernels``), so it is
parsed with ``object_pairs_hook`` into ``Obj``: the pairs in file order, duplicates kept. Values are
strings (``"100"``, ``"true"``, ``"0.02 s"``), vectors are lists of strings, an empty vector is ``""``.

A connection ``{"source": "A.slot", "target": "B.slot"}`` names elements local to the group it is written
in; the element is everything before the first ``.``. ``B`` may be a subgroup, whose slot is then one of
its connectors (``Habbit.external input 28``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator, Optional

from dfc.io.jsontext import parse_json_text, read_json


class CedarImportError(ValueError):
    """A Cedar file that cannot be imported; the message names the element and says why."""


class Obj:
    """A JSON object: its (key, value) pairs in file order, duplicate keys kept."""

    def __init__(self, pairs: list[tuple[str, Any]]):
        self.pairs = pairs

    def get(self, key: str, default: Any = None) -> Any:
        for k, v in self.pairs:
            if k == key:
                return v
        return default

    def __contains__(self, key: str) -> bool:
        return any(k == key for k, _ in self.pairs)

    def items(self) -> Iterator[tuple[str, Any]]:
        return iter(self.pairs)


def items_of(value: Any) -> list[tuple[str, Any]]:
    """The pairs of an object; ``""`` (Cedar's empty value) and a missing value give none."""
    return list(value.items()) if isinstance(value, Obj) else []


@dataclass
class Step:
    """One Cedar element: its class id, name and parameter object."""

    cls: str
    name: str
    params: Obj
    group: "Group"

    @property
    def path(self) -> str:
        return f"{self.group.path}/{self.name}" if self.group.path else self.name


@dataclass(eq=False)
class Connection:
    """One connection as written in ``group``: (element, slot) -> (element, slot), names local to it."""

    source: tuple[str, str]
    target: tuple[str, str]
    group: "Group"

    @property
    def text(self) -> str:
        return f"{self.source[0]}.{self.source[1]} -> {self.target[0]}.{self.target[1]}"


@dataclass
class Trigger:
    cls: str
    name: str
    params: Obj
    listeners: list[str]
    group: "Group"


@dataclass
class Group:
    """A Cedar group (the root is the unnamed group, path ``""``)."""

    name: str
    path: str
    parent: Optional["Group"] = None
    steps: dict[str, Step] = field(default_factory=dict)
    groups: dict[str, "Group"] = field(default_factory=dict)
    connectors: dict[str, bool] = field(default_factory=dict)  # name -> True for an input connector
    connections: list[Connection] = field(default_factory=list)
    triggers: list[Trigger] = field(default_factory=list)
    extras: list[str] = field(default_factory=list)  # parts of the file with no dfc counterpart, for the report

    @property
    def label(self) -> str:
        return f"group `{self.path}`" if self.path else "the root group"

    def walk(self) -> Iterator["Group"]:
        yield self
        for sub in self.groups.values():
            yield from sub.walk()


def parse_json(text: str, where: str) -> Any:
    """JSON with duplicate keys kept (``Obj``); a syntax error (e.g. a truncated file) names the spot."""
    return parse_json_text(text, where, CedarImportError, object_pairs_hook=Obj)


def read_architecture(path: Path) -> Group:
    """Parse a Cedar architecture file into its root ``Group``."""
    doc = read_json(path, CedarImportError, object_pairs_hook=Obj)
    if not isinstance(doc, Obj):
        raise CedarImportError(f"{path}: a Cedar architecture is a JSON object with `steps`, `connections`, ...")
    meta = doc.get("meta")
    fmt = meta.get("format") if isinstance(meta, Obj) else None
    if fmt is not None and str(fmt) != "1":
        raise CedarImportError(f"{path}: Cedar file format {fmt} is not supported (only format 1)")
    if fmt is None and "steps" not in doc:
        raise CedarImportError(f"{path}: no `meta.format` and no `steps`: this is not a Cedar architecture file")
    return _group(doc, "", "", None)


def _group(doc: Obj, name: str, path: str, parent: Optional[Group]) -> Group:
    group = Group(name=name, path=path, parent=parent)
    linked = doc.get("linked file")
    if isinstance(linked, str) and linked and not items_of(doc.get("steps")) and not items_of(doc.get("groups")):
        # Cedar saves a linked group as a reference: its steps live in the other file
        raise CedarImportError(f"{group.label}: a group linked from `{linked}` (group `{doc.get('linked group name', name)}` there), whose "
                               "steps are not in this file: unlink it in Cedar (the group's context menu) and save, or import the linked file")
    for cls, params in items_of(doc.get("steps")):
        if not isinstance(params, Obj) or not isinstance(params.get("name"), str):
            raise CedarImportError(f"{group.label}: a `{cls}` step has no `name`")
        step = Step(cls, params.get("name"), params, group)
        if "." in step.name:
            raise CedarImportError(f"{group.label}: element name `{step.name}` contains a `.`, which Cedar connections cannot address")
        if step.name in group.steps:
            raise CedarImportError(f"{group.label}: two elements are named `{step.name}`")
        group.steps[step.name] = step
    for conn_name, flag in items_of(doc.get("connectors")):
        group.connectors[conn_name] = str(flag).strip().lower() == "true"
    subgroups = doc.get("groups") if "groups" in doc else doc.get("networks")
    for sub_name, sub in items_of(subgroups):
        if not isinstance(sub, Obj):
            raise CedarImportError(f"{group.label}: subgroup `{sub_name}` is not an object")
        if sub_name in group.steps or sub_name in group.groups:
            raise CedarImportError(f"{group.label}: the name `{sub_name}` is used twice")
        group.groups[sub_name] = _group(sub, sub_name, f"{path}/{sub_name}" if path else sub_name, group)
    connections = doc.get("connections") or []
    if not isinstance(connections, list):
        raise CedarImportError(f"{group.label}: `connections` must be a list")
    for item in connections:
        group.connections.append(_connection(item, group))
    for cls, params in items_of(doc.get("triggers")):
        if not isinstance(params, Obj):
            raise CedarImportError(f"{group.label}: trigger `{cls}` is not an object")
        listeners = params.get("listeners")
        group.triggers.append(
            Trigger(cls, str(params.get("name", cls)), params, [str(x) for x in listeners] if isinstance(listeners, list) else [], group)
        )
    for item in doc.get("scripts") or []:
        kind = item.get("type", "?") if isinstance(item, Obj) else "?"
        group.extras.append(f"script `{kind}` not imported (Cedar scripts run C++/Python code; the paper's InitRos starts the ROS node, which dfc replaces by ports)")
    for key in ("parameter links", "records"):
        if items_of(doc.get(key)) or (isinstance(doc.get(key), list) and doc.get(key)):
            group.extras.append(f"`{key}` of {group.label} not imported (no numerical effect on the saved parameter values)")
    return group


def _connection(item: Any, group: Group) -> Connection:
    if not isinstance(item, Obj) or not isinstance(item.get("source"), str) or not isinstance(item.get("target"), str):
        raise CedarImportError(f"{group.label}: a connection needs `source` and `target` strings, got {_short(item)}")
    ends = []
    for role in ("source", "target"):
        text = item.get(role)
        element, dot, slot = text.partition(".")
        if not dot or not element or not slot:
            raise CedarImportError(f"{group.label}: connection {role} `{text}` is not `element.slot`")
        ends.append((element, slot))
    return Connection(ends[0], ends[1], group)


def _short(item: Any) -> str:
    if isinstance(item, Obj):
        return "{" + ", ".join(f"{k}: {v!r}" for k, v in item.items()) + "}"
    return repr(item)
