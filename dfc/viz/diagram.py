"""Architecture diagrams: a resolved network drawn with graphviz.

    graph = diagram(network, module="", depth=None)
    write(graph, Path("arch.svg"))

Modules are nested clusters (``id="mod-<path>"``); every element is one node (``id="el-<path>"``,
``class="element kind-<kind>"``) drawn in the shape of its kind (``dfc.viz.vocabulary``); every
coupling is one edge (``id="cn-<index>"`` into ``architecture.connections``, ``class="coupling
excitatory|inhibitory"``). A module's ports sit on a common rank at the cluster's left (inputs) and
right (outputs) edge, filled dark, so the interface stands out. ``depth`` collapses modules below that
many levels into one node whose table cells are its ports; ``module`` draws one module alone.
"""

from __future__ import annotations

import difflib
import html
from pathlib import Path
from typing import Iterable, Optional

import graphviz

from dfc.graph.network import Network
from dfc.lang.model import Connection, Element
from dfc.viz import vocabulary as vocab

FORMATS = ("svg", "png", "pdf", "dot")
FONT = "Helvetica"


class DiagramError(ValueError):
    """A request the diagram cannot satisfy (unknown module, unknown format)."""


def find_module(network: Network, name: str) -> str:
    """The module path ``name`` designates: a dotted path, or a module name that is unique."""
    modules = [p for p in network.architecture.modules if p]
    if name in modules:
        return name
    matches = [p for p in modules if p.rsplit(".", 1)[-1] == name]
    if len(matches) == 1:
        return matches[0]
    if matches:
        raise DiagramError(f"module name `{name}` is ambiguous: {', '.join(matches)}; give the dotted path")
    spellings = {p.rsplit(".", 1)[-1]: p for p in modules} | {p: p for p in modules}
    close = difflib.get_close_matches(name, list(spellings), n=1, cutoff=0.6)
    hint = f"did you mean `{spellings[close[0]]}`?" if close else f"modules: {', '.join(modules)}" if modules else "this architecture has no modules"
    raise DiagramError(f"no module `{name}` ({hint})")


def diagram(network: Network, module: str = "", depth: Optional[int] = None, probed: Iterable[str] = ()) -> graphviz.Digraph:
    """The graphviz graph of ``module`` ("" = the whole architecture), opening ``depth`` module levels
    (None = all). Elements in ``probed`` get the class ``probed`` (the HTML report makes them clickable)."""
    if depth is not None and depth < 1:
        raise DiagramError("--depth must be 1 or more")
    return _Builder(network, module, depth, set(probed)).build()


def write(graph: graphviz.Digraph, out: Path) -> Path:
    """Write ``graph`` in the format named by ``out``'s suffix (svg, png, pdf or dot)."""
    fmt = out.suffix.lstrip(".").lower()
    if fmt not in FORMATS:
        raise DiagramError(f"cannot write `{out.name}`: the output must end in {', '.join('.' + f for f in FORMATS)}")
    out.parent.mkdir(parents=True, exist_ok=True)
    if fmt == "dot":
        out.write_text(graph.source, encoding="utf-8")
    else:
        out.write_bytes(graph.pipe(format=fmt))
    return out


def svg_text(graph: graphviz.Digraph) -> str:
    return graph.pipe(format="svg").decode("utf-8")


class _Builder:
    def __init__(self, network: Network, root: str, depth: Optional[int], probed: set[str]):
        self.network = network
        self.arch = network.architecture
        self.root = root
        self.depth = depth
        self.probed = probed

    # ------------------------------------------------------------------------------------------
    def level(self, module: str) -> int:
        """How many module levels ``module`` lies below the drawn root."""
        if module == self.root:
            return 0
        rest = module[len(self.root) + 1:] if self.root else module
        return rest.count(".") + 1

    def inside(self, module: str) -> bool:
        return module == self.root or not self.root or module.startswith(self.root + ".")

    def collapsed(self, module: str) -> Optional[str]:
        """The outermost collapsed module containing ``module`` (itself included), or None."""
        if self.depth is None or not self.inside(module):
            return None
        parts = module.split(".") if module else []
        cut = (len(self.root.split(".")) if self.root else 0) + self.depth
        return ".".join(parts[:cut]) if len(parts) >= cut else None

    def shape(self, path: str) -> vocab.Shape:
        return tuple(self.network.nodes[path].shape)

    # ------------------------------------------------------------------------------------------
    def build(self) -> graphviz.Digraph:
        title = self.arch.name if not self.root else f"{self.arch.name} · module {self.root}"
        graph = graphviz.Digraph(name=self.arch.name, engine="dot")
        graph.attr(
            rankdir="LR",
            label=f"<<b>{_esc(title)}</b>>",
            labelloc="t",
            fontname=FONT,
            fontsize="16",
            nodesep="0.25",
            ranksep="0.45",
            id="architecture",
            tooltip=self.arch.description or self.arch.name,
        )
        graph.attr("node", fontname=FONT, fontsize="11", margin="0.08,0.04", penwidth="1.2", color="#444444")
        graph.attr("edge", fontname=FONT, fontsize="9", arrowsize="0.7", penwidth="1.2")
        if self.root:
            with graph.subgraph(name=f"cluster_{self.root}") as cluster:
                self.module_body(cluster, self.root)
        else:
            self.module_body(graph, "")
        for index, connection in enumerate(self.arch.connections):
            self.edge(graph, index, connection)
        return graph

    def module_body(self, graph: graphviz.Digraph, path: str) -> None:
        module = self.arch.modules[path]
        if path:
            level = self.level(path)
            graph.attr(
                id=f"mod-{path}",
                _attributes={"class": "module"},
                label=self.cluster_label(path),
                labeljust="l",
                fontname=FONT,
                fontsize="12",
                style="rounded,filled",
                fillcolor=vocab.CLUSTER_FILLS[level % len(vocab.CLUSTER_FILLS)],
                color=vocab.CLUSTER_LINE,
                penwidth="1.4",
                tooltip=module.description or path,
            )
        own = [e for e in self.arch.elements.values() if e.module == path]
        inputs = [e for e in own if e.kind == "input_port"]
        outputs = [e for e in own if e.kind == "output_port"]
        for element in own:
            self.element(graph, element)
        for group, inner, outer in ((inputs, "min", "source"), (outputs, "max", "sink")):
            if group:
                with graph.subgraph() as same:
                    same.attr(rank=inner if path else outer)
                    for element in group:
                        same.node(_node(element.path))
        for sub in module.submodules:
            if self.collapsed(sub) == sub:
                self.collapsed_node(graph, sub)
            else:
                with graph.subgraph(name=f"cluster_{sub}") as cluster:
                    self.module_body(cluster, sub)

    def cluster_label(self, path: str) -> str:
        module = self.arch.modules[path]
        parent = path.rsplit(".", 1)[0] if "." in path else ""
        origin = "" if module.file == self.arch.modules[parent].file else f' <font point-size="9">({_esc(Path(module.file).name)})</font>'
        return f"<<b>{_esc(module.name)}</b>{origin}>"

    def element(self, graph: graphviz.Digraph, element: Element) -> None:
        shape = self.shape(element.path)
        look = vocab.look(element, shape)
        classes = ["element", f"kind-{element.kind}", f"role-{look.role}"] + (["probed"] if element.path in self.probed else [])
        classes += ["negative"] if element.kind == "gain" and element.spec.factor < 0 else []
        small = look.role in ("port", "processing")
        name_size = "10" if small else "11"
        label = f'<<font point-size="{name_size}"><b>{_esc(element.name)}</b></font><br/><font point-size="8.5">{_esc(vocab.describe(element, shape))}</font>>'
        graph.node(
            _node(element.path),
            label=label,
            shape=look.shape,
            style=look.style,
            fillcolor=look.fill,
            fontcolor=look.font,
            color=vocab.INHIBITORY if "negative" in classes else "#222222" if look.role == "port" else "#444444",
            height="0.3" if small else "0.45",
            margin="0.16,0.05" if look.role == "port" else "0.08,0.04",
            id=f"el-{element.path}",
            tooltip=vocab.tooltip(element, shape),
            _attributes={"class": " ".join(classes)},
        )

    def collapsed_node(self, graph: graphviz.Digraph, path: str) -> None:
        """A module drawn as one table: input ports left, name in the middle, output ports right."""
        module = self.arch.modules[path]
        ports_in = [e for e in self.arch.elements.values() if e.module == path and e.kind == "input_port"]
        ports_out = [e for e in self.arch.elements.values() if e.module == path and e.kind == "output_port"]
        inner = [e for e in self.arch.elements.values() if e.module == path or e.module.startswith(path + ".")]
        rows = max(len(ports_in), len(ports_out), 1)
        summary = f"{len(inner)} elements" + (f", {len(module.submodules)} modules" if module.submodules else "")

        def port_cell(ports: list[Element], i: int, kind: str) -> str:
            if i >= len(ports):
                return '<td border="0"></td>' if ports or kind == "in" else ""
            fill = vocab.LOOKS[ports[i].kind].fill
            return f'<td port="{ports[i].name}" bgcolor="{fill}" border="1" color="#222222"><font color="#ffffff" point-size="9">{_esc(ports[i].name)}</font></td>'

        body = []
        for i in range(rows):
            middle = f'<td rowspan="{rows}" cellpadding="6"><b>{_esc(module.name)}</b><br/><font point-size="8.5">{summary}</font></td>' if i == 0 else ""
            body.append(f"<tr>{port_cell(ports_in, i, 'in')}{middle}{port_cell(ports_out, i, 'out')}</tr>")
        label = f'<<table border="1" cellborder="0" cellspacing="2" cellpadding="3" style="rounded" bgcolor="{vocab.CLUSTER_FILLS[1]}" color="{vocab.CLUSTER_LINE}">{"".join(body)}</table>>'
        graph.node(
            _module_node(path),
            label=label,
            shape="plain",
            id=f"mod-{path}",
            tooltip=module.description or path,
            _attributes={"class": "module collapsed"},
        )

    # ------------------------------------------------------------------------------------------
    def endpoint(self, element: Element, head: bool) -> str:
        hidden = self.collapsed(element.module)
        if hidden is None:
            return _node(element.path)
        if element.module == hidden and element.kind.endswith("_port"):
            return f"{_module_node(hidden)}:{element.name}:{'w' if head else 'e'}"
        return _module_node(hidden)

    def edge(self, graph: graphviz.Digraph, index: int, connection: Connection) -> None:
        if not self.inside(connection.module) or self.collapsed(connection.module) is not None:
            return
        source = self.arch.elements[connection.source]
        target = self.arch.elements[connection.target]
        inhibitory = connection.is_inhibitory()
        attributes = {
            "id": f"cn-{index}",
            **vocab.edge_labels(connection, source.kind, target.kind),
            "tooltip": connection.label + ("  " + " · ".join(s.label() for s in connection.steps) if connection.steps else ""),
            "class": f"coupling {'inhibitory' if inhibitory else 'excitatory'}",
            "color": vocab.INHIBITORY if inhibitory else vocab.EXCITATORY,
            "fontcolor": vocab.INHIBITORY if inhibitory else vocab.EXCITATORY,
            "labelfontsize": "8",
            "labelfontcolor": "#6c3483",
        }
        if inhibitory:
            attributes.update(style="dashed", arrowhead="tee", arrowsize="0.9")
        graph.edge(self.endpoint(source, head=False), self.endpoint(target, head=True), _attributes=attributes)


def _node(path: str) -> str:
    return f"el-{path}"


def _module_node(path: str) -> str:
    return f"mod-{path}"


def _esc(text: str) -> str:
    return html.escape(text, quote=True)


LEGEND = (
    ("field", "field", "field (1-D, 2-D)"),
    ("node", "field", "node (0-D field)"),
    ("memory_trace", "memory_trace", "memory trace"),
    ("slow_boost", "slow_boost", "slow boost"),
    ("iterative_boost", "iterative_boost", "boost ramp"),
    ("hebbian", "hebbian", "hebbian weights"),
    ("boost", "boost", "boost (source)"),
    ("gauss_input", "gauss_input", "gauss input (source)"),
    ("input_port", "input_port", "input port"),
    ("output_port", "output_port", "output port"),
    ("processing", "gain", "processing step"),
)


def legend() -> graphviz.Digraph:
    """The visual vocabulary as a small graph: one node per kind, an excitatory and an inhibitory edge."""
    graph = graphviz.Digraph(name="legend")
    graph.attr(rankdir="LR", nodesep="0.15", ranksep="0.3", fontname=FONT, id="legend")
    graph.attr("node", fontname=FONT, fontsize="10", penwidth="1.2", color="#444444")
    graph.attr("edge", fontname=FONT, fontsize="9", arrowsize="0.7", penwidth="1.2")
    for name, kind, text in LEGEND:
        look = vocab.NODE if name == "node" else vocab.FIELD if kind == "field" else vocab.LOOKS[kind]
        graph.node(f"legend-{name}", label=_esc(text), shape=look.shape, style=look.style, fillcolor=look.fill, fontcolor=look.font, id=f"legend-{name}")
    graph.node("legend-a", label="", shape="point", width="0.05")
    graph.node("legend-b", label="excitatory", shape="plaintext")
    graph.node("legend-c", label="", shape="point", width="0.05")
    graph.node("legend-d", label="inhibitory", shape="plaintext")
    graph.edge("legend-a", "legend-b", label="×2", color=vocab.EXCITATORY, fontcolor=vocab.EXCITATORY)
    graph.edge("legend-c", "legend-d", label="×-2", color=vocab.INHIBITORY, fontcolor=vocab.INHIBITORY, style="dashed", arrowhead="tee", arrowsize="0.9")
    for a, b in zip(LEGEND, LEGEND[1:]):
        graph.edge(f"legend-{a[0]}", f"legend-{b[0]}", style="invis")
    return graph
