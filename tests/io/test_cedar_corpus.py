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
    "cedar_example_epuck_braitenberg.json": (1.0, {"cedar.processing.steps.Component"}),
    "cedar_plugins_object_recognition_backward_path.json": (20.0, {"cedar.proc.steps.CrossCorrelation"}),  # no trigger: 20 ms, said in the report
    "cedar_tutorial_first_architecture_step_2.json": (1.0, set()),
}
STOPS: dict[str, list[str]] = {}  # file -> the classes it still needs, each named in the error (none today)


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
        if row.kind in ("field", "memory_trace", "space_to_rate_code"):
            path = row.file[: -len(".yaml")].replace("/", ".") + "." + row.names[0] if row.file != "main.yaml" else row.names[0]
            assert np.isfinite(compiled.read(path, "activation")).all(), row.cedar


@pytest.mark.skipif(not STOPS, reason="every corpus file imports today")
@pytest.mark.parametrize("name", sorted(STOPS) or ["-"])
def test_stops_naming_what_it_needs(tmp_path, name):
    with pytest.raises(CedarImportError) as error:
        import_cedar(CORPUS / name, tmp_path / "out")
    for cls in STOPS[name]:
        assert f"`{cls}` is not importable yet: its semantics are written" in str(error.value)
    assert "unknown step type" not in str(error.value) and "CrossCorrelation" not in str(error.value)  # a dotted plugin: a port
    assert not (tmp_path / "out").exists()


def test_the_epuck_braitenberg_vehicle_drives_its_wheels_from_its_ir_sensors(tmp_path):
    """MatrixSlice [5, 8) and [0, 3) of the 8 IR values (the port's size: the largest the slices need), each
    averaged, through the linear transfer functions and gains of 0.001, then a 0-D `kernel` convolution of each
    one-cell box: wheels = 0.001 * (mean of IR 5..7, mean of IR 0..2)."""
    report = import_cedar(CORPUS / "cedar_example_epuck_braitenberg.json", tmp_path / "out")
    assert {r.cedar: r.kind for r in report.rows}["new Convolution"] == "product"
    compiled = dfc.compile(dfc.load(tmp_path / "out" / "main.yaml"))
    ir = np.array([10.0, 20.0, 60.0, 0.0, 5.0, 300.0, 90.0, 30.0])
    compiled.set_input("sensors", ir)
    compiled.step()
    assert compiled.read("sensors").shape == (1, 8)
    assert np.abs(compiled.read("wheels")[0] - 0.001 * np.array([ir[5:8].mean(), ir[0:3].mean()])).max() <= 1e-15


def test_a_file_without_triggers_runs_at_cedars_default_step_and_says_so(tmp_path):
    report = import_cedar(CORPUS / "cedar_plugins_object_recognition_backward_path.json", tmp_path / "out")
    main = (tmp_path / "out" / "main.yaml").read_text()
    assert "the file has no triggers" in main and any("the file has no triggers" in n for n in report.notes)
    assert "20 ms" in main


def test_the_tutorials_peak_readout_reads_the_peak_position(tmp_path):
    """Tutorial step 2: a SpaceToRateCode (lowerLimit 0, upperLimit 49) reads the 50 cells of the association
    field projected onto its first dimension; it holds 0 while no peak forms (s = 0) and relaxes towards the
    centre of mass of what it reads: the same numbers as dfc.semantics.cedar.rate_code, step by step."""
    from dfc.semantics.cedar.rate_code import ramp, space_to_rate_step

    import_cedar(CORPUS / "cedar_tutorial_first_architecture_step_2.json", tmp_path / "out")
    compiled = dfc.compile(dfc.load(tmp_path / "out" / "main.yaml"))
    x, positions = 0.0, ramp(50, 0.0, 49.0)
    for _ in range(50):
        a = compiled.read("association")[0].sum(axis=1)  # f(u) now, projected (SUM over dimension 1): what the readout reads next
        compiled.step()
        x = space_to_rate_step(x, a, positions, 1.0, 100.0)
        assert abs(compiled.read("peak_readout")[0] - x) <= 1e-9 * max(1.0, abs(x))
