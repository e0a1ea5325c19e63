"""``dfc import-cedar`` on public Cedar architecture files (tests/io/cedar_corpus/, origins in SOURCES.md), as
a new user would run it: no --dt, no edit. Each file either imports, validates and runs a few steps with every
value finite, or stops with the error this test expects — which names what the file still needs (docs/import-cedar.md).
When a pending class gets its kind, its file moves from STOPS to RUNS here.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import dfc
from dfc.io.cedar import CedarImportError, import_cedar

CORPUS = Path(__file__).with_name("cedar_corpus")
RUNS = {  # file -> (dt in ms, Cedar classes that became ports)
    "cedar_tutorial_first_architecture_step_1.json": (1.0, set()),
    "cedar_tutorial_second_architecture.json": (1.0, {"cedar.processing.sources.Picture", "cedar.processing.steps.ColorConversion", "cedar.processing.steps.ChannelSplit"}),
    "cedar_template_elementary_behavior.json": (1.0, set()),
}
STOPS = {  # file -> the classes it still needs, each named in the error
    "cedar_tutorial_first_architecture_step_2.json": ["cedar.dynamics.SpaceToRateCode"],
    "cedar_example_epuck_braitenberg.json": ["cedar.processing.MatrixSlice"],
    "cedar_plugins_object_recognition_backward_path.json": ["cedar.processing.Normalization", "cedar.processing.RemoveMean"],
}


def test_every_fixture_is_listed_with_its_origin():
    files = sorted(p.name for p in CORPUS.glob("*.json"))
    assert files == sorted([*RUNS, *STOPS])
    sources = (CORPUS / "SOURCES.md").read_text()
    assert all(f"`{name}`" in sources for name in files)


@pytest.mark.parametrize("name", sorted(RUNS))
def test_imports_validates_and_runs(tmp_path, name):
    dt_ms, ports = RUNS[name]
    report = import_cedar(CORPUS / name, tmp_path / "out")  # validated by dfc's own loader and graph checks
    assert {r.cls for r in report.rows if "port" in r.kind} == ports
    if ports:
        assert "became ports" in report.table()
    arch = dfc.load(tmp_path / "out" / "main.yaml")
    assert arch.dt_ms == dt_ms
    compiled = dfc.compile(arch)
    compiled.run(20)
    for row in report.rows:
        if row.kind in ("field", "memory_trace"):
            path = row.file[: -len(".yaml")].replace("/", ".") + "." + row.names[0] if row.file != "main.yaml" else row.names[0]
            assert np.isfinite(compiled.read(path, "activation")).all(), row.cedar


@pytest.mark.parametrize("name", sorted(STOPS))
def test_stops_naming_what_it_needs(tmp_path, name):
    with pytest.raises(CedarImportError) as error:
        import_cedar(CORPUS / name, tmp_path / "out")
    for cls in STOPS[name]:
        assert f"`{cls}` is not importable yet: its semantics are written" in str(error.value)
    assert "unknown step type" not in str(error.value) and "CrossCorrelation" not in str(error.value)  # a dotted plugin: a port
    assert not (tmp_path / "out").exists()
