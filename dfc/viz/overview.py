"""The module overview: what ``dfc render`` and ``dfc view`` draw first.

    graph = overview(network, module="", link=lambda path: f"curiosity.modules/{path}.svg")

One level of the architecture at a time: the elements of ``module`` itself (its ports on its border, as in
the full diagram, ``dfc.viz.diagram``) and **one box per submodule** (``id="mod-<path>"``, ``class="module
collapsed box"``): its name, how many elements and modules it holds, and, when ``link`` is given, a link
to the submodule's own overview. The couplings between two things drawn are **aggregated** into one edge
(``class="coupling aggregated excitatory|inhibitory|mixed"``): labelled with the coupling itself when it
is one, with their number when they are several; the tooltip lists them. Couplings inside a box are not
drawn (they are in the box's own overview).

``module_paths(network, module)`` lists the modules whose overviews complete the picture (every module
below ``module``), so that ``write_overviews`` can write the set of linked files.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable, Iterable, Optional

import graphviz

from dfc.graph.network import Network
from dfc.lang.model import Connection
from dfc.viz import vocabulary as vocab
from dfc.viz.diagram import FONT, _Builder, _esc, _module_node, write

Link = Callable[[str], str]


def overview(network: Network, module: str = "", probed: Iterable[str] = (), link: Optional[Link] = None, up: Optional[str] = None) -> graphviz.Digraph:
    """``module``'s own elements and one box per submodule, couplings aggregated between them.
    ``link(path)`` gives the address of submodule ``path``'s overview (none: no links); ``up`` the
    address of the parent's overview (a link in the title)."""
    return _Overview(network, module, set(probed), link, up).build()


def module_paths(network: Network, module: str = "") -> list[str]:
    """Every module below ``module`` (dotted paths, parents before children)."""
    return [p for p in network.architecture.modules if p and p != module and (not module or p.startswith(module + "."))]


def write_overviews(network: Network, out: Path, module: str = "") -> list[Path]:
    """``out``: the overview of ``module``; beside it, in ``<out stem>.modules/``, one overview per module
    below it (``<path><suffix>``), each box a link to its file (live links in SVG). Returns the files."""
    folder = out.with_name(out.stem + ".modules")
    suffix = out.suffix
    below = module_paths(network, module)
    written = [write(overview(network, module, link=lambda p: f"{folder.name}/{p}{suffix}"), out)]
    for path in below:
        parent = path.rsplit(".", 1)[0] if "." in path else ""
        up = f"../{out.name}" if parent == module else f"{parent}{suffix}"
        written.append(write(overview(network, path, link=lambda p: f"{p}{suffix}", up=up), folder / f"{path}{suffix}"))
    return written


class _Overview(_Builder):
    def __init__(self, network: Network, root: str, probed: set[str], link: Optional[Link], up: Optional[str]):
        super().__init__(network, root, 1, probed)
        self.link = link
        self.up = up

    def build(self) -> graphviz.Digraph:
        self.edge = lambda graph, index, connection: self.gather(index, connection)  # type: ignore[method-assign]
        self.gathered: dict[tuple[str, str], list[tuple[int, Connection]]] = {}
        graph = super().build()
        if self.up:
            up = f'<td href="{_esc(self.up)}" title="the enclosing module" cellpadding="2"><font point-size="11" color="#1f5fa8">↑ up</font></td>'
            graph.attr(label=f'<<table border="0" cellspacing="6"><tr><td><b>{_esc(graph.name)} · module {_esc(self.root)}</b></td>{up}</tr></table>>')
        for (tail, head), couplings in self.gathered.items():
            self.aggregated(graph, tail, head, couplings)
        return graph

    def collapsed_node(self, graph: graphviz.Digraph, path: str) -> None:
        """A submodule as one box: its name, its size; a link to its own overview."""
        module = self.arch.modules[path]
        inner = [e for e in self.arch.elements.values() if e.module == path or e.module.startswith(path + ".")]
        below = [p for p in self.arch.modules if p.startswith(path + ".")]
        size = f"{len(inner)} elements" + (f" · {len(below)} modules" if below else "")
        ports = sum(1 for e in inner if e.module == path and e.kind.endswith("_port"))
        attributes = {
            "label": f'<<b>{_esc(module.name)}</b><br/><font point-size="9">{size}<br/>{ports} ports</font>>',
            "shape": "box",
            "style": "rounded,filled",
            "fillcolor": vocab.CLUSTER_FILLS[1],
            "color": vocab.CLUSTER_LINE,
            "penwidth": "1.6",
            "margin": "0.2,0.08",
            "id": f"mod-{path}",
            "tooltip": (module.description or path) + (" (click: its diagram)" if self.link else ""),
            "class": "module collapsed box",
        }
        if self.link:
            attributes["href"] = self.link(path)
        graph.node(_module_node(path), _attributes=attributes)

    def gather(self, index: int, connection: Connection) -> None:
        if not self.inside(connection.module) or self.collapsed(connection.module) is not None:
            return
        tail = self.endpoint(self.arch.elements[connection.source], head=False).split(":")[0]
        head = self.endpoint(self.arch.elements[connection.target], head=True).split(":")[0]
        if tail != head:
            self.gathered.setdefault((tail, head), []).append((index, connection))

    def aggregated(self, graph: graphviz.Digraph, tail: str, head: str, couplings: list[tuple[int, Connection]]) -> None:
        signs = {c.is_inhibitory() for _, c in couplings}
        sign = "mixed" if len(signs) > 1 else "inhibitory" if signs == {True} else "excitatory"
        colour = vocab.INHIBITORY if sign == "inhibitory" else vocab.EXCITATORY
        attributes = {
            "id": f"ln-{couplings[0][0]}",
            "class": f"coupling aggregated {sign}",
            "color": colour,
            "fontcolor": colour,
            "tooltip": "\n".join(c.label for _, c in couplings),
            "penwidth": f"{min(1.2 + 0.4 * (len(couplings) - 1), 4.0):g}",
        }
        if len(couplings) == 1:
            _, connection = couplings[0]
            kinds = self.arch.elements[connection.source].kind, self.arch.elements[connection.target].kind
            attributes.update(vocab.edge_labels(connection, *kinds), labelfontsize="8", labelfontcolor="#6c3483")
        else:
            attributes["label"] = f"{len(couplings)} couplings"
        if sign == "inhibitory":
            attributes.update(style="dashed", arrowhead="tee", arrowsize="0.9")
        graph.edge(tail, head, _attributes=attributes)


__all__ = ["module_paths", "overview", "write_overviews", "FONT"]
