"""The Cedar graph across groups: connections resolved to nodes, every output's shape, Cedar's slot checks.

A node is a step or a group connector: an input connector (Cedar's GroupSource, fed from the parent
group) or an output connector (GroupSink, fed from inside). Connectors pass their input through.
Shapes are inferred forwards (sources and dynamics declare theirs; gains and convolutions keep their
input's; projections compute Cedar's) and, for what has no input (plugin outputs of unknown plugins,
unconnected connectors), backwards from what reads it. Then Cedar's rules are checked: a field's inputs
match its size or are 0-D (broadcast), a Preshape's input matches it, peak detectors and IterativeBoost
inputs are 0-D, and every slot but a field's ``input`` and a Sum's ``terms`` takes one connection.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

from dfc.io.cedar_json import CedarImportError, Connection, Group, Step
from dfc.io.cedar_params import Params
from dfc.io.cedar_library import PENDING, pending_message, slice_needs
from dfc.io.cedar_steps import CLASSES, PLUGINS, field_outputs, is_plugin, projection_mapping

Shape = tuple[int, ...]
UNSUPPORTED_SLOTS: dict[tuple[str, str], str] = {}  # (class, input slot) -> why a connection into it is not importable


@dataclass(frozen=True)
class Node:
    group: str  # the group's path
    name: str
    role: str  # "step", "source" (input connector) or "sink" (output connector)


@dataclass(frozen=True)
class End:
    node: Node
    slot: str


@dataclass(frozen=True)
class Edge:
    source: End
    target: End
    connection: Connection


def _text(shape: Shape) -> str:
    return "0-D" if not shape else f"shape {list(shape)}"


class Graph:
    """All nodes and resolved edges of an architecture, with the shape of every output."""

    def __init__(self, root: Group):
        self.root = root
        self.groups = {g.path: g for g in root.walk()}
        self.steps: dict[Node, Step] = {}
        self.nodes: list[Node] = []
        for g in self.groups.values():
            for step in g.steps.values():
                node = Node(g.path, step.name, "step")
                self.steps[node] = step
                self.nodes.append(node)
            for name, is_input in g.connectors.items():
                self.nodes.append(Node(g.path, name, "source" if is_input else "sink"))
        self._check_classes()
        self.edges = [self._resolve(c) for g in self.groups.values() for c in g.connections]
        self.empty = {e for e in self.edges if self._carries_nothing(e.source.node, set())}
        self.shapes: dict[End, Shape] = {}
        self._infer()
        self._check()

    def _check_classes(self) -> None:
        """Every class the import cannot take yet, in one error: the file's to-do list."""
        pending: dict[str, list[str]] = {}
        unknown: dict[str, list[str]] = {}
        for step in self.steps.values():
            if is_plugin(step.cls) or step.cls in CLASSES:
                continue
            (pending if step.cls in PENDING else unknown).setdefault(step.cls, []).append(f"`{step.path}`")
        lines = [f"{', '.join(steps)}: {pending_message(cls)}" for cls, steps in pending.items()]
        lines += [f"{', '.join(steps)}: unknown step type `{cls}`" for cls, steps in unknown.items()]
        if lines:
            raise CedarImportError("\n  ".join(lines) + "\n  (see docs/import-cedar.md for the supported classes)")

    # ------------------------------------------------------------------------------------------
    def step_of(self, node: Node) -> Optional[Step]:
        return self.steps.get(node)

    def inputs(self, node: Node, slot: Optional[str] = None) -> list[Edge]:
        return [e for e in self.edges if e.target.node == node and (slot is None or e.target.slot == slot)]

    def outputs(self, node: Node) -> list[Edge]:
        return [e for e in self.edges if e.source.node == node]

    def in_shape(self, node: Node) -> Shape:
        """The common shape of a node's inputs (0-D inputs broadcast); () without inputs."""
        step = self.steps.get(node)
        slot = CLASSES[step.cls].shape_slot if step is not None and step.cls in CLASSES else None
        shapes = [self.shapes[e.source] for e in self.inputs(node, slot) if e.source in self.shapes]
        full = [s for s in shapes if s]
        return full[0] if full else ()

    def slot_shapes(self, node: Node) -> dict[str, list[Shape]]:
        """The shapes connected to each input slot of a node (connections that carry nothing left out)."""
        found: dict[str, list[Shape]] = {}
        for e in self.inputs(node):
            if e not in self.empty:
                found.setdefault(e.target.slot, []).append(self.shapes.get(e.source, ()))
        return found

    def shape(self, node: Node, slot: str) -> Shape:
        return self.shapes.get(End(node, slot), ())

    def _carries_nothing(self, node: Node, seen: set[Node]) -> bool:
        """An output connector fed by nothing inside its group (directly or through other such connectors)."""
        if node.role != "sink" or node in seen:
            return False
        seen.add(node)
        return all(self._carries_nothing(e.source.node, seen) for e in self.inputs(node))

    # ------------------------------------------------------------------------------------------
    def _resolve(self, conn: Connection) -> Edge:
        g = conn.group

        def fail(message: str) -> CedarImportError:
            return CedarImportError(f"{g.label}: connection `{conn.text}`: {message}")

        (s_el, s_slot), (t_el, t_slot) = conn.source, conn.target
        if s_el in g.steps:
            step = g.steps[s_el]
            outputs = _outputs(step)
            if outputs is not None and s_slot not in outputs:
                raise fail(f"`{s_el}` ({step.cls}) has no output slot `{s_slot}`; it has: {', '.join(outputs) or 'none'}")
            source = End(Node(g.path, s_el, "step"), s_slot)
        elif s_el in g.connectors:
            if not g.connectors[s_el] or s_slot != "output":
                raise fail(f"`{s_el}` is {'an output' if not g.connectors[s_el] else 'an input'} connector; a connection can start only at an input connector's `output`")
            source = End(Node(g.path, s_el, "source"), "output")
        elif s_el in g.groups:
            sub = g.groups[s_el]
            if sub.connectors.get(s_slot, True):
                raise fail(f"group `{sub.path}` has no output connector `{s_slot}`; it has: {', '.join(n for n, i in sub.connectors.items() if not i) or 'none'}")
            source = End(Node(sub.path, s_slot, "sink"), "output")
        else:
            raise fail(f"no element `{s_el}` in {g.label}")

        if t_el in g.steps:
            step = g.steps[t_el]
            if (step.cls, t_slot) in UNSUPPORTED_SLOTS:
                raise fail(f"`{t_el}`: {UNSUPPORTED_SLOTS[(step.cls, t_slot)]}")
            inputs = _inputs(step)
            if inputs is not None and t_slot not in inputs:
                raise fail(f"`{t_el}` ({step.cls}) has no input slot `{t_slot}`; it has: {', '.join(inputs) or 'none'}")
            target = End(Node(g.path, t_el, "step"), t_slot)
        elif t_el in g.connectors:
            if g.connectors[t_el] or t_slot != "input":
                raise fail(f"`{t_el}` is {'an input' if g.connectors[t_el] else 'an output'} connector; a connection can end only at an output connector's `input`")
            target = End(Node(g.path, t_el, "sink"), "input")
        elif t_el in g.groups:
            sub = g.groups[t_el]
            if not sub.connectors.get(t_slot, False):
                raise fail(f"group `{sub.path}` has no input connector `{t_slot}`; it has: {', '.join(n for n, i in sub.connectors.items() if i) or 'none'}")
            target = End(Node(sub.path, t_slot, "source"), "input")
        else:
            raise fail(f"no element `{t_el}` in {g.label}")
        return Edge(source, target, conn)

    # ------------------------------------------------------------------------------------------
    def _own_shapes(self, node: Node) -> Optional[dict[str, Shape]]:
        """Output shapes a node declares itself (sources, dynamics, the paper's plugins), else None."""
        step = self.steps.get(node)
        if step is None:
            return None
        if is_plugin(step.cls):
            plugin = PLUGINS.get(step.cls)
            return {slot: rule(Params(step)) for slot, rule in plugin.outputs.items()} if plugin else None
        cls = CLASSES[step.cls]
        if cls.shape is None:
            return None
        shape = cls.shape(Params(step))
        return {slot: shape for slot in _outputs(step) or ()}

    def _computed(self, node: Node) -> Optional[Shape]:
        """The output shape of a pass-through node once its inputs are known."""
        edges = self.inputs(node)
        if not edges or any(e.source not in self.shapes for e in edges):
            return None
        shape = self.in_shape(node)
        step = self.steps.get(node)
        if step is not None and CLASSES[step.cls].out_shape is not None:
            return CLASSES[step.cls].out_shape(Params(step), shape)  # type: ignore[misc]
        return shape

    def _infer(self) -> None:
        pending: list[Node] = []
        for node in self.nodes:
            own = self._own_shapes(node)
            if own is not None:
                self.shapes.update({End(node, slot): shape for slot, shape in own.items()})
                continue
            step = self.steps.get(node)
            if not self.inputs(node) or (step is not None and is_plugin(step.cls)):
                # Nothing tells its shape (an unconnected connector or step, a plugin not listed):
                # take the shape of the field or Preshape that reads it, else 0-D.
                readers = [s for s in (self._reader_shape(e) for e in self.outputs(node)) if s is not None]
                self._set(node, _widest(readers) if readers else ())
            else:
                pending.append(node)
        while pending:
            done = [node for node in pending if self._try(node)]
            if not done:
                names = ", ".join(f"`{n.group + '/' if n.group else ''}{n.name}`" for n in pending)
                raise CedarImportError(f"processing loop without a dynamic element (field, Preshape or plugin): {names}")
            pending = [n for n in pending if n not in done]

    def _try(self, node: Node) -> bool:
        shape = self._computed(node)
        if shape is not None:
            self._set(node, shape)
        return shape is not None

    def _set(self, node: Node, shape: Shape) -> None:
        step = self.steps.get(node)
        slots = {e.source.slot for e in self.outputs(node)}
        if step is not None and not is_plugin(step.cls):
            slots |= set(_outputs(step) or ())
        for slot in slots or {"output"}:
            self.shapes.setdefault(End(node, slot), shape)

    def _reader_shape(self, edge: Edge, seen: Optional[set[Node]] = None) -> Optional[Shape]:
        """The shape a reader needs: a field's or Preshape's own; through shape-keeping steps (gains, sums,
        products, convolutions, transfer functions, flips, thresholds, normalizations, mean removals) what their
        readers need; a Resize's input takes its output size (any input size is valid there, so the one that makes
        it the identity is chosen); a MatrixSlice's the smallest it cuts as written (``slice_needs``)."""
        node = edge.target.node
        step = self.steps.get(node)
        seen = seen if seen is not None else set()
        if step is None or is_plugin(step.cls) or node in seen:
            return None
        seen.add(node)
        cls = CLASSES[step.cls]
        if cls.input_shape is not None:
            return cls.input_shape(Params(step))
        if cls.kind in ("field", "memory_trace") and edge.target.slot == "input":
            return cls.shape(Params(step))  # type: ignore[misc]
        if cls.kind == "convolution" and edge.target.slot == "kernel":
            return None  # any kernel size is valid
        if cls.kind in ("gain", "sum", "product", "convolution", "transfer_function", "flip", "threshold", "normalization", "remove_mean"):
            return next((s for s in (self._reader_shape(e, seen) for e in self.outputs(node)) if s is not None), None)
        if cls.kind == "matrix_slice":
            return slice_needs(Params(step))
        if cls.kind == "projection":
            return self._projection_needs(step, seen)
        if cls.kind == "resize":
            sizes = [int(s) for s in Params(step).vector("output size", [])]
            return tuple(sizes) if 1 <= len(sizes) <= 3 and all(s >= 1 for s in sizes) else None
        return None

    def _projection_needs(self, step: Step, seen: set[Node]) -> Optional[Shape]:
        """A Projection's input: one dimension per `dimension mapping` entry; a mapped one the size Cedar saved
        in `output dimension sizes` (else what the projection's readers need, else 1), a dropped one 1 (any size
        is valid there)."""
        p = Params(step)
        mapping = projection_mapping(p)
        node = Node(step.group.path, step.name, "step")
        needed = next((s for s in (self._reader_shape(e, seen) for e in self.outputs(node)) if s is not None), ())
        saved = p.vector("output dimension sizes", [])
        sizes = []
        for m in mapping:
            if m == "drop":
                sizes.append(1)
            elif m < len(saved) and saved[m] >= 1 and float(saved[m]).is_integer():
                sizes.append(int(saved[m]))
            else:
                sizes.append(needed[m] if m < len(needed) else 1)
        return tuple(sizes)

    # ------------------------------------------------------------------------------------------
    def _check(self) -> None:
        for node, step in self.steps.items():
            if is_plugin(step.cls):
                continue
            cls = CLASSES[step.cls]
            for slot in cls.inputs:
                edges = [e for e in self.inputs(node, slot) if e not in self.empty]
                if len(edges) > 1 and slot not in cls.multi:
                    sources = ", ".join(f"`{e.connection.text}`" for e in edges)
                    raise Params(step).error(f"input slot `{slot}` takes one connection, it has {len(edges)}: {sources}")
                for edge in edges:
                    self._check_shape(step, slot, self.shapes.get(edge.source, ()), edge)
        for node in self.nodes:
            edges = [e for e in self.inputs(node) if e not in self.empty]
            if node.role != "step" and len(edges) > 1:
                sources = ", ".join(f"`{e.connection.text}`" for e in edges)
                raise CedarImportError(f"connector `{node.group}/{node.name}` takes one connection, it has {len(edges)}: {sources}")

    def _check_shape(self, step: Step, slot: str, given: Shape, edge: Edge) -> None:
        cls = CLASSES[step.cls]
        own = cls.shape(Params(step)) if cls.shape else None
        source = edge.connection.text
        if cls.kind == "field" and given and given != own:
            raise Params(step).error(f"size mismatch: `{source}` gives {_text(given)} but the field has {_text(own or ())} (only equal sizes or 0-D inputs add)")
        if cls.kind == "memory_trace" and slot == "input" and given != own:
            raise Params(step).error(f"size mismatch: `{source}` gives {_text(given)} but the Preshape has {_text(own or ())}")
        if (cls.kind == "memory_trace" and slot == "peak detector" or cls.kind in ("iterative_boost", "scalars_to_vector")) and given:
            raise Params(step).error(f"`{slot}` must be 0-D; `{source}` gives {_text(given)}")
        if cls.kind in ("sum", "product"):
            full = {s for s in (self.shapes.get(e.source, ()) for e in self.inputs(edge.target.node)) if s}
            if len(full) > 1:
                raise Params(step).error(f"size mismatch: the terms have shapes {sorted(list(s) for s in full)}")


def _widest(shapes: list[Shape]) -> Shape:
    """The shape that serves every reader: the first, or, when all have one dimensionality (several slices of one
    input), the largest size per dimension."""
    if len({len(s) for s in shapes}) != 1:
        return shapes[0]
    return tuple(max(sizes) for sizes in zip(*shapes))


def _outputs(step: Step) -> Optional[tuple[str, ...]]:
    """The output slots of a step; None for a plugin not listed (any slot its connections use)."""
    if is_plugin(step.cls):
        plugin = PLUGINS.get(step.cls)
        return tuple(plugin.outputs) if plugin else None
    if step.cls == "cedar.dynamics.NeuralField":
        return tuple(field_outputs(Params(step)))
    return tuple(CLASSES[step.cls].outputs)


def _inputs(step: Step) -> Optional[tuple[str, ...]]:
    if is_plugin(step.cls):
        plugin = PLUGINS.get(step.cls)
        return plugin.inputs if plugin else None
    return tuple(CLASSES[step.cls].inputs)
