"""The visual vocabulary of dfc diagrams: one shape and colour per element kind, short texts for sizes,
elements and couplings. ``docs/visualisation.md`` shows the same table for readers.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from dfc.lang.model import Connection, Element, kernel_label
from dfc.lang.kinds import KINDS

Shape = tuple[int, ...]


@dataclass(frozen=True)
class Look:
    """How one kind of element is drawn (graphviz node attributes)."""

    shape: str
    fill: str
    style: str = "filled"
    font: str = "#1b1b1b"
    role: str = "dynamics"  # dynamics | source | port | processing


FIELD = Look("box", "#cfe2f3", "rounded,filled")
NODE = Look("ellipse", "#cfe2f3")
LOOKS: dict[str, Look] = {
    "memory_trace": Look("cylinder", "#ffe599"),
    "slow_boost": Look("hexagon", "#f9cb9c"),
    "iterative_boost": Look("trapezium", "#f9cb9c"),
    "hebbian": Look("box3d", "#d9d2e9"),
    "space_to_rate_code": Look("octagon", "#ffe599"),
    "boost": Look("invhouse", "#b6d7a8", role="source"),
    "gauss_input": Look("parallelogram", "#b6d7a8", role="source"),
    "box_input": Look("parallelogram", "#b6d7a8", role="source"),
    "const_vector": Look("parallelogram", "#b6d7a8", role="source"),
    "spatial_template": Look("parallelogram", "#b6d7a8", role="source"),
    "input_port": Look("cds", "#34495e", font="#ffffff", role="port"),
    "output_port": Look("cds", "#7d3c98", font="#ffffff", role="port"),
    **{k: Look("box", "#eeeeee", role="processing") for k in ("gain", "projection", "convolution", "sum", "product", "resize", "transfer_function", "flip",
                                                               "matrix_slice", "threshold", "normalization", "remove_mean", "scalars_to_vector", "rate_to_space_code", "scalar_division", "kernel_convolution", "norm", "sine", "switch")},
}
EXCITATORY = "#2d3e50"
INHIBITORY = "#b03a2e"
CLUSTER_FILLS = ("#f6f8fa", "#eaeef2", "#dde3ea")
CLUSTER_LINE = "#7f8c8d"


def look(element: Element, shape: Shape) -> Look:
    if element.kind == "field":
        return FIELD if shape else NODE
    return LOOKS[element.kind]


def dims(shape: Shape) -> str:
    """``0-D``, ``1-D 100``, ``2-D 100×100``."""
    return "0-D" if not shape else f"{len(shape)}-D {'×'.join(str(n) for n in shape)}"


def sizes(shape: Shape) -> str:
    return "×".join(str(n) for n in shape) or "1"


def describe(element: Element, shape: Shape) -> str:
    """The second line of an element's label: what it is and how big."""
    spec: Any = element.spec
    kind = element.kind
    if kind == "field":
        return "0-D node" if not shape else dims(shape)
    if kind == "hebbian":
        return f"hebbian {sizes(tuple(spec.pre_shape))} → {sizes(tuple(spec.post_shape))}"
    if kind == "boost":
        return f"boost {spec.amplitude:g}" + ("" if spec.active else " (off)")
    if kind == "gain":
        return f"×{spec.factor:g} · {dims(shape)}"
    if kind == "projection":
        return f"project [{','.join(str(m) for m in spec.mapping)}] {spec.compression} → {dims(shape)}"
    if kind == "convolution":
        return " + ".join(kernel_label(k) for k in spec.kernel) + f" · {dims(shape)}"
    if kind == "sum":
        return f"Σ · {dims(shape)}"
    if kind == "product":
        return f"∏ · {dims(shape)}"
    if kind == "resize":
        return f"resize → {dims(shape)}"
    names = {"input_port": "in", "output_port": "out"}
    return f"{names.get(kind, KINDS[kind].title)} · {dims(shape)}"


def tooltip(element: Element, shape: Shape) -> str:
    """Hover text: path, kind, key parameters, description."""
    spec: Any = element.spec
    lines = [f"{element.path} ({element.kind}, {dims(shape)})"]
    facts = []
    for attr, name in (("tau", "τ"), ("resting_level", "h"), ("tau_build", "τ+"), ("tau_decay", "τ−"), ("global_inhibition", "global"), ("limit", "limit"), ("amplitude", "amplitude")):
        value = getattr(spec, attr, None)
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            unit = " ms" if attr.startswith("tau") else ""
            facts.append(f"{name} {value:g}{unit}")
    if facts:
        lines.append(", ".join(facts))
    if spec.description:
        lines.append(spec.description)
    return "\n".join(lines)


def edge_labels(connection: Connection, source_kind: str, target_kind: str) -> dict[str, str]:
    """Graphviz label attributes of a coupling: the steps (kernel, projection, gain) as ``label``, a
    non-default source output as ``taillabel``, a non-default target slot as ``headlabel``."""
    labels = {"label": " ".join(_step_text(step) for step in connection.steps)}
    if connection.output != KINDS[source_kind].default_output:
        labels["taillabel"] = connection.output
    slots = KINDS[target_kind].slots
    if slots and connection.slot != slots[0]:
        labels["headlabel"] = connection.slot
    return {k: v for k, v in labels.items() if v}


def _step_text(step: Any) -> str:
    if step.op == "projection":
        p = step.projection
        return f"[{','.join(str(m) for m in p.mapping)}] {p.compression}"
    return step.label()
