"""``dfc render``: every architecture draws, completely, with the documented vocabulary."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

import dfc
from dfc.cli.main import app
from dfc.viz.diagram import diagram, svg_text
from viz_helpers import DATA, PAPER, ROOT, architecture_files
from viz_svg import SvgDoc, arrowhead, is_dashed, pairs

ARCHITECTURES = architecture_files()
XLINK_TITLE = "{http://www.w3.org/1999/xlink}title"
runner = CliRunner()


def ids(paths: list[Path]) -> list[str]:
    return [str(p.relative_to(ROOT)) for p in paths]


@pytest.fixture(scope="module")
def every_kind() -> SvgDoc:
    return SvgDoc(svg_text(diagram(dfc.network(DATA / "every_kind.yaml"))))


def test_the_list_holds_the_fixtures_and_whatever_has_landed():
    names = {p.name for p in ARCHITECTURES}
    assert {"every_kind.yaml", "nested_modules.yaml", "curiosity_sketch.yaml"} <= names
    assert (PAPER in ARCHITECTURES) == PAPER.exists()
    assert not any({"schedules", "presets", "modules"} & set(p.parts) for p in ARCHITECTURES), "schedules, presets and module files are not architectures"
    left_out = [p for p in (ROOT / "examples").rglob("*.yaml") if p not in ARCHITECTURES]
    assert all("dt" not in (yaml.safe_load(p.read_text()) or {}) for p in left_out)


@pytest.mark.parametrize("file", ARCHITECTURES, ids=ids(ARCHITECTURES))
def test_every_element_module_and_coupling_is_drawn(file: Path):
    network = dfc.network(file)
    arch = network.architecture
    doc = SvgDoc(svg_text(diagram(network)))
    for path, element in arch.elements.items():
        node = doc.by_id.get(f"el-{path}")
        assert node is not None, f"element {path} missing from the diagram of {file.name}"
        assert {"node", "element", f"kind-{element.kind}"} <= node.classes
        assert element.name in node.texts()
    assert len(doc.nodes()) == len(arch.elements)
    for path in arch.modules:
        if path:
            cluster = doc.by_id.get(f"mod-{path}")
            assert cluster is not None and "cluster" in cluster.classes, f"module {path} is not a cluster"
    assert len(doc.clusters()) == len(arch.modules) - 1
    assert len(doc.edges()) == len(arch.connections)
    for index, connection in enumerate(arch.connections):
        edge = doc.by_id[f"cn-{index}"]
        head = arrowhead(edge)
        if connection.is_inhibitory():
            assert "inhibitory" in edge.classes
            assert is_dashed(edge), f"{connection.label} is inhibitory but drawn solid"
            assert len(head) == 5 and edge.shapes("polyline"), f"{connection.label}: no tee arrowhead"
        else:
            assert "excitatory" in edge.classes
            assert not is_dashed(edge), f"{connection.label} is excitatory but drawn dashed"
            assert len(head) == 4, f"{connection.label}: no normal arrowhead"


@pytest.mark.parametrize("file", ARCHITECTURES, ids=ids(ARCHITECTURES))
def test_depth_one_draws_one_node_per_top_level_module(file: Path):
    network = dfc.network(file)
    arch = network.architecture
    doc = SvgDoc(svg_text(diagram(network, depth=1)))
    top_modules = arch.modules[""].submodules
    top_elements = [p for p, e in arch.elements.items() if not e.module]
    assert len(doc.nodes()) == len(top_modules) + len(top_elements)
    assert not doc.clusters()
    for path in top_modules:
        node = doc.by_id[f"mod-{path}"]
        assert {"module", "collapsed"} <= node.classes
        ports = [e.name for e in arch.elements.values() if e.module == path and e.kind.endswith("_port")]
        assert set(ports) <= set(node.texts())
    assert len(doc.edges()) == sum(1 for c in arch.connections if not c.module)


@pytest.mark.parametrize("file", ARCHITECTURES, ids=ids(ARCHITECTURES))
def test_ports_sit_on_their_module_border(file: Path):
    """Input ports on the cluster's left rank, output ports on its right rank, inside the cluster."""
    network = dfc.network(file)
    arch = network.architecture
    doc = SvgDoc(svg_text(diagram(network)))
    for path in arch.modules:
        if not path:
            continue
        x0, y0, x1, y1 = doc.by_id[f"mod-{path}"].bbox()
        inside = [e for e in arch.elements.values() if e.module == path or e.module.startswith(path + ".")]
        xs = {e.path: doc.by_id[f"el-{e.path}"].centre()[0] for e in inside}
        for element in inside:
            if element.module != path or not element.kind.endswith("_port"):
                continue
            cx, cy = doc.by_id[f"el-{element.path}"].centre()
            assert x0 <= cx <= x1 and y0 <= cy <= y1, f"port {element.path} is outside its module"
            if element.kind == "input_port":
                assert cx <= min(xs.values()) + 1, f"input port {element.path} is not on the left border"
            else:
                assert cx >= max(xs.values()) - 1, f"output port {element.path} is not on the right border"


def test_kinds_have_distinct_shapes_and_sizes(every_kind: SvgDoc):
    def node(path: str):
        return every_kind.by_id[f"el-{path}"]

    assert node("intention").shapes("ellipse"), "a 0-D node is an ellipse"
    assert not node("perception").shapes("ellipse") and node("perception").shapes("path"), "a field is a rounded box"
    assert len(node("memory").shapes("path")) >= 1 and not node("memory").shapes("polygon"), "a memory trace is a cylinder"
    assert len(arrow_free(node("slow").shapes("polygon")[0])) == 6, "a slow boost is a hexagon"
    assert len(arrow_free(node("ramp").shapes("polygon")[0])) == 4, "a boost ramp is a trapezium"
    assert node("boost").shapes("polygon") and node("go").shapes("polygon")
    assert "0-D node" in node("intention").texts()
    assert "1-D 60" in node("perception").texts()
    assert "2-D 60×40" in node("space").texts()
    assert "memory trace · 1-D 60" in node("memory").texts()
    assert "slow boost · 0-D" in node("slow").texts()
    assert "boost ramp · 0-D" in node("ramp").texts()
    assert "hebbian 5 → 60" in node("weights").texts()
    assert {"role-port"} <= node("go").classes and {"role-port"} <= node("action").classes
    assert {"role-processing"} <= node("amplify").classes


def arrow_free(polygon) -> list[tuple[float, float]]:
    """A polygon's corners (graphviz repeats the first point at the end)."""
    points = pairs(polygon.get("points", ""))
    return points[:-1] if points[0] == points[-1] else points


def test_coupling_labels_show_steps_and_slots():
    network = dfc.network(DATA / "every_kind.yaml")
    doc = SvgDoc(svg_text(diagram(network)))
    texts = {(c.source, c.output, c.target, c.slot): doc.by_id[f"cn-{i}"].texts() for i, c in enumerate(network.architecture.connections)}
    assert texts["memory", "activation", "perception", "input"] == ["×-2"]
    assert texts["cos", "sigmoid", "memory", "gate"] == ["gate"]
    assert texts["cos", "sigmoid", "slow", "threshold"] == ["threshold"]
    assert texts["space", "sigmoid", "perception", "input"] == ["gauss σ=3 ×2 [0,drop] max ×2"]
    assert sorted(texts["intention", "activation", "cos", "input"]) == ["activation", "×-0.5"]
    assert sorted(texts["weights", "to_post", "perception", "input"]) == ["to_post", "×0.5"]
    assert texts["perception", "sigmoid", "total", "input"] == ["dog 3.5σ2 -4σ9"]
    assert texts["stimulus", "output", "perception", "input"] == []


def test_module_view_draws_one_module_with_its_ports():
    network = dfc.network(DATA / "nested_modules.yaml")
    doc = SvgDoc(svg_text(diagram(network, module="decision")))
    inside = sorted(p for p in network.architecture.elements if p.startswith("decision."))
    assert sorted(n.id[3:] for n in doc.nodes()) == inside
    assert sorted(c.id for c in doc.clusters()) == ["mod-decision", "mod-decision.detect"]
    collapsed = SvgDoc(svg_text(diagram(network, module="decision", depth=1)))
    assert sorted(n.id for n in collapsed.nodes()) == ["el-decision.decided", "el-decision.evidence", "el-decision.select", "mod-decision.detect"]


def test_depth_two_opens_top_level_modules_and_collapses_deeper_ones():
    network = dfc.network(DATA / "nested_modules.yaml")
    doc = SvgDoc(svg_text(diagram(network, depth=2)))
    assert sorted(c.id for c in doc.clusters()) == ["mod-decision", "mod-left", "mod-right"]
    collapsed = doc.by_id["mod-decision.detect"]
    assert "collapsed" in collapsed.classes and {"signal", "found"} <= set(collapsed.texts())
    assert "el-decision.detect.node" not in doc.by_id
    hidden = [c for c in network.architecture.connections if c.module == "decision.detect"]
    assert hidden and all(f"cn-{network.architecture.connections.index(c)}" not in doc.by_id for c in hidden)
    assert len(doc.edges()) == len(network.architecture.connections) - len(hidden)


def test_a_module_used_twice_is_two_clusters():
    doc = SvgDoc(svg_text(diagram(dfc.network(DATA / "nested_modules.yaml"))))
    for side in ("left", "right"):
        assert "memory.yaml" in " ".join(doc.by_id[f"mod-{side}"].texts())
        assert f"el-{side}.trace" in doc.by_id


# ----------------------------------------------------------------------------------------------
# The command line


@pytest.mark.parametrize("suffix, magic", [(".svg", b"<?xml"), (".png", b"\x89PNG"), (".pdf", b"%PDF"), (".dot", b"digraph")])
def test_render_writes_each_format(tmp_path: Path, suffix: str, magic: bytes):
    out = tmp_path / f"arch{suffix}"
    result = runner.invoke(app, ["render", str(DATA / "nested_modules.yaml"), "-o", str(out), "--depth", "2"])
    assert result.exit_code == 0, result.output
    assert out.read_bytes().startswith(magic)


def test_render_applies_overrides(tmp_path: Path):
    out = tmp_path / "small.svg"
    result = runner.invoke(app, ["render", str(DATA / "nested_modules.yaml"), "-o", str(out), "-p", "left.tau=300 ms", "--full"])
    assert result.exit_code == 0, result.output
    doc = SvgDoc(out.read_text())
    assert "τ 300 ms" in doc.by_id["a_el-left.field"].element[0].get(XLINK_TITLE)
    assert "τ 200 ms" in doc.by_id["a_el-right.field"].element[0].get(XLINK_TITLE)


def test_render_draws_the_architecture_of_a_recording(tmp_path: Path, recording: Path):
    out = tmp_path / "recorded.svg"
    result = runner.invoke(app, ["render", str(recording), "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert "el-space" in SvgDoc(out.read_text()).by_id


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--module", "nowhere"], "no module `nowhere`"),
        (["--module", "detec"], "did you mean"),
        (["-o", "diagram.gif"], "must end in .svg"),
        (["-p", "left.nope=1"], "`left.nope` names no parameter"),
    ],
)
def test_render_errors_are_one_line_and_exit_1(tmp_path: Path, extra: list[str], message: str):
    args = ["render", str(DATA / "nested_modules.yaml"), "-o", str(tmp_path / "x.svg"), *extra]
    result = runner.invoke(app, args)
    assert result.exit_code == 1
    assert message in result.stderr
    assert "Traceback" not in result.output


def test_render_reports_an_invalid_architecture_at_its_line(tmp_path: Path):
    broken = tmp_path / "broken.yaml"
    broken.write_text("name: broken\ndt: 10 ms\nelements:\n  u: {kind: field, shape: [10], tau: 10 ms}\n")
    result = runner.invoke(app, ["render", str(broken), "-o", str(tmp_path / "x.svg")])
    assert result.exit_code == 1
    assert "broken.yaml:4:" in result.stderr and "resting_level" in result.stderr
