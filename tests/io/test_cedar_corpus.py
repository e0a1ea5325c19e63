"""``dfc import-cedar`` on public Cedar architecture files (tests/io/cedar_corpus/, origins in SOURCES.md), as
a new user would run it: no --dt, no edit. Each file either imports, validates and runs a few steps with every
value finite (RUNS), or stops today with an error that names what the file still needs (FAILS; docs/cedar-corpus.md).
Each FAILS file also has a strict xfail run: when what it needs lands, that test passes, pytest reports the XPASS
as a failure, and the file moves from FAILS to RUNS here.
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
    "cedar_unittest_neural_field_network.json": (1.0, set()),  # a 3-D field, no lateral kernel; "step size": "1", loop mode Fixed: 1 ms
    "cedar_unittest_step_parameter_linking.json": (20.0, set()),  # no trigger; its `parameter links` are noted, not imported
    "cedar_unittest_processing_steps.json": (20.0, set()),  # sources only: Boost, GaussInput 1-D, 2-D, 3-D
    "cedar_template_field_templates.json": (20.0, set()),  # Cedar's field templates: 1-D, 3-D (FFTW, cyclic), two groups of 2-D fields
    "cedar_unittest_double_trigger.json": (1.0, set()),  # two triggers of the same step (1 ms each); a 1-D Gauss projected to 3-D
    "cedar_perf_component_multiply_base.json": (20.0, set()),  # ComponentMultiply of two 2-D and of two 3-D (50^3) Gauss inputs
    "cedar_unittest_connecting_projection.json": (1.0, set()),  # a Convolution by a computed kernel (its `kernel` input): kernel_convolution
    "cedar_unittest_gui_group.json": (1.0, set()),  # a subgroup saved under Cedar's older key `networks`
    "cedar_unittest_group_template.json": (20.0, set()),  # a group of two gains between an input and an output connector, nothing else
    "cedar_perf_projection_base.json": (20.0, set()),  # an empty mapping of a one-cell GaussInput: 0-D to 0-D, as in Cedar
    "cedar_example_attractor_dynamics_test_kuka.json": (1.0, {  # Norm, Switch, LinearDynamics, SinusDynamics; one-cell boxes are 0-D
        "cedar.processing.steps.Component", "cedar.processing.steps.ForwardKinematics", "cedar.processing.steps.PseudoInverseKinematics",
        "cedar.processing.steps.RotationOnPlane"}),
}
FAILS = {  # file -> what it needs, each named in today's error (the text the test looks for)
    "cedar_plugins_steering_filter_processing.json": ["kernel type `cedar.aux.kernel.SteerableKernel` is not supported"],
    "cedar_unittest_architecture_loading.json": [  # a Cedar file from before the parameter renaming (`LoopTime`, `restingLevel`, `tau`)
        "no trigger gives a step size with a time unit (trigger `trigger` (no loop mode)",
    ],
    "cedar_template_python.json": ["unknown step type `cedar.processing.steps.PythonScript`"],  # Cedar's template of a Python step (its code runs in Cedar)
    "cedar_plugins_object_recognition_forward_path.json": [  # the first that stops it; docs/cedar-corpus.md lists what comes next
        "a group linked from `plugin://ObjectRecognitionPlugins/group_templates/steering_filter_processing.json`",
    ],
}


def test_every_fixture_is_listed_with_its_origin():
    files = sorted(p.name for p in CORPUS.glob("*.json"))
    assert files == sorted([*RUNS, *FAILS])
    sources = (CORPUS / "SOURCES.md").read_text()
    assert all(f"`{name}`" in sources for name in files)
    table = (Path(__file__).parents[2] / "docs" / "cedar-corpus.md").read_text()  # the table of every file found
    assert [name for name in files if f"`{name}`" not in table] == []


def _import_and_run(name: str, out: Path):
    """Import (dfc's own loader and graph checks validate what it writes), compile, run 20 steps; every field finite."""
    report = import_cedar(CORPUS / name, out)
    arch = dfc.load(out / "main.yaml")
    compiled = dfc.compile(arch)
    compiled.run(20)
    for row in report.rows:
        if row.kind in ("field", "memory_trace", "space_to_rate_code"):
            path = row.file[: -len(".yaml")].replace("/", ".") + "." + row.names[0] if row.file != "main.yaml" else row.names[0]
            assert np.isfinite(compiled.read(path, "activation")).all(), row.cedar
    return report, arch


@pytest.mark.parametrize("name", sorted(RUNS))
def test_imports_validates_and_runs(tmp_path, name):
    dt_ms, ports = RUNS[name]
    report, arch = _import_and_run(name, tmp_path / "out")
    assert {r.cls for r in report.rows if "port" in r.kind} == ports
    if ports:
        assert "became ports" in report.table()
    assert arch.dt_ms == dt_ms


@pytest.mark.parametrize("name", sorted(FAILS))
def test_fails_today_naming_what_it_needs(tmp_path, name):
    with pytest.raises(CedarImportError) as error:
        import_cedar(CORPUS / name, tmp_path / "out")
    for needed in FAILS[name]:
        assert needed in str(error.value)
    assert "internal error" not in str(error.value)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.xfail(strict=True, raises=CedarImportError, reason="needs: " + "; ".join(FAILS[n]))) for n in sorted(FAILS)])
def test_imports_and_runs_once_what_it_needs_lands(tmp_path, name):
    _import_and_run(name, tmp_path / "out")


def test_the_epuck_braitenberg_vehicle_drives_its_wheels_from_its_ir_sensors(tmp_path):
    """MatrixSlice [5, 8) and [0, 3) of the 8 IR values (the port's size: the largest the slices need), each
    averaged, through the linear transfer functions and gains of 0.001, then a 0-D `kernel` convolution of each
    one-cell box: wheels = 0.001 * (mean of IR 5..7, mean of IR 0..2)."""
    report = import_cedar(CORPUS / "cedar_example_epuck_braitenberg.json", tmp_path / "out")
    assert {r.cedar: r.kind for r in report.rows}["new Convolution"] == "kernel_convolution"  # its 0-D `kernel` input: k·x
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


def test_a_parameter_name_the_importer_does_not_know_is_not_silently_replaced_by_the_default(tmp_path):
    """Cedar's names from before the renaming (`restingLevel` for `resting level`) or a typo: a parameter that would
    take Cedar's default while the step holds an unread key of nearly its name stops the import, naming both."""
    source = (CORPUS / "cedar_unittest_neural_field_network.json").read_text()
    assert '"resting level": "-5"' in source
    for written in ("resting levl", "restingLevel"):
        (tmp_path / "typo.json").write_text(source.replace('"resting level": "-5"', f'"{written}": "-3"'))
        with pytest.raises(CedarImportError, match=f"`{written}` is not one dfc reads, and `resting level` is missing"):
            import_cedar(tmp_path / "typo.json", tmp_path / "out", force=True)
    (tmp_path / "extra.json").write_text(source.replace('"resting level": "-5"', '"resting level": "-5", "my note": "x"'))
    import_cedar(tmp_path / "extra.json", tmp_path / "out", force=True)  # an unread key of no parameter's name is left alone


def test_the_kuka_example_runs_two_seconds_off_the_robot(tmp_path):
    """Cedar's attractor-dynamics KUKA example with its robot steps as unbound ports (0): 2 s at 1 ms, every element
    finite; the Amari clock's two 0-D nodes are driven by its one-cell boxes (0-D, as in Cedar)."""
    import_cedar(CORPUS / "cedar_example_attractor_dynamics_test_kuka.json", tmp_path / "out")
    arch = dfc.load(tmp_path / "out" / "main.yaml")
    compiled = dfc.compile(arch)
    compiled.run(2000)
    for name in ("Amari_Clock.node", "Amari_Clock.node_2", "Target_Acquisition_Dynamics.Norm", "zero_speed_fix.Switch", "bouncing_fix.Norm_3"):
        assert np.isfinite(compiled.read(name)).all(), name
    assert compiled.read("Amari_Clock.node", "activation").shape == (1,)  # 0-D
