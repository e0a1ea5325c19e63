"""What the language accepts and what it means: examples, the JSON Schema, `dfc show` round trips,
units, YAML 1.2 scalars, parameters, overrides and presets, modules and ports."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import pytest
import yaml

import dfc
from dfc.graph.network import build_network
from dfc.lang.diagnostics import Diagnostics
from dfc.lang.yamlsource import read_yaml

from lang_helpers import EXAMPLE_FILES, MODULE_FILES, REPO, assert_clean_exit, invoke, parse_diagnostics, write_tree

H = "name: t\ndt: 20 ms\n"


def load_text(tmp_path: Path, text: str, files: dict[str, Any] | None = None, **kwargs):
    write_tree(tmp_path, {"main.yaml": text, **(files or {})})
    return dfc.load(tmp_path / "main.yaml", **kwargs)


def errors_of(tmp_path: Path, text: str, files: dict[str, Any] | None = None, **kwargs) -> list[str]:
    with pytest.raises(dfc.DiagnosticError) as info:
        arch = load_text(tmp_path, text, files, **kwargs)
        build_network(arch)
    return [d.message for d in info.value.diagnostics.errors]


# ------------------------------------------------------------------------------------------------
# Examples and the JSON Schema


@pytest.mark.parametrize("path", EXAMPLE_FILES, ids=[p.name for p in EXAMPLE_FILES])
def test_every_example_validates(path: Path) -> None:
    result = invoke(["validate", str(path)], cwd=REPO)
    assert_clean_exit(result, 0)
    assert f"{path.relative_to(REPO)}: valid" in result.output
    assert not [d for d in parse_diagnostics(result.output) if d.severity == "error"]


def test_all_examples_validate_in_one_run() -> None:
    result = invoke(["validate", *[str(p) for p in EXAMPLE_FILES]], cwd=REPO)
    assert_clean_exit(result, 0)
    assert result.output.count(": valid (") == len(EXAMPLE_FILES)


@pytest.fixture(scope="module")
def json_schema() -> dict[str, Any]:
    result = invoke(["schema"], cwd=REPO)
    assert_clean_exit(result, 0)
    return json.loads(result.output)


def test_schema_is_a_valid_draft_2020_12_schema(json_schema: dict[str, Any]) -> None:
    assert json_schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    jsonschema.Draft202012Validator.check_schema(json_schema)


def test_schema_written_to_a_file_equals_the_printed_one(json_schema: dict[str, Any], tmp_path: Path) -> None:
    result = invoke(["schema", "-o", str(tmp_path / "schema.json")], cwd=tmp_path)
    assert_clean_exit(result, 0)
    assert json.loads((tmp_path / "schema.json").read_text()) == json_schema


@pytest.mark.parametrize("path", EXAMPLE_FILES + MODULE_FILES, ids=[p.name for p in EXAMPLE_FILES + MODULE_FILES])
def test_example_is_valid_against_the_json_schema(path: Path, json_schema: dict[str, Any]) -> None:
    validator = jsonschema.Draft202012Validator(json_schema)
    data = yaml.safe_load(path.read_text())
    problems = []
    for error in validator.iter_errors(data):
        leaves = [error]
        while any(e.context for e in leaves):
            leaves = [c for e in leaves for c in (e.context or [e])]
        reasons = sorted({f"{'/'.join(map(str, leaf.absolute_path))}: {leaf.message[:90]}" for leaf in leaves if "is a required property" not in leaf.message and "was expected" not in leaf.message and "Additional properties" not in leaf.message})
        problems.append(f"{'/'.join(map(str, error.absolute_path))}: " + "; ".join(reasons[:4]))
    assert not problems, f"{path.name} is valid for dfc but not for `dfc schema`:\n" + "\n".join(problems)


def _element_kinds(schema: dict[str, Any]) -> dict[str, dict[str, Any]]:
    elements = schema["properties"]["elements"]
    (item,) = elements["patternProperties"].values() if "patternProperties" in elements else (elements["additionalProperties"],)
    mapping = item["discriminator"]["mapping"]
    return {kind: schema["$defs"][ref.rsplit("/", 1)[-1]] for kind, ref in mapping.items()}


def test_schema_lists_every_element_kind(json_schema: dict[str, Any]) -> None:
    from dfc.lang.schema import SLOTS

    assert set(_element_kinds(json_schema)) == set(SLOTS)


def test_schema_describes_every_property_of_every_element_kind(json_schema: dict[str, Any]) -> None:
    missing = [
        f"{kind}.{name}"
        for kind, definition in sorted(_element_kinds(json_schema).items())
        for name, prop in definition["properties"].items()
        if not prop.get("description")
    ]
    assert not missing, f"{len(missing)} properties without a description (no editor hover text): {', '.join(missing)}"


def test_schema_describes_every_property_of_couplings_kernels_and_sigmoids(json_schema: dict[str, Any]) -> None:
    element_defs = {id(d) for d in _element_kinds(json_schema).values()}
    missing = [
        f"{name}.{prop_name}"
        for name, definition in sorted(json_schema["$defs"].items())
        if id(definition) not in element_defs
        for prop_name, prop in definition.get("properties", {}).items()
        if not prop.get("description")
    ]
    assert not missing, f"{len(missing)} properties without a description: {', '.join(missing)}"


# ------------------------------------------------------------------------------------------------
# `dfc show` round trips


def _show_round_trip(source: Path, tmp_path: Path, *args: str) -> tuple[dict, dict]:
    result = invoke(["show", str(source), *args], cwd=tmp_path)
    assert_clean_exit(result, 0)
    shown = tmp_path / "shown.yaml"
    shown.write_text(result.stdout, encoding="utf-8")
    overrides = [args[i + 1] for i, a in enumerate(args) if a == "-p"]
    return dfc.load(source, overrides=overrides).canonical(), dfc.load(shown).canonical()


@pytest.mark.parametrize("path", EXAMPLE_FILES, ids=[p.name for p in EXAMPLE_FILES])
def test_show_output_loads_back_to_the_same_architecture(path: Path, tmp_path: Path) -> None:
    original, again = _show_round_trip(path, tmp_path)
    assert again == original


def test_show_output_is_self_contained_yaml_without_references(tmp_path: Path) -> None:
    result = invoke(["show", str(REPO / "examples" / "modules_twice.yaml")], cwd=tmp_path)
    assert_clean_exit(result, 0)
    doc = yaml.safe_load(result.stdout)
    assert "${" not in result.stdout
    assert all("file" not in m and "template" not in m for m in doc["modules"].values())
    assert doc["modules"]["strong"]["elements"]["memory"]["resting_level"] == -4
    assert doc["modules"]["weak"]["elements"]["memory"]["resting_level"] == -7


RICH = H.replace("20 ms", "10 ms") + """\
seed: 3
dtype: float32
parameters:
  tau: 4 s
  double_tau: ${2 * tau}
  label: "tau is ${tau}"
  beta: 20
kernels:
  exc: {kind: gauss, amplitude: 2, sigma: [2]}
  hat: {kind: mexican_hat, excitatory: {amplitude: 3, sigma: 2}, inhibitory: {amplitude: -1, sigma: 5}}
templates:
  node:
    parameters: {h: -3}
    elements:
      i: {kind: input_port}
      n: {kind: field, tau: 100 ms, resting_level: "${h}"}
      o: {kind: output_port}
    couplings:
      - {from: i, to: n}
      - {from: n, to: o}
elements:
  s: {kind: gauss_input, shape: [10], center: 5, sigma: 2, cyclic: true}
  u:
    kind: field
    shape: [10]
    tau: 100 ms
    resting_level: -5
    lateral: [exc, hat]
    border: cyclic
    sigmoid: {kind: exp, beta: "${beta}"}
    noise: {strength: 0.1, kernel: exc}
    description: "${label}"
  t: {kind: memory_trace, shape: [10], tau_build: "${tau}", tau_decay: "${double_tau}", initial_file: sub/init.npy}
  ib: {kind: iterative_boost, rate: 0.35 /s, limit: 3}
  hb: {kind: hebbian, pre_shape: [4], post_shape: [10], learning_rate: 2 /s}
  pre: {kind: boost, shape: [4], amplitude: 1}
  g: {kind: gain, factor: 2}
  c: {kind: convolution, kernel: exc, border: reflect}
  sm: {kind: sum}
  pr: {kind: product}
  rs: {kind: resize, shape: [20]}
  proj: {kind: projection, mapping: [drop], compression: max}
  v: {kind: field, shape: [20], tau: 50 ms, resting_level: -5}
  w: {kind: field, tau: 50 ms, resting_level: -5}
modules:
  a: {template: node}
  b: {template: node, parameters: {h: -1}}
  inl:
    parameters: {k: 1.5}
    elements:
      q: {kind: input_port, shape: [10]}
      z: {kind: field, shape: [10], tau: 100 ms, resting_level: -2}
    couplings:
      - {from: q, to: z, gain: "${k}"}
couplings:
  - {from: s, to: u, pipeline: [{kernel: exc, border: cyclic}, {gain: 0.5}]}
  - {from: u, to: t}
  - {from: u, to: g}
  - {from: g, to: c}
  - {from: c, to: sm}
  - {from: s, to: sm}
  - {from: sm, to: pr}
  - {from: pr, to: rs}
  - {from: rs, to: v}
  - {from: u, to: proj}
  - {from: proj, to: ib, slot: ready}
  - {from: pre, to: hb, slot: pre}
  - {from: u, to: hb, slot: post}
  - {from: hb, to: w, output: to_pre, projection: {mapping: [drop], compression: sum}}
  - {from: w, to: a.i}
  - {from: a.o, to: b.i, gain: -1, starts_silent: true}
  - {from: u, to: inl.q, output: activation}
"""


def _rich(tmp_path: Path) -> Path:
    src = tmp_path / "src"
    write_tree(src, {"main.yaml": RICH, "sub/init.npy": lambda p: np.save(p, np.linspace(-2, 0, 10))})
    return src / "main.yaml"


def test_show_round_trip_of_templates_inline_modules_pipelines_and_initial_files(tmp_path: Path) -> None:
    original, again = _show_round_trip(_rich(tmp_path), tmp_path)
    assert again == original


def test_show_round_trip_keeps_command_line_overrides(tmp_path: Path) -> None:
    original, again = _show_round_trip(_rich(tmp_path), tmp_path, "-p", "b.h=-7", "-p", "u.sigmoid.beta=3")
    assert again == original
    assert again["elements"]["b.n"]["resting_level"] == -7
    assert again["elements"]["u"]["sigmoid"]["beta"] == 3


def test_show_round_trip_of_a_literal_dollar_brace(tmp_path: Path) -> None:
    """`$${x}` writes a literal `${x}`; `dfc show` must write it so that it reads back as the same text."""
    src = tmp_path / "src"
    write_tree(src, {"main.yaml": H + 'elements:\n  u: {kind: field, tau: 100 ms, resting_level: -5, description: "costs $${x}"}\n'})
    assert dfc.load(src / "main.yaml").elements["u"].spec.description == "costs ${x}"
    original, again = _show_round_trip(src / "main.yaml", tmp_path)
    assert again == original


# ------------------------------------------------------------------------------------------------
# Units


@pytest.mark.parametrize(
    "written, ms",
    [("20 ms", 20.0), ("0.02 s", 20.0), ("4s", 4000.0), ("1.5 min", 90000.0), ("250 us", 0.25), ("2 sec", 2000.0), ("1 h", 3.6e6), ("1e2 ms", 100.0)],
)
def test_durations_with_units_are_normalised_to_milliseconds(tmp_path: Path, written: str, ms: float) -> None:
    arch = load_text(tmp_path, H + f"elements:\n  u: {{kind: field, tau: {written}, resting_level: -5}}\n")
    assert arch.elements["u"].spec.tau == pytest.approx(ms)


@pytest.mark.parametrize("written, per_ms", [("0.35 /s", 0.35e-3), ("0.5 /ms", 0.5), ("2/s", 2e-3), ("6 /min", 1e-4)])
def test_rates_are_normalised_to_per_millisecond(tmp_path: Path, written: str, per_ms: float) -> None:
    arch = load_text(tmp_path, H + f"elements:\n  r: {{kind: iterative_boost, rate: {written}, limit: 3}}\n")
    assert arch.elements["r"].spec.rate == pytest.approx(per_ms)


def test_dt_with_unit_sets_the_step(tmp_path: Path) -> None:
    arch = load_text(tmp_path, "name: t\ndt: 0.01 s\nelements:\n  u: {kind: field, tau: 100 ms, resting_level: -5}\n")
    assert arch.dt_ms == pytest.approx(10.0)


@pytest.mark.parametrize("text", ["dt: 0.02\n", "dt: 20\n", "dt: 20 ms\nelements:\n  u: {kind: field, tau: 100, resting_level: -5}\n"])
def test_bare_numbers_are_rejected_as_durations(tmp_path: Path, text: str) -> None:
    messages = errors_of(tmp_path, "name: t\n" + text)
    assert any("has no unit" in m for m in messages), messages


def test_bare_number_is_rejected_as_a_rate(tmp_path: Path) -> None:
    messages = errors_of(tmp_path, H + "elements:\n  r: {kind: iterative_boost, rate: 0.35, limit: 3}\n")
    assert any("rate" in m for m in messages), messages


# ------------------------------------------------------------------------------------------------
# YAML 1.2 scalars


def _scalar(text: str) -> Any:
    diag = Diagnostics()
    data, _ = read_yaml(f"value: {text}\n", "f.yaml", diag)
    assert not diag.items, [d.format() for d in diag.items]
    return data["value"]


@pytest.mark.parametrize(
    "text, expected",
    [
        ("1e-3", 0.001),
        ("1e3", 1000.0),
        ("-1.5e-3", -0.0015),
        (".5", 0.5),
        ("-.5", -0.5),
        ("+.5", 0.5),
        ("1.", 1.0),
    ],
)
def test_yaml_12_floats(text: str, expected: float) -> None:
    value = _scalar(text)
    assert isinstance(value, float) and value == expected, repr(value)


@pytest.mark.parametrize("text", ["no", "on", "yes", "off", "y", "n", "No", "ON"])
def test_yaml_11_booleans_stay_strings(text: str) -> None:
    assert _scalar(text) == text


@pytest.mark.parametrize("text, expected", [("true", True), ("false", False), ("True", True), ("FALSE", False)])
def test_yaml_12_booleans(text: str, expected: bool) -> None:
    assert _scalar(text) is expected


@pytest.mark.parametrize("text, expected", [("017", 17), ("0o17", 15), ("0x1F", 31), ("-12", -12), ("1:30", "1:30")])
def test_yaml_12_integers(text: str, expected: Any) -> None:
    value = _scalar(text)
    assert value == expected and type(value) is type(expected), repr(value)


def test_yaml_12_scalars_reach_parameters_unchanged(tmp_path: Path) -> None:
    arch = load_text(tmp_path, H + "parameters:\n  small: 1e-3\n  answer: no\n  switch: on\n  flag: true\n")
    assert arch.parameters == {"small": 0.001, "answer": "no", "switch": "on", "flag": True}
    assert isinstance(arch.parameters["small"], float)


# ------------------------------------------------------------------------------------------------
# Parameters


def test_whole_value_reference_keeps_the_parameters_type(tmp_path: Path) -> None:
    arch = load_text(
        tmp_path,
        H
        + """\
parameters:
  n: 7
  size: [12]
  on: false
  kind_name: field
elements:
  s:
    kind: gauss_input
    shape: ${size}
    center: 5
    sigma: 2
    amplitude: ${n}
    normalize: ${on}
  u:
    kind: ${kind_name}
    shape: ${size}
    tau: 100 ms
    resting_level: -5
couplings:
  - {from: s, to: u}
""",
    )
    assert arch.elements["s"].spec.amplitude == 7.0
    assert arch.elements["s"].spec.shape == [12]
    assert arch.elements["s"].spec.normalize is False
    assert arch.elements["u"].kind == "field"
    assert arch.parameters["n"] == 7 and isinstance(arch.parameters["n"], int)
    assert arch.parameters["size"] == [12] and arch.parameters["on"] is False


def test_reference_inside_text_is_interpolated(tmp_path: Path) -> None:
    arch = load_text(tmp_path, H + "parameters:\n  g: 2\n  tau: 4 s\nelements:\n  u: {kind: field, tau: 100 ms, resting_level: -5, description: 'gain ${g}, tau ${tau}'}\n")
    assert arch.elements["u"].spec.description == "gain 2, tau 4 s"


@pytest.mark.parametrize(
    "expression, ms",
    [("${2 * tau}", 8000.0), ("${tau * 2}", 8000.0), ("${tau / 4}", 1000.0), ("${tau + tau}", 8000.0), ("${tau - short}", 3900.0), ("${(tau + short) * 2}", 8200.0), ("${-tau + 2 * tau}", 4000.0)],
)
def test_arithmetic_with_durations(tmp_path: Path, expression: str, ms: float) -> None:
    arch = load_text(tmp_path, H + f"parameters:\n  tau: 4 s\n  short: 100 ms\nelements:\n  m: {{kind: memory_trace, tau_build: '{expression}', tau_decay: 1 s}}\n")
    assert arch.elements["m"].spec.tau_build == pytest.approx(ms)


def test_duration_divided_by_duration_is_a_plain_number(tmp_path: Path) -> None:
    arch = load_text(tmp_path, H + "parameters:\n  tau: 4 s\n  short: 100 ms\n  ratio: ${tau / short}\n")
    assert arch.parameters["ratio"] == pytest.approx(40.0)


def test_arithmetic_with_plain_numbers(tmp_path: Path) -> None:
    arch = load_text(tmp_path, H + "parameters:\n  h: -5\n  twice: ${2 * h}\n  half: ${h / 2}\n  shifted: ${h + 1.5}\n")
    assert arch.parameters["twice"] == -10 and isinstance(arch.parameters["twice"], int)
    assert arch.parameters["half"] == -2.5
    assert arch.parameters["shifted"] == -3.5


def test_parameters_refer_to_parameters(tmp_path: Path) -> None:
    arch = load_text(tmp_path, H + "parameters:\n  c: ${b}\n  b: ${2 * a}\n  a: 3\nelements:\n  u: {kind: field, tau: 100 ms, resting_level: '${-c}'}\n")
    assert arch.parameters == {"c": 6, "b": 6, "a": 3}
    assert arch.elements["u"].spec.resting_level == -6.0


def test_double_dollar_writes_a_literal_reference(tmp_path: Path) -> None:
    arch = load_text(tmp_path, H + "elements:\n  u: {kind: field, tau: 100 ms, resting_level: -5, description: 'cost $${x} and ${y}'}\nparameters:\n  y: 1\n")
    assert arch.elements["u"].spec.description == "cost ${x} and 1"


def test_parameters_can_set_dt(tmp_path: Path) -> None:
    arch = load_text(tmp_path, "name: t\nparameters:\n  step: 5 ms\ndt: ${step}\n")
    assert arch.dt_ms == 5.0


# ------------------------------------------------------------------------------------------------
# Overrides and presets

MODULE = """\
parameters:
  resting: -4
  tau: 100 ms
elements:
  cue: {kind: input_port, shape: [10]}
  x: {kind: field, shape: [10], tau: "${tau}", resting_level: "${resting}"}
  out: {kind: output_port, shape: [10]}
couplings:
  - {from: cue, to: x}
  - {from: x, to: out}
"""


def _layered(tmp_path: Path, instance_value: bool = True) -> Path:
    given = "\n    parameters: {resting: -3}" if instance_value else ""
    write_tree(
        tmp_path,
        {
            "main.yaml": H + f"parameters:\n  a: 1\nelements:\n  u: {{kind: field, tau: 100 ms, resting_level: -5}}\nmodules:\n  m:\n    file: mod.yaml{given}\n",
            "mod.yaml": MODULE,
            "nested.yaml": "parameters:\n  m:\n    resting: -8\n  u:\n    tau: 50 ms\n  a: 5\n",
            "dotted.yaml": "parameters:\n  m.resting: -8\n  u.tau: 50 ms\n  a: 5\n",
            "later.yaml": "name: later\ndescription: wins over nested.yaml\nparameters:\n  m.resting: -9\n",
        },
    )
    return tmp_path / "main.yaml"


def test_module_default_is_used_when_the_instance_gives_no_value(tmp_path: Path) -> None:
    arch = dfc.load(_layered(tmp_path, instance_value=False))
    assert arch.elements["m.x"].spec.resting_level == -4.0
    assert arch.parameters["m.resting"] == -4


def test_precedence_module_default_instance_preset_command_line(tmp_path: Path) -> None:
    main = _layered(tmp_path)
    assert dfc.load(main).elements["m.x"].spec.resting_level == -3.0
    assert dfc.load(main, presets=[tmp_path / "nested.yaml"]).elements["m.x"].spec.resting_level == -8.0
    arch = dfc.load(main, overrides=["m.resting=-10"], presets=[tmp_path / "nested.yaml"])
    assert arch.elements["m.x"].spec.resting_level == -10.0
    assert arch.parameters["m.resting"] == -10


def test_later_preset_wins_over_earlier_one(tmp_path: Path) -> None:
    main = _layered(tmp_path)
    arch = dfc.load(main, presets=[tmp_path / "nested.yaml", tmp_path / "later.yaml"])
    assert arch.elements["m.x"].spec.resting_level == -9.0
    arch = dfc.load(main, presets=[tmp_path / "later.yaml", tmp_path / "nested.yaml"])
    assert arch.elements["m.x"].spec.resting_level == -8.0


def test_later_command_line_override_wins(tmp_path: Path) -> None:
    arch = dfc.load(_layered(tmp_path), overrides=["a=2", "a=3", "u.sigmoid.beta=10", "u.sigmoid.beta=20"])
    assert arch.parameters["a"] == 3
    assert arch.elements["u"].spec.sigmoid.beta == 20.0


def test_nested_and_dotted_presets_are_equivalent(tmp_path: Path) -> None:
    main = _layered(tmp_path)
    nested = dfc.load(main, presets=[tmp_path / "nested.yaml"]).canonical()
    dotted = dfc.load(main, presets=[tmp_path / "dotted.yaml"]).canonical()
    assert nested == dotted
    assert nested["elements"]["u"]["tau"] == "50 ms"
    assert nested["parameters"]["a"] == 5


def test_override_of_a_module_parameter(tmp_path: Path) -> None:
    arch = dfc.load(_layered(tmp_path), overrides=["m.tau=2s"])
    assert arch.elements["m.x"].spec.tau == 2000.0


def test_override_of_an_element_attribute_inside_a_module(tmp_path: Path) -> None:
    arch = dfc.load(_layered(tmp_path), overrides=["m.x.tau=50 ms"])
    assert arch.elements["m.x"].spec.tau == 50.0
    assert arch.parameters["m.tau"] == "100 ms"  # the parameter itself is untouched


def test_override_of_a_nested_default_attribute(tmp_path: Path) -> None:
    """`u` writes no sigmoid; `-p u.sigmoid.beta=50` changes the default one and keeps its other fields."""
    arch = dfc.load(_layered(tmp_path), overrides=["u.sigmoid.beta=50"])
    sigmoid = arch.elements["u"].spec.sigmoid
    assert (sigmoid.kind, sigmoid.beta, sigmoid.threshold) == ("abs", 50.0, 0.0)


def test_override_of_a_noise_shorthand_attribute(tmp_path: Path) -> None:
    arch = dfc.load(_layered(tmp_path), overrides=["u.noise.strength=0.3"])
    assert arch.elements["u"].spec.noise.strength == 0.3


def test_override_values_are_yaml_scalars(tmp_path: Path) -> None:
    arch = dfc.load(_layered(tmp_path), overrides=["a=-2"])
    assert arch.parameters["a"] == -2 and isinstance(arch.parameters["a"], int)
    arch = dfc.load(_layered(tmp_path), overrides=["a=no"])
    assert arch.parameters["a"] == "no"


def test_cli_overrides_and_presets_reach_validation(tmp_path: Path) -> None:
    write_tree(tmp_path, {"main.yaml": H + "elements:\n  u: {kind: field, tau: 5 ms, resting_level: -5}\n", "fix.yaml": "parameters:\n  u.tau: 100 ms\n"})
    assert invoke(["validate", "main.yaml"], cwd=tmp_path).exit_code == 1
    assert_clean_exit(invoke(["validate", "main.yaml", "-p", "u.tau=100 ms"], cwd=tmp_path), 0)
    assert_clean_exit(invoke(["validate", "main.yaml", "--preset", "fix.yaml"], cwd=tmp_path), 0)
    assert invoke(["validate", "main.yaml", "--preset", "fix.yaml", "-p", "u.tau=5 ms"], cwd=tmp_path).exit_code == 1


# ------------------------------------------------------------------------------------------------
# Modules


def test_same_module_twice_with_different_parameters_gives_different_elements() -> None:
    arch = dfc.load(REPO / "examples" / "modules_twice.yaml")
    strong, weak = arch.elements["strong.memory"], arch.elements["weak.memory"]
    assert strong.spec.resting_level == -4.0 and weak.spec.resting_level == -7.0
    assert strong.module == "strong" and weak.module == "weak"
    assert {p for p in arch.elements if p.endswith(".memory")} == {"strong.memory", "weak.memory"}
    gains = {c.target: c.steps[0].gain for c in arch.connections if c.source.endswith(".cue")}
    assert gains == {"strong.memory": 1.0, "weak.memory": 0.8}
    assert arch.parameters["strong.resting_level"] == -4 and arch.parameters["weak.resting_level"] == -7
    assert set(arch.modules) == {"", "strong", "weak"}


def test_ports_carry_couplings_across_module_boundaries() -> None:
    arch = dfc.load(REPO / "examples" / "modules_twice.yaml")
    links = {(c.source, c.target) for c in arch.connections}
    assert {("cue", "strong.cue"), ("cue", "weak.cue"), ("strong.cue", "strong.memory"), ("strong.memory", "strong.remembered"), ("strong.remembered", "readout")} <= links
    net = build_network(arch)
    assert net.nodes["strong.remembered"].shape == (100,)


def test_file_modules_are_relative_to_the_including_file(tmp_path: Path) -> None:
    write_tree(
        tmp_path,
        {
            "arch/main.yaml": H + "modules:\n  outer: {file: parts/outer.yaml}\nelements:\n  b: {kind: boost, shape: [10], amplitude: 1}\n  r: {kind: field, shape: [10], tau: 100 ms, resting_level: -5}\ncouplings:\n  - {from: b, to: outer.inp}\n  - {from: outer.out, to: r}\n",
            "arch/parts/outer.yaml": "elements:\n  inp: {kind: input_port, shape: [10]}\n  out: {kind: output_port, shape: [10]}\nmodules:\n  inner: {file: leaf/mod.yaml}\ncouplings:\n  - {from: inp, to: inner.cue}\n  - {from: inner.out, to: out}\n",
            "arch/parts/leaf/mod.yaml": MODULE,
            "elsewhere/.keep": "",
        },
    )
    arch = dfc.load(tmp_path / "arch" / "main.yaml")
    assert "outer.inner.x" in arch.elements
    assert arch.modules["outer.inner"].file.endswith(str(Path("parts") / "leaf" / "mod.yaml"))
    links = {(c.source, c.target) for c in arch.connections}
    assert {("b", "outer.inp"), ("outer.inp", "outer.inner.cue"), ("outer.inner.out", "outer.out"), ("outer.out", "r")} <= links
    result = invoke(["validate", str(tmp_path / "arch" / "main.yaml")], cwd=tmp_path / "elsewhere")
    assert_clean_exit(result, 0)


def test_templates_instantiate_with_their_own_parameters(tmp_path: Path) -> None:
    arch = load_text(
        tmp_path,
        H
        + "templates:\n  node:\n    parameters: {h: -3}\n    elements:\n      n: {kind: field, tau: 100 ms, resting_level: '${h}'}\n"
        + "modules:\n  a: {template: node}\n  b: {template: node, parameters: {h: -1}}\n",
    )
    assert arch.elements["a.n"].spec.resting_level == -3.0
    assert arch.elements["b.n"].spec.resting_level == -1.0


def test_template_is_not_validated_until_used(tmp_path: Path) -> None:
    arch = load_text(tmp_path, H + "templates:\n  broken:\n    elements:\n      n: {kind: nonsense}\nelements:\n  u: {kind: field, tau: 100 ms, resting_level: -5}\n")
    assert set(arch.elements) == {"u"}


def test_inline_module_with_its_own_parameters(tmp_path: Path) -> None:
    arch = load_text(
        tmp_path,
        H
        + "modules:\n  m:\n    parameters: {k: 1.5}\n    elements:\n      q: {kind: input_port}\n      z: {kind: field, tau: 100 ms, resting_level: -2}\n    couplings:\n      - {from: q, to: z, gain: '${k}'}\n",
    )
    assert "m.z" in arch.elements
    [conn] = [c for c in arch.connections if c.target == "m.z"]
    assert conn.steps[0].gain == 1.5


def test_parent_parameters_flow_into_a_module_through_its_instance_parameters(tmp_path: Path) -> None:
    arch = load_text(tmp_path, H + "parameters:\n  h: -6\nmodules:\n  m:\n    file: mod.yaml\n    parameters: {resting: '${h}'}\n", {"mod.yaml": MODULE}, overrides=["h=-2"])
    assert arch.elements["m.x"].spec.resting_level == -2.0


def test_module_parameters_are_local_to_the_module(tmp_path: Path) -> None:
    arch = load_text(tmp_path, H + "parameters:\n  resting: 99\nmodules:\n  m: {file: mod.yaml}\n", {"mod.yaml": MODULE})
    assert arch.elements["m.x"].spec.resting_level == -4.0
    assert arch.parameters["resting"] == 99 and arch.parameters["m.resting"] == -4


# ------------------------------------------------------------------------------------------------
# Diagnostics of the language, seen through the API


def test_duplicate_keys_are_reported_with_both_lines(tmp_path: Path) -> None:
    write_tree(tmp_path, {"main.yaml": H + "parameters:\n  a: 1\n  b: 2\n  a: 3\n"})
    diag = Diagnostics()
    with pytest.raises(dfc.DiagnosticError):
        dfc.load(tmp_path / "main.yaml", diagnostics=diag)
    [dup] = [d for d in diag.errors if d.code == "duplicate-key"]
    assert dup.location.line == 6 and dup.location.column == 3
    assert "line 4" in dup.hint


def test_load_raises_diagnostic_error_listing_every_error(tmp_path: Path) -> None:
    messages = errors_of(tmp_path, H + "elements:\n  u: {kind: field, tau: 100 ms, resting_levl: -5}\n  v: {kind: feild}\n")
    assert any("resting_levl" in m for m in messages) and any("feild" in m for m in messages)


def test_warnings_stay_in_the_diagnostics_of_a_valid_architecture(tmp_path: Path) -> None:
    write_tree(tmp_path, {"main.yaml": H + "elements:\n  u: {kind: field, tau: 30 ms, resting_level: -5}\n"})
    diag = Diagnostics()
    build_network(dfc.load(tmp_path / "main.yaml", diagnostics=diag), diag)
    assert [d.code for d in diag.items] == ["coarse"]
    assert diag.items[0].location.line == 4


def test_unused_parameters_and_kernels_are_warnings_at_their_line(tmp_path: Path) -> None:
    write_tree(tmp_path, {
        "main.yaml": """\
            name: unused
            dt: 20 ms
            parameters:
              h: -5
              sigma: 2
              width: ${sigma}
              spare: 7
              chain_a: ${chain_b}
              chain_b: 1
            kernels:
              g: {kind: gauss, sigma: "${width}"}
              spare_kernel: {kind: gauss, sigma: 3}
            elements:
              u: {kind: field, shape: [20], tau: 100 ms, resting_level: "${h}", lateral: g}
            modules:
              m: {template: leaf, parameters: {tau: 50 ms}}
            templates:
              leaf:
                parameters: {tau: 10 ms, unused_inner: 1}
                elements:
                  v: {kind: field, tau: "${tau}", resting_level: -1}
        """,
    })
    result = invoke(["validate", "main.yaml"], cwd=tmp_path)
    reported = [d for d in parse_diagnostics(result.output) if "not used" in d.message]
    assert {(d.line, d.message) for d in reported} == {
        (7, "parameter `spare` is not used"),
        (8, "parameter `chain_a` is not used"),
        (9, "parameter `chain_b` is not used"),  # used only by an unused parameter
        (12, "kernel `spare_kernel` is not used"),
        (19, "parameter `unused_inner` of module `m` is not used"),
    }, result.output
    assert all(d.severity == "warning" and d.hint for d in reported)
    assert_clean_exit(result, 0)


def test_overrides_reach_list_items_by_index(tmp_path: Path) -> None:
    write_tree(tmp_path, {
        "main.yaml": """\
            name: lists
            dt: 20 ms
            kernels:
              g: {kind: gauss, sigma: 2}
            elements:
              u: {kind: field, shape: [20], tau: 100 ms, resting_level: -5, lateral: [g, {kind: gauss, sigma: 4, amplitude: -1}]}
        """,
    })
    arch = dfc.load(tmp_path / "main.yaml", ["u.lateral.1.sigma=5"])
    lateral = arch.elements["u"].spec.lateral
    assert lateral[1].sigma == [5.0] and lateral[1].amplitude == -1.0 and lateral[0].sigma == [2.0]
    arch = dfc.load(tmp_path / "main.yaml", ["u.lateral.0={kind: box, width: 3}"])
    assert arch.elements["u"].spec.lateral[0].kind == "box"
    for override, message, hint in (
        ("u.lateral.sigma=5", "`lateral` is a list of 2 item(s); `sigma` is not one of its indices", "-p u.lateral.0.sigma=..."),
        ("u.lateral.7.sigma=5", "`7` is not one of its indices", "-p u.lateral.0.sigma=..."),
        ("u.lateral.0.sigma=5", "item 0 of `lateral` is `g`, not a mapping", "kernels:"),
    ):
        result = invoke(["validate", "main.yaml", "-p", override], cwd=tmp_path)
        assert_clean_exit(result, 1)
        (reported,) = [d for d in parse_diagnostics(result.output) if d.severity == "error"]
        assert message in reported.message and hint in reported.hint, result.output
        assert "not used" not in result.output  # an invalid element does not make its kernels look unused
