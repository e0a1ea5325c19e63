"""The resolved graph: every element and every coupling step as a node with a known output shape.

    build_network(architecture) -> Network

Coupling pipelines are desugared into processing nodes (``stim -> u#1`` for the first step of that
coupling), so the compiler sees one uniform graph of sources, processing steps and dynamic elements.
Shapes are inferred in topological order over the processing nodes and checked at every input slot:
an input must have the slot's shape, or be 0-D (it then broadcasts to every cell, as in Cedar).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import networkx as nx

from dfc.graph.checks import check_dead_ends, check_kernels, check_single_inputs, check_stability
from dfc.graph.nodes import Node, Shape, Signal
from dfc.lang.diagnostics import DiagnosticError, Diagnostics
from dfc.lang.kinds import KINDS, slot_shape
from dfc.lang.model import Architecture, Element, Step
from dfc.semantics.cedar.convolution_input import fold_fails
from dfc.semantics.cedar.slicing import slice_range


@dataclass
class Network:
    architecture: Architecture
    nodes: dict[str, Node]
    order: list[str]  # processing nodes (and sources, ports) in evaluation order
    graph: nx.DiGraph

    @property
    def dt_ms(self) -> float:
        return self.architecture.dt_ms



def _is_gate(node: Node, upstream: str) -> bool:
    return any(sig.node == upstream for sig in node.inputs.get("gate", []))


def _declared_shape(element: Element) -> Optional[Shape]:
    shape = getattr(element.spec, "shape", None)
    return tuple(shape) if shape is not None else None


def _slot_shape(node: Node, slot: str) -> Optional[Shape]:
    """The shape a slot expects (``dfc.lang.kinds.slot_shape``); None for processing inputs (inferred) and gates."""
    return slot_shape(node.kind, node.spec, node.shape, slot)


def build_network(architecture: Architecture, diagnostics: Optional[Diagnostics] = None) -> Network:
    """Desugar, infer shapes, order and check. Raises ``DiagnosticError`` with every error found."""
    diag = diagnostics if diagnostics is not None else Diagnostics()
    nodes: dict[str, Node] = {}
    for path, element in architecture.elements.items():
        nodes[path] = Node(
            id=path,
            kind=element.kind,
            spec=element.spec,
            location=element.location,
            inputs={slot: [] for slot in element.slots},
            shape=_declared_shape(element) or (),
            element=element,
            starts_silent=getattr(element.spec, "starts_silent", False),
            label=path,
        )
    for conn in architecture.connections:
        upstream = Signal(conn.source, conn.output, conn.location)
        # a coupling that starts silent needs a node to hold its silence: an identity gain if it has no steps
        steps = conn.steps if conn.steps or not conn.starts_silent else (Step("gain", 1.0),)
        for i, step in enumerate(steps, start=1):
            sid = f"{conn.label}#{i}" if len(steps) > 1 else f"{conn.label}#"
            while sid in nodes:
                sid += "'"
            nodes[sid] = Node(sid, step.op, step, conn.location, {"input": [upstream]}, label=f"{conn.label} ({step.label()})", starts_silent=conn.starts_silent and i == 1)
            upstream = Signal(sid, "output", conn.location)
        nodes[conn.target].inputs[conn.slot].append(upstream)

    graph = nx.DiGraph()
    graph.add_nodes_from(nodes)
    for node in nodes.values():
        for sigs in node.inputs.values():
            for sig in sigs:
                graph.add_edge(sig.node, node.id)

    # Dynamic elements break the flow within a step: their outputs come from the state.
    flow = graph.copy()
    flow.remove_edges_from([(u, v) for u, v in graph.edges if not nodes[v].in_flow or (nodes[v].kind == "hebbian" and _is_gate(nodes[v], u))])
    while not nx.is_directed_acyclic_graph(flow):
        cycle = nx.find_cycle(flow)
        names = " -> ".join([u for u, _ in cycle] + [cycle[0][0]])
        diag.error(
            f"algebraic loop: {names} has no field, memory trace or other dynamic element in it",
            nodes[cycle[0][1]].location,
            hint="every loop must pass through an element with dynamics; otherwise its value is undefined within a step",
            code="algebraic-loop",
        )
        flow.remove_edge(*cycle[0][:2])
    order = [n for n in nx.topological_sort(flow) if nodes[n].in_flow]

    _infer_shapes(nodes, order, diag)
    for node in nodes.values():
        if node.kind == "scalars_to_vector":
            _check_entries(node, diag)
    for node in nodes.values():
        if node.kind in KINDS and KINDS[node.kind].slot_rules:  # slots that expect a fixed shape
            _check_slots(node, nodes, diag)
    check_kernels(nodes, diag)
    check_single_inputs(nodes, diag)
    check_stability(architecture, diag)
    check_dead_ends(nodes, diag)
    diag.raise_if_errors()
    return Network(architecture, nodes, order, graph)


def _shape_text(shape: Shape) -> str:
    return "a 0-D node" if not shape else f"shape {list(shape)}"


def _signal_shape(sig: Signal, nodes: dict[str, Node]) -> Shape:
    return nodes[sig.node].output_shape(sig.output)


def _common_shape(node: Node, nodes: dict[str, Node], diag: Diagnostics) -> Optional[Shape]:
    shapes = [(sig, _signal_shape(sig, nodes)) for sigs in node.inputs.values() for sig in sigs]
    full = [s for _, s in shapes if s]
    if not shapes:
        return ()
    ref = full[0] if full else ()
    for sig, shape in shapes:
        if shape and shape != ref:
            diag.error(
                f"`{node.label}` combines inputs of {_shape_text(ref)} and {_shape_text(shape)} (from `{sig.node}`)",
                sig.location,
                hint="pointwise steps need equal shapes (or 0-D inputs, which broadcast); add a projection",
                code="shape",
            )
            return None
    return ref


def _infer_shapes(nodes: dict[str, Node], order: list[str], diag: Diagnostics) -> None:
    for nid in order:
        node = nodes[nid]
        if node.kind in ("gauss_input", "box_input", "const_vector", "spatial_template", "scalars_to_vector", "boost", "input_port", "output_port", "hebbian"):
            continue
        if node.kind == "resize":
            _check_resize(node, nodes, diag)
            continue  # its shape is declared
        if not any(node.inputs.values()):
            if node.element is not None:
                diag.warning(f"`{node.id}` has no inputs; its output is 0", node.location, code="unconnected")
            declared = getattr(node.spec, "shape", None) if node.element is not None else None
            node.shape = tuple(declared) if declared is not None else ()
            continue
        if node.kind == "rate_to_space_code":
            node.shape = _space_code_shape(node, nodes, diag)
            continue
        incoming = _kernel_convolution_shape(node, nodes, diag) if node.kind == "kernel_convolution" else _common_shape(node, nodes, diag)
        if incoming is None:
            node.shape = ()
            continue
        if isinstance(node.spec, Step):
            step = node.spec
            node.shape = _projection_shape(node, incoming, step.projection.mapping, step.projection.shape, nodes, diag) if step.op == "projection" else incoming
        elif node.kind == "projection":
            node.shape = _projection_shape(node, incoming, node.spec.mapping, node.spec.shape, nodes, diag)
        else:
            node.shape = incoming
        if node.kind == "flip":
            _check_flip(node, diag)
        elif node.kind == "matrix_slice":
            node.shape = _slice_shape(node, diag)
        elif node.kind == "norm":
            node.shape = _norm_shape(node, diag)
        elif node.kind == "normalization" and node.spec.along is not None and node.spec.along >= len(node.shape):
            diag.error(
                f"`{node.label}` normalises along dimension {node.spec.along}, but its input has {_shape_text(node.shape)}",
                node.location,
                hint="dimensions are numbered from 0; leave `along` out to normalise the whole input",
                code="shape",
            )
        declared = getattr(node.spec, "shape", None) if not isinstance(node.spec, Step) else None
        if declared is not None and node.kind != "projection" and tuple(declared) != node.shape:
            diag.error(
                f"`{node.label}` is declared with shape {list(declared)} but its input gives {_shape_text(node.shape)}",
                node.location,
                code="shape",
            )


def _check_resize(node: Node, nodes: dict[str, Node], diag: Diagnostics) -> None:
    """A resize changes the number of cells, not of dimensions; its inputs (summed) share one shape."""
    if _common_shape(node, nodes, diag) is None:
        return
    for sig in node.inputs["input"]:
        given = _signal_shape(sig, nodes)
        if len(given) != len(node.shape):
            diag.error(
                f"`{node.label}` resizes to {_shape_text(node.shape)}, but `{sig.node}` gives {_shape_text(given)}: a resize keeps the number of dimensions",
                sig.location,
                hint="change the number of dimensions with a projection before or after the resize",
                code="shape",
            )


def _kernel_convolution_shape(node: Node, nodes: dict[str, Node], diag: Diagnostics) -> Optional[Shape]:
    """A convolution by an input kernel keeps its input's shape (its `input` couplings summed: one shape); the
    kernel (its own slot, checked against ``kernel_shape``) is 0-D or has the input's dimensionality, 1-D or 2-D."""
    shapes = {_signal_shape(sig, nodes) for sig in node.inputs.get("input", [])} - {()}
    if len(shapes) > 1:
        diag.error(f"`{node.label}` sums inputs of shapes {sorted(list(s) for s in shapes)}", node.location, hint="give it one shape (add a projection)", code="shape")
        return None
    shape = next(iter(shapes), ())
    if node.spec.kernel_shape and len(shape) != len(node.spec.kernel_shape):
        diag.error(
            f"`{node.label}` convolves {_shape_text(shape)} by a kernel of shape {list(node.spec.kernel_shape)}: the kernel has the input's dimensionality",
            node.location,
            hint=f"give `kernel_shape` {len(shape)} size(s)" if 1 <= len(shape) <= 2 else "convolve a 1-D or 2-D input",
            code="shape",
        )
        return None
    if node.spec.border == "cyclic" and node.spec.kernel_shape and fold_fails(shape, node.spec.kernel_shape):
        diag.error(
            f"`{node.label}`: a cyclic kernel of shape {list(node.spec.kernel_shape)} on {_shape_text(shape)} is longer than the input along one axis and"
            " 2 or more cells shorter along the other; Cedar folds the first and fails on the second (an OpenCV range error)",
            node.location,
            hint="use another border, or a kernel that is within one cell of the input's size along the shorter axis",
            code="shape",
        )
        return None
    return shape


def _check_flip(node: Node, diag: Diagnostics) -> None:
    """A flip reverses a 1-D to 3-D input (as Cedar's Flip); ``flipped`` has one value, or one per dimension."""
    n = len(node.spec.flipped)
    if not 1 <= len(node.shape) <= 3 or n not in (1, len(node.shape)):
        diag.error(
            f"`{node.label}` has {n} `flipped` value(s) for an input of {_shape_text(node.shape)}",
            node.location,
            hint="give one value, or one per dimension of a 1-D to 3-D input (a 0-D input has nothing to flip)",
            code="shape",
        )


def _space_code_shape(node: Node, nodes: dict[str, Node], diag: Diagnostics) -> Shape:
    """A rate-to-space code adds a dimension of `bins` cells to its one 1-D or 2-D `input` (its `values` are checked
    against the input by the slot rule)."""
    sigs = node.inputs["input"]
    given = _signal_shape(sigs[0], nodes) if len(sigs) == 1 else None
    if given is None or not 1 <= len(given) <= 2:
        diag.error(
            f"`{node.label}` needs one 1-D or 2-D `input` coupling (the bin map); it has {len(sigs)}" + (f", of {_shape_text(given)}" if given is not None else ""),
            node.location,
            hint="couple one 1-D or 2-D element into `input` (sum several first)",
            code="shape",
        )
        return ()
    shape = tuple(given) + (node.spec.bins,)
    declared = node.spec.shape
    if declared is not None and tuple(declared) != shape:
        diag.error(f"`{node.label}` is declared with shape {list(declared)} but its input and bins give {list(shape)}", node.location, code="shape")
    return shape


def _check_entries(node: Node, diag: Diagnostics) -> None:
    """A scalars_to_vector of `size` cells reads slots scalar_0 .. scalar_<size - 1> only."""
    for slot, sigs in node.inputs.items():
        if sigs and int(slot.rsplit("_", 1)[1]) >= node.spec.size:
            diag.error(
                f"`{node.label}` has {node.spec.size} cell(s), but `{sigs[0].node}` couples into its slot `{slot}`",
                sigs[0].location,
                hint=f"its slots are scalar_0 .. scalar_{node.spec.size - 1}; raise `size` or pick another slot",
                code="slot",
            )


def _one_input(node: Node, diag: Diagnostics, what: str, cedar: str, fix: str) -> bool:
    """Whether a step that reads its input's own shape (a slice, a norm) has one input coupling; else an error."""
    if len(node.inputs["input"]) <= 1:
        return True
    diag.error(
        f"`{node.label}` has {len(node.inputs['input'])} input couplings; {what} takes one (as Cedar's {cedar})",
        node.location,
        hint=f"sum the inputs first (kind: sum) and {fix}",
        code="shape",
    )
    return False


def _norm_shape(node: Node, diag: Diagnostics) -> Shape:
    """A norm is 0-D, of one input coupling (as Cedar's Norm)."""
    _one_input(node, diag, "a norm", "Norm", "take the norm of the sum")
    return ()


def _slice_shape(node: Node, diag: Diagnostics) -> Shape:
    """A matrix slice cuts each of its input's dimensions (1-D to 3-D), one `lower` and `upper` per dimension."""
    spec, incoming = node.spec, node.shape
    if not _one_input(node, diag, "a matrix slice", "MatrixSlice", "slice the sum"):
        return incoming
    if not incoming or len(spec.lower) != len(incoming):
        diag.error(
            f"`{node.label}` has {len(spec.lower)} `lower`/`upper` value(s) for an input of {_shape_text(incoming)}",
            node.location,
            hint="give one `lower` and one `upper` per dimension of a 1-D to 3-D input (a 0-D input has nothing to slice)",
            code="shape",
        )
        return incoming
    ranges = [slice_range(n, lo, up, spec.anchor.capitalize()) for n, lo, up in zip(incoming, spec.lower, spec.upper)]
    if any(end <= start for start, end in ranges):
        diag.error(
            f"`{node.label}` cuts no cells out of its input of {_shape_text(incoming)}: the ranges are {[list(r) for r in ranges]}",
            node.location,
            hint="a range that starts at or beyond a dimension's size is empty; take `lower` below the input's size",
            code="shape",
        )
        return incoming
    sizes = tuple(end - start for start, end in ranges)
    return tuple(n for n in sizes if n != 1) if spec.squeeze else sizes


def _target_shape_of(node: Node, nodes: dict[str, Node]) -> Optional[Shape]:
    """For a step of a coupling: the shape its target slot expects, looking through the shape-keeping
    steps (gains, kernels) that follow it on the same coupling."""
    for other in nodes.values():
        for slot, sigs in other.inputs.items():
            if any(s.node == node.id for s in sigs):
                if isinstance(other.spec, Step) and other.spec.op in ("gain", "kernel"):
                    return _target_shape_of(other, nodes)
                return _slot_shape(other, slot)
    return None


def _projection_shape(node: Node, incoming: Shape, mapping: list, declared: Optional[list], nodes: dict[str, Node], diag: Diagnostics) -> Shape:
    if len(mapping) != len(incoming):
        diag.error(
            f"`{node.label}`: the projection mapping has {len(mapping)} entries but its input has {len(incoming)} dimension(s)",
            node.location,
            hint=f"give one entry per input dimension (an output dimension index or `drop`), e.g. mapping: {['drop'] * len(incoming)}",
            code="projection",
        )
        return ()
    kept = [(i, m) for i, m in enumerate(mapping) if m != "drop"]
    targets = [m for _, m in kept]
    if len(set(targets)) != len(targets):
        diag.error(f"`{node.label}`: two input dimensions map to the same output dimension", node.location, code="projection")
        return ()
    wanted = tuple(declared) if declared is not None else (_target_shape_of(node, nodes) if isinstance(node.spec, Step) else None)
    ndim = len(wanted) if wanted is not None else (max(targets) + 1 if targets else 0)
    if any(m >= ndim for m in targets):
        diag.error(
            f"`{node.label}`: the mapping sends a dimension to output dimension {max(targets)}, but the output has {ndim} dimension(s)",
            node.location,
            hint="output dimensions are numbered from 0",
            code="projection",
        )
        return ()
    shape: list[Optional[int]] = [None] * ndim
    for i, m in kept:
        shape[m] = incoming[i]
    if wanted is not None:
        for d, size in enumerate(wanted):
            if shape[d] is not None and shape[d] != size:
                diag.error(
                    f"`{node.label}`: output dimension {d} has {size} cells but input dimension {kept[[m for _, m in kept].index(d)][0]} has {shape[d]}",
                    node.location,
                    hint="a mapped dimension keeps its size; resize it first if needed",
                    code="projection",
                )
                return ()
        return tuple(wanted)
    if any(s is None for s in shape):
        diag.error(
            f"`{node.label}`: the projection creates new dimensions; give the output `shape`",
            node.location,
            hint="e.g. shape: [100, 100]",
            code="projection",
        )
        return ()
    return tuple(int(s) for s in shape)  # type: ignore[arg-type]


def _check_slots(node: Node, nodes: dict[str, Node], diag: Diagnostics) -> None:
    for slot, sigs in node.inputs.items():
        expected = _slot_shape(node, slot)
        for sig in sigs:
            given = _signal_shape(sig, nodes)
            if not given:
                continue  # 0-D broadcasts
            if slot == "gate" and expected is None:
                if given != node.shape:
                    diag.error(
                        f"the gate of `{node.label}` must be 0-D or {_shape_text(node.shape)}; `{sig.node}` gives {_shape_text(given)}",
                        sig.location,
                        hint="compress it to 0-D, e.g. projection: {mapping: [drop, drop], compression: max}",
                        code="shape",
                    )
                continue
            if given != expected:
                hint = _projection_hint(given, expected or ())
                diag.error(
                    f"shape mismatch: `{sig.node}` gives {_shape_text(given)} but `{node.label}`{'' if slot in ('input', 'pre') else f'[{slot}]'} expects {_shape_text(expected or ())}",
                    sig.location,
                    hint=hint,
                    code="shape",
                )


def _projection_hint(given: Shape, expected: Shape) -> str:
    if not expected:
        return f"compress it: projection: {{mapping: {['drop'] * len(given)}, compression: max}}"
    if len(given) < len(expected):
        return ("expand it with a projection placing its dimension(s) in the target's, e.g. projection: {mapping: ["
                + ", ".join(str(i) for i in range(len(given))) + "]} (the other dimensions are copied)")
    if len(given) > len(expected):
        return "compress it with a projection that drops the extra dimension(s)"
    return "resize it (kind: resize) or fix one of the shapes"


def load_network(path: str, overrides: Optional[list[str]] = None, presets: Optional[list[str]] = None, diagnostics: Optional[Diagnostics] = None) -> Network:
    """``load`` + ``build_network``, reporting into the same diagnostics."""
    from dfc.lang.loader import load

    diag = diagnostics if diagnostics is not None else Diagnostics()
    return build_network(load(path, overrides, presets, diag), diag)


__all__ = ["Network", "Node", "Shape", "Signal", "build_network", "load_network", "DiagnosticError"]
