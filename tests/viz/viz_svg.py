"""Reading graphviz SVG with the standard library: groups by id, their classes, texts and geometry."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass

SVG = "{http://www.w3.org/2000/svg}"
NUMBER = re.compile(r"-?\d+(?:\.\d+)?(?:e-?\d+)?")


@dataclass
class Group:
    element: ET.Element

    @property
    def id(self) -> str:
        return self.element.get("id", "")

    @property
    def classes(self) -> set[str]:
        return set(self.element.get("class", "").split())

    def texts(self) -> list[str]:
        return ["".join(t.itertext()) for t in self.element.iter(f"{SVG}text")]

    def shapes(self, tag: str) -> list[ET.Element]:
        return list(self.element.iter(f"{SVG}{tag}"))

    def points(self) -> list[tuple[float, float]]:
        """Every coordinate pair of the group's outline (polygons, paths, ellipses)."""
        out: list[tuple[float, float]] = []
        for polygon in self.shapes("polygon"):
            out += pairs(polygon.get("points", ""))
        for path in self.shapes("path"):
            out += pairs(path.get("d", ""))
        for e in self.shapes("ellipse"):
            cx, cy, rx, ry = (float(e.get(k, 0)) for k in ("cx", "cy", "rx", "ry"))
            out += [(cx - rx, cy - ry), (cx + rx, cy + ry)]
        return out

    def bbox(self) -> tuple[float, float, float, float]:
        xs, ys = zip(*self.points())
        return min(xs), min(ys), max(xs), max(ys)

    def centre(self) -> tuple[float, float]:
        x0, y0, x1, y1 = self.bbox()
        return (x0 + x1) / 2, (y0 + y1) / 2


def pairs(text: str) -> list[tuple[float, float]]:
    numbers = [float(n) for n in NUMBER.findall(text)]
    return list(zip(numbers[0::2], numbers[1::2]))


class SvgDoc:
    def __init__(self, text: str):
        self.root = ET.fromstring(text)
        self.groups = [Group(g) for g in self.root.iter(f"{SVG}g")]
        self.by_id = {g.id: g for g in self.groups if g.id}

    def with_class(self, name: str) -> list[Group]:
        return [g for g in self.groups if name in g.classes]

    def nodes(self) -> list[Group]:
        return self.with_class("node")

    def edges(self) -> list[Group]:
        return self.with_class("edge")

    def clusters(self) -> list[Group]:
        return self.with_class("cluster")


def arrowhead(edge: Group) -> list[tuple[float, float]]:
    """The points of the edge's arrowhead polygon (graphviz draws one polygon per arrowhead)."""
    polygons = edge.shapes("polygon")
    assert len(polygons) == 1, f"{edge.id}: expected one arrowhead polygon, found {len(polygons)}"
    return pairs(polygons[0].get("points", ""))


def is_dashed(edge: Group) -> bool:
    paths = edge.shapes("path")
    assert paths, f"{edge.id}: no edge path"
    return all(p.get("stroke-dasharray") for p in paths)
