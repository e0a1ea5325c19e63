"""Buffer layout: where every state, output and input sum of the compiled architecture lives.

Fields of equal shape are stacked into one (B, k, *shape) array per quantity (activation ``U``, output
``F``, input sum ``S``, Euler scratch ``D``), so the sigmoid and the Euler update of all of them are a
handful of NumPy calls; each field's own arrays are views ``U[:, i]``. 0-D nodes stack into (B, k).
Within a stack, fields are ordered by transfer-function kind so each kind is one contiguous slice.
Everything else gets its own (B, *shape) buffer. Names are valid Python identifiers derived from paths.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

from dfc.graph.network import Network, Node
from dfc.ir.ops import Buffer, Role
from dfc.lang.kinds import KINDS

SIGMOID_ORDER = ("abs", "exp", "heaviside", "relu", "semilinear", "linear")


def identifier(text: str) -> str:
    """``habituation.visual_memory`` -> ``habituation__visual_memory``; any other run of symbols -> ``_``."""
    ident = re.sub(r"[^0-9A-Za-z_]+", "_", text.replace(".", "__")).strip("_")
    return ident if ident and not ident[0].isdigit() else f"n_{ident}"


@dataclass
class FieldGroup:
    """Fields of one shape, stacked."""

    name: str
    shape: tuple[int, ...]
    members: list[Node]
    ranges: list[tuple[str, int, int]] = field(default_factory=list)  # (sigmoid kind, start, stop)

    @property
    def k(self) -> int:
        return len(self.members)

    def index(self, node_id: str) -> int:
        return [m.id for m in self.members].index(node_id)


@dataclass
class Layout:
    network: Network
    batch: int
    dtype: np.dtype
    buffers: dict[str, Buffer] = field(default_factory=dict)
    views: dict[str, tuple[str, str]] = field(default_factory=dict)  # name -> (base, index expression)
    groups: list[FieldGroup] = field(default_factory=list)
    group_of: dict[str, FieldGroup] = field(default_factory=dict)
    names: dict[str, str] = field(default_factory=dict)  # node id -> identifier

    def full(self, shape: tuple[int, ...]) -> tuple[int, ...]:
        return (self.batch,) + tuple(shape)

    def add(self, name: str, shape: tuple[int, ...], role: str, description: str = "", zeroed: bool = True, boolean: bool = False) -> str:
        if name in self.buffers:
            raise ValueError(f"buffer {name} defined twice")
        self.buffers[name] = Buffer(self.full(shape), Role(role), description, zeroed, boolean)
        return name

    def ident(self, node: Node) -> str:
        return self.names[node.id]


def _range_key(node: Node) -> tuple[int, bool]:
    """Fields sharing one sigmoid statement: same kind (and, for abs, both with or without a slope)."""
    sig = node.spec.sigmoid
    return SIGMOID_ORDER.index(sig.kind), sig.kind == "abs" and sig.beta == 0


def build_layout(network: Network, batch: int, dtype: np.dtype) -> Layout:
    layout = Layout(network, batch, np.dtype(dtype))
    used: set[str] = set()
    for node in network.nodes.values():
        base = identifier(node.id if node.element is not None else node.id.replace("->", "to"))
        name = base
        i = 2
        while name in used:
            name = f"{base}_{i}"
            i += 1
        used.add(name)
        layout.names[node.id] = name

    fields = [n for n in network.nodes.values() if n.kind == "field"]
    by_shape: dict[tuple[int, ...], list[Node]] = {}
    for node in fields:
        by_shape.setdefault(node.shape, []).append(node)
    for g, (shape, members) in enumerate(sorted(by_shape.items(), key=lambda kv: (len(kv[0]), kv[0]))):
        members.sort(key=lambda n: (_range_key(n), n.id))
        name = f"g{g}"
        group = FieldGroup(name, shape, members)
        start = 0
        for i, node in enumerate(members + [None]):  # type: ignore[list-item]
            if i > 0 and (node is None or _range_key(node) != _range_key(members[start])):
                group.ranges.append((members[start].spec.sigmoid.kind, start, i))
                start = i
        stacked = (group.k,) + shape
        desc = ", ".join(m.id for m in members)
        layout.add(f"U_{name}", stacked, "state", f"activation u of {desc}")
        layout.add(f"F_{name}", stacked, "output", "output f(u)")
        layout.add(f"S_{name}", stacked, "input", "drive: h + couplings + lateral + global inhibition + noise")
        layout.add(f"T_{name}", stacked, "scratch", "sigmoid and Euler scratch", zeroed=False)
        layout.groups.append(group)
        for i, node in enumerate(members):
            layout.group_of[node.id] = group
            ident = layout.ident(node)
            layout.views[f"u_{ident}"] = (f"U_{name}", f"[:, {i}]")
            layout.views[f"f_{ident}"] = (f"F_{name}", f"[:, {i}]")
            layout.views[f"s_{ident}"] = (f"S_{name}", f"[:, {i}]")
    return layout


def read_locations(layout: Layout) -> dict[tuple[str, str], str]:
    """(node id, output) -> the buffer or view name holding it (for probes, ports, checkpoints)."""
    out: dict[tuple[str, str], str] = {}
    for node in layout.network.nodes.values():
        ident = layout.ident(node)
        if node.kind == "field":
            out[(node.id, "activation")] = f"u_{ident}"
            out[(node.id, "sigmoid")] = f"f_{ident}"
            out[(node.id, "input")] = f"s_{ident}"
        elif node.kind in KINDS and KINDS[node.kind].state == ("activation",):  # a trace, a boost: its state v
            out[(node.id, "activation")] = f"v_{ident}"
        elif node.kind == "hebbian":
            out[(node.id, "weights")] = f"W_{ident}"
            out[(node.id, "to_pre")] = f"o_{ident}_to_pre"
            out[(node.id, "to_post")] = f"o_{ident}_to_post"
        else:
            out[(node.id, "output")] = f"o_{ident}"
    return out


__all__ = ["Buffer", "FieldGroup", "Layout", "build_layout", "identifier", "read_locations"]

