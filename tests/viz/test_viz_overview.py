"""``dfc render``'s default: the module overview, and one linked overview per module (issue 19).

The whole curiosity diagram is ≈ 5079 × 1719 pt, unreadable whole. The overview draws one box per module,
the couplings between two things drawn aggregated into one edge; each box links to the module's own
overview, written beside. Across the set of files every element is drawn exactly once and every coupling
is counted in exactly one aggregated edge.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

import dfc
from dfc.cli.main import app
from viz_helpers import DATA, PAPER, ROOT, architecture_files
from viz_svg import SvgDoc, is_dashed

XLINK = "{http://www.w3.org/1999/xlink}"
runner = CliRunner()
ARCHITECTURES = architecture_files()


def render(file: Path, out: Path, *extra: str) -> str:
    result = runner.invoke(app, ["render", str(file), "-o", str(out), *extra])
    assert result.exit_code == 0, result.output
    return result.output


def size_pt(doc: SvgDoc) -> tuple[float, float]:
    return tuple(float(doc.root.get(k).removesuffix("pt")) for k in ("width", "height"))  # type: ignore[return-value]


def links(doc: SvgDoc) -> dict[str, str]:
    """Box id -> the address its link points to."""
    out = {}
    for group in doc.groups:
        anchor = next(iter(group.element), None)
        if group.id.startswith("a_mod-") and anchor is not None and anchor.get(f"{XLINK}href"):
            out[group.id[2:]] = anchor.get(f"{XLINK}href")
    return out


def aggregated(doc: SvgDoc) -> list[list[str]]:
    """Per aggregated edge, the couplings its tooltip lists."""
    edges = [g for g in doc.groups if "aggregated" in g.classes]
    titles = []
    for edge in edges:
        title = next(a.get(f"{XLINK}title") for a in edge.element.iter() if a.get(f"{XLINK}title"))
        titles.append(title.split("\n"))
    return titles


@pytest.mark.skipif(not PAPER.exists(), reason="the paper's architecture has not landed")
def test_the_curiosity_overview_is_readable_and_links_every_module(tmp_path: Path):
    out = tmp_path / "curiosity.svg"
    said = render(PAPER, out)
    network = dfc.network(PAPER)
    arch = network.architecture
    doc = SvgDoc(out.read_text())
    width, height = size_pt(doc)
    render(PAPER, tmp_path / "full.svg", "--full")
    full = SvgDoc((tmp_path / "full.svg").read_text())
    assert width * height < size_pt(full)[0] * size_pt(full)[1] / 5, "the overview is a fraction of the full diagram"
    assert width <= 1500 and height <= 1200, (width, height)
    top = arch.modules[""].submodules
    boxes = [g for g in doc.nodes() if {"module", "box"} <= g.classes]
    assert sorted(b.id[4:] for b in boxes) == sorted(top)
    folder = tmp_path / "curiosity.modules"
    assert links(doc) == {f"mod-{m}": f"curiosity.modules/{m}.svg" for m in top}
    assert f"and {len(arch.modules) - 1} module diagrams" in said
    for module in arch.modules:
        if module:
            page = SvgDoc((folder / f"{module}.svg").read_text())
            assert size_pt(page)[0] <= 2200, f"{module} is too wide"
            parent = module.rsplit(".", 1)[0] if "." in module else ""
            ups = [a.get(f"{XLINK}href") for a in page.root.iter() if a.get(f"{XLINK}title") == "the enclosing module"]
            assert ups == ([f"{parent}.svg"] if parent else ["../curiosity.svg"])


@pytest.mark.parametrize("file", ARCHITECTURES, ids=[str(p.relative_to(ROOT)) for p in ARCHITECTURES])
def test_the_set_of_overviews_draws_every_element_once_and_counts_every_coupling_once(tmp_path: Path, file: Path):
    out = tmp_path / "arch.svg"
    render(file, out)
    arch = dfc.network(file).architecture
    files = [out, *sorted((tmp_path / "arch.modules").glob("*.svg"))]
    assert len(files) == len(arch.modules)
    drawn: list[str] = []
    counted: list[str] = []
    for path in files:
        doc = SvgDoc(path.read_text())
        drawn += [g.id[3:] for g in doc.nodes() if "element" in g.classes]
        counted += [line for edge in aggregated(doc) for line in edge]
        assert not [g for g in doc.groups if g.id.startswith("cn-")], "no single-coupling edges in an overview"
    assert sorted(drawn) == sorted(arch.elements)
    assert sorted(counted) == sorted(c.label for c in arch.connections)


TWO_BOXES = """\
name: two_boxes
dt: 20 ms
modules:
  a:
    elements:
      u: {kind: field, tau: 50 ms, resting_level: -5}
      x: {kind: output_port}
      y: {kind: output_port}
    couplings: [{from: u, to: x}, {from: u, to: y}]
  b:
    elements:
      p: {kind: input_port}
      q: {kind: input_port}
      v: {kind: field, tau: 50 ms, resting_level: -5}
    couplings: [{from: p, to: v}, {from: q, to: v, gain: -1}]
  c:
    elements:
      r: {kind: input_port}
      w: {kind: field, tau: 50 ms, resting_level: -5}
    couplings: [{from: r, to: w, gain: -2}]
couplings:
  - {from: a.x, to: b.p, gain: 2}
  - {from: a.y, to: b.q, gain: -1}
  - {from: a.x, to: c.r}
"""


def test_couplings_between_two_boxes_are_one_edge_with_their_number(tmp_path: Path):
    file = tmp_path / "two_boxes.yaml"
    file.write_text(TWO_BOXES)
    out = tmp_path / "two.svg"
    render(file, out)
    doc = SvgDoc(out.read_text())
    edges = [g for g in doc.groups if "aggregated" in g.classes]
    assert len(edges) == 2
    both = next(e for e in edges if "2 couplings" in e.texts())
    assert {"mixed"} <= both.classes and not is_dashed(both), "an excitatory and an inhibitory coupling: one solid edge"
    assert sorted(aggregated(doc), key=len) == [["a.x -> c.r"], ["a.x -> b.p", "a.y -> b.q"]]
    one = next(e for e in edges if e is not both)
    assert one.texts() == [], "a single coupling keeps its own label (here none: gain 1)"
    inside = SvgDoc((tmp_path / "two.modules" / "b.svg").read_text())
    signs = sorted(g.classes & {"excitatory", "inhibitory", "mixed"} for g in inside.groups if "aggregated" in g.classes)
    assert signs == [{"excitatory"}, {"inhibitory"}]
    c = SvgDoc((tmp_path / "two.modules" / "c.svg").read_text())
    assert [g.texts() for g in c.groups if "aggregated" in g.classes] == [["×-2"]]


def test_full_and_depth_draw_one_diagram_as_before(tmp_path: Path):
    network = dfc.network(DATA / "nested_modules.yaml")
    out = tmp_path / "full.svg"
    assert render(DATA / "nested_modules.yaml", out, "--full").strip() == f"wrote {out}"
    doc = SvgDoc(out.read_text())
    assert len(doc.edges()) == len(network.architecture.connections) and not (tmp_path / "full.modules").exists()
    render(DATA / "nested_modules.yaml", tmp_path / "d1.svg", "--depth", "1")
    assert not (tmp_path / "d1.modules").exists()
    result = runner.invoke(app, ["render", str(DATA / "nested_modules.yaml"), "-o", str(tmp_path / "x.svg"), "--full", "--depth", "1"])
    assert result.exit_code == 2 and "not both" in result.stderr


def test_module_option_draws_that_modules_overview_and_those_below(tmp_path: Path):
    out = tmp_path / "decision.svg"
    render(DATA / "nested_modules.yaml", out, "--module", "decision")
    doc = SvgDoc(out.read_text())
    assert sorted(g.id for g in doc.nodes()) == ["el-decision.decided", "el-decision.evidence", "el-decision.select", "mod-decision.detect"]
    assert links(doc) == {"mod-decision.detect": "decision.modules/decision.detect.svg"}
    assert sorted(p.name for p in (tmp_path / "decision.modules").iterdir()) == ["decision.detect.svg"]


def test_an_architecture_without_modules_is_one_file(tmp_path: Path):
    out = tmp_path / "wm.png"
    assert render(ROOT / "examples" / "working_memory.yaml", out).strip() == f"wrote {out}"
    assert out.read_bytes().startswith(b"\x89PNG") and not (tmp_path / "wm.modules").exists()
