"""Fuzzing the language layer: mutate valid architectures (their text and their data) at random; loading
and building the graph must either succeed or raise ``DiagnosticError`` whose diagnostics point at a
file and a line, never any other exception. The CLI must never report an internal error (exit 3)."""

from __future__ import annotations

import copy
import shutil
import tempfile
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, Phase, given, note, settings
from hypothesis import strategies as st

import dfc
from dfc.graph.network import build_network
from dfc.lang.diagnostics import Diagnostic, Diagnostics
from dfc.lang.schema import OUTPUTS, SLOTS

from lang_helpers import EXAMPLE_FILES, EXAMPLES, invoke

MODULE_NAME = "modules/memory_module.yaml"
MODULE_TEXT = (EXAMPLES / MODULE_NAME).read_text(encoding="utf-8")
TEXTS = {p.name: p.read_text(encoding="utf-8") for p in EXAMPLE_FILES}
# What to mutate: each example's own file, and the module file included by modules_twice.yaml.
TARGETS = [(name, "main") for name in sorted(TEXTS)] + [("modules_twice.yaml", "module")]

FUZZ = settings(max_examples=250, deadline=None, database=None, report_multiple_bugs=False, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
# Running the CLI or the compiler is slow enough that shrinking a failure would take most of the
# budget; those tests report the failing input unshrunk (it is small anyway, and printed by `note`).
NO_SHRINK = [Phase.explicit, Phase.reuse, Phase.generate]
CLI_FUZZ = settings(max_examples=40, deadline=None, database=None, report_multiple_bugs=False, phases=NO_SHRINK, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

# Diagnostics about a file as a whole (it is empty, missing or unreadable) need no line.
WHOLE_FILE = ("the file is empty", "file not found:", "cannot read ")

# ------------------------------------------------------------------------------------------------
# Strategies

_chars = st.characters(blacklist_categories=("Cs",))
_yaml_bits = st.sampled_from(
    list(":{}[]-#&*!|>'\"%@`$,?~= \t\n\r\\") + ["${", "}", "${x}", "$${", "\n  ", "\n- ", "- ", ": ", " ms", " s", " /s", "0", "-1", "1e9", "\ufeff", "é", "\x00", "\x07", "\u2028"]
)
INSERTION = st.lists(st.one_of(_yaml_bits, _chars), min_size=1, max_size=6).map("".join)

INTERESTING = [
    "${x}", "${stimulus_strength}", "${resting_level}", "${cue_gain * 2}", "${tau * tau}", "${1 / 0}", "$${x}", "${", "20 ms", "-5 s", "0 ms",
    "0.35 /s", "1e-3", "no", "field", "gain", "gauss", "dog", "drop", "sum", "input_port", "output_port", "a.b", "a b", "strong.cue",
    "weak.remembered", "strong.memory", "u", "memory", "stimulus", "cue", MODULE_NAME, "missing.yaml", "main.yaml", "", " ",
]
KEYS = st.one_of(
    st.sampled_from(
        ["kind", "shape", "tau", "resting_level", "from", "to", "slot", "output", "gain", "kernel", "projection", "mapping", "pipeline",
         "file", "template", "parameters", "elements", "couplings", "modules", "templates", "kernels", "sigma", "amplitude", "initial",
         "initial_file", "border", "noise", "lateral", "dt", "name", "x", "1", "a b", "a.b", "strong", "cue"]
    ),
    st.text(_chars, max_size=8),
)
SCALARS = st.one_of(
    st.none(), st.booleans(), st.integers(-10**6, 10**6), st.floats(), st.text(_chars, max_size=12), st.sampled_from(INTERESTING)
)
VALUES = st.recursive(SCALARS, lambda inner: st.lists(inner, max_size=3) | st.dictionaries(KEYS, inner, max_size=3), max_leaves=6)


def _paths(data: Any, path: tuple = ()) -> list[tuple]:
    out = []
    if isinstance(data, dict):
        for key, value in data.items():
            out.append(path + (key,))
            out.extend(_paths(value, path + (key,)))
    elif isinstance(data, list):
        for i, value in enumerate(data):
            out.append(path + (i,))
            out.extend(_paths(value, path + (i,)))
    return out


def _parent(data: Any, path: tuple) -> Any:
    for part in path[:-1]:
        data = data[part]
    return data


@st.composite
def text_mutant(draw, text: str) -> str:
    """1-3 of: delete, duplicate or swap lines, truncate, insert characters, delete a span."""
    for _ in range(draw(st.integers(1, 3))):
        lines = text.split("\n")
        op = draw(st.sampled_from(["delete_line", "duplicate_line", "swap_lines", "truncate", "insert", "delete_span"]))
        if op == "delete_line":
            del lines[draw(st.integers(0, len(lines) - 1))]
            text = "\n".join(lines)
        elif op == "duplicate_line":
            i = draw(st.integers(0, len(lines) - 1))
            lines.insert(i, lines[i])
            text = "\n".join(lines)
        elif op == "swap_lines":
            i, j = draw(st.integers(0, len(lines) - 1)), draw(st.integers(0, len(lines) - 1))
            lines[i], lines[j] = lines[j], lines[i]
            text = "\n".join(lines)
        elif op == "truncate":
            text = text[: draw(st.integers(0, len(text)))]
        elif op == "insert":
            i = draw(st.integers(0, len(text)))
            text = text[:i] + draw(INSERTION) + text[i:]
        else:
            i = draw(st.integers(0, len(text)))
            text = text[:i] + text[i + draw(st.integers(1, 12)):]
    return text


@st.composite
def data_mutant(draw, text: str) -> str:
    """1-3 of: delete a key or item, rename a key, replace a value (scalar, list, mapping, `${name}`, ...)."""
    data = yaml.safe_load(text)
    for _ in range(draw(st.integers(1, 3))):
        paths = _paths(data)
        if not paths or not isinstance(data, (dict, list)):
            break
        path = draw(st.sampled_from(paths))
        parent, key = _parent(data, path), path[-1]
        op = draw(st.sampled_from(["delete", "rename", "replace", "replace", "reference", "copy"]))
        if op == "delete":
            del parent[key]
        elif op == "rename" and isinstance(parent, dict):
            value = parent.pop(key)
            parent[draw(KEYS)] = value
        elif op == "reference":
            parent[key] = "${" + draw(st.sampled_from(["x", "stimulus_strength", "resting_level", "cue_gain", "tau", "a.b", ""])) + "}"
        elif op == "copy":  # a value that is valid somewhere else in the file, put here
            source = draw(st.sampled_from(paths))
            parent[key] = copy.deepcopy(_parent(data, source)[source[-1]])
        else:
            parent[key] = draw(VALUES)
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True)


# ------------------------------------------------------------------------------------------------
# The property


@pytest.fixture(scope="module")
def scratch(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("fuzz")


def _materialise(scratch: Path, main_text: str, module_text: str) -> tuple[Path, Path]:
    root = Path(tempfile.mkdtemp(dir=scratch))
    (root / "modules").mkdir()
    (root / "main.yaml").write_text(main_text, encoding="utf-8")
    (root / MODULE_NAME).write_text(module_text, encoding="utf-8")
    return root, root / "main.yaml"


def _located_in(diagnostic: Diagnostic, root: Path) -> bool:
    path = Path(diagnostic.location.file)
    path = path if path.is_absolute() else Path.cwd() / path
    try:
        path.resolve().relative_to(root.resolve())
    except ValueError:
        return False
    return True


def assert_load_gives_diagnostics_only(main: Path, root: Path, overrides: list[str] | None = None, presets: list[Path] | None = None) -> None:
    diag = Diagnostics()
    try:
        arch = dfc.load(main, overrides=overrides, presets=presets, diagnostics=diag)
        build_network(arch, diag)
    except dfc.DiagnosticError as exc:
        assert exc.diagnostics.has_errors(), "DiagnosticError without an error"
        items = exc.diagnostics.items
    else:
        items = diag.items
    for d in items:
        note(d.format())
        assert d.location.file, f"diagnostic without a file: {d.format()}"
        if d.location.file.startswith("<command line>"):
            continue
        if d.message.startswith(WHOLE_FILE):
            continue
        assert d.location.line >= 1 and d.location.column >= 1, f"diagnostic about the content without a line: {d.format()}"
        assert _located_in(d, root), f"diagnostic located outside the architecture's files: {d.format()}"


def _mutated(data, strategy) -> tuple[str, str]:
    example, which = data.draw(st.sampled_from(TARGETS), label="target")
    main_text, module_text = TEXTS[example], MODULE_TEXT
    if which == "main":
        main_text = data.draw(strategy(main_text), label="main.yaml")
    else:
        module_text = data.draw(strategy(module_text), label=MODULE_NAME)
    return main_text, module_text


@FUZZ
@given(data=st.data())
def test_text_mutants_load_or_give_located_diagnostics(scratch: Path, data) -> None:
    main_text, module_text = _mutated(data, text_mutant)
    root, main = _materialise(scratch, main_text, module_text)
    try:
        assert_load_gives_diagnostics_only(main, root)
    finally:
        shutil.rmtree(root, ignore_errors=True)


@FUZZ
@given(data=st.data())
def test_data_mutants_load_or_give_located_diagnostics(scratch: Path, data) -> None:
    main_text, module_text = _mutated(data, data_mutant)
    root, main = _materialise(scratch, main_text, module_text)
    try:
        assert_load_gives_diagnostics_only(main, root)
    finally:
        shutil.rmtree(root, ignore_errors=True)


OVERRIDE_KEYS = st.one_of(
    st.sampled_from(["strong.resting_level", "weak.cue_gain", "strong.memory.tau", "strong.memory.sigmoid.beta", "readout.tau", "readout.noise", "cue.shape", "strong", "readout", "nope", "strong.nope.x", "weak.memory.lateral", "strong.memory.kind"]),
    st.from_regex(r"\A[A-Za-z_][A-Za-z0-9_]{0,6}(\.[A-Za-z_][A-Za-z0-9_]{0,6}){0,3}\Z"),
    st.text(_chars, max_size=10),
)
OVERRIDE_VALUES = st.one_of(st.sampled_from(INTERESTING + ["[1, 2]", "{a: 1}", "[", "-3", "100 ms", "abc: [", "*x"]), st.text(_chars, max_size=10))


@FUZZ
@given(assignments=st.lists(st.tuples(OVERRIDE_KEYS, st.sampled_from(["=", "", "=="]), OVERRIDE_VALUES).map("".join), max_size=3), preset=st.one_of(st.none(), VALUES))
def test_random_overrides_and_presets_load_or_give_diagnostics(scratch: Path, assignments: list[str], preset: Any) -> None:
    root, main = _materialise(scratch, TEXTS["modules_twice.yaml"], MODULE_TEXT)
    presets = None
    if preset is not None:
        (root / "preset.yaml").write_text(yaml.safe_dump({"parameters": preset} if not isinstance(preset, list) else preset, allow_unicode=True), encoding="utf-8")
        presets = [root / "preset.yaml"]
    try:
        assert_load_gives_diagnostics_only(main, root, overrides=assignments, presets=presets)
    finally:
        shutil.rmtree(root, ignore_errors=True)


@CLI_FUZZ
@given(data=st.data())
def test_cli_on_mutants_exits_0_or_1_never_internal_error(scratch: Path, data) -> None:
    strategy = data.draw(st.sampled_from([text_mutant, data_mutant]), label="strategy")
    main_text, module_text = _mutated(data, strategy)
    root, _ = _materialise(scratch, main_text, module_text)
    try:
        result = invoke(["validate", "main.yaml"], cwd=root)
        note(result.output)
        assert result.exit_code in (0, 1), f"exit {result.exit_code}:\n{result.output}"
        assert "Traceback" not in result.output and "internal error" not in result.output, result.output
    finally:
        shutil.rmtree(root, ignore_errors=True)


# ------------------------------------------------------------------------------------------------
# Generated architectures: random elements of every kind, random couplings between them (slots,
# outputs, projections, kernels, pipelines), mostly well-formed values. This reaches the graph stage
# (shape inference, projections, loops) much more often than mutating the examples does.


SHAPES = st.sampled_from([[], [5], [5, 5], [4], [4, 5], [2, 3, 4]])


def _per_dim(values: list, min_size: int = 1, max_size: int = 3):
    return st.one_of(st.sampled_from(values), st.lists(st.sampled_from(values), min_size=min_size, max_size=max_size))


KERNELS = st.one_of(
    st.builds(lambda s, a: {"kind": "gauss", "sigma": s, "amplitude": a}, _per_dim([0.5, 1, 2]), st.sampled_from([1, -1, 2])),
    st.builds(lambda s: {"kind": "dog", "excitatory": {"amplitude": 2, "sigma": 1}, "inhibitory": {"amplitude": -1, "sigma": s}}, _per_dim([2, 3])),
    st.builds(lambda w: {"kind": "box", "width": w}, _per_dim([1, 3])),
    st.builds(lambda v: {"kind": "array", "values": v}, st.sampled_from([[1, 2, 1], [[0, 1, 0], [1, 2, 1]], [0.5], [[1], [2]]])),
    st.just("named"),
)


@st.composite
def generated_element(draw, common: list) -> dict:
    kind = draw(st.sampled_from(sorted(SLOTS)))
    shape = common if draw(st.integers(0, 3)) else draw(SHAPES)
    e: dict[str, Any] = {"kind": kind}
    if kind in ("field", "memory_trace", "slow_boost", "iterative_boost", "boost", "input_port", "output_port", "resize", "gauss_input"):
        e["shape"] = shape if kind not in ("resize", "gauss_input") or shape else [5]
    elif kind != "hebbian" and draw(st.booleans()):
        e["shape"] = shape
    if kind == "field":
        e.update(tau=draw(st.sampled_from(["100 ms", "50 ms", "30 ms"])), resting_level=-5)
        if draw(st.booleans()):
            e["lateral"] = draw(st.lists(KERNELS, min_size=1, max_size=2))
        if draw(st.booleans()):
            e["border"] = draw(st.sampled_from(["zero", "cyclic", "reflect", "replicate"]))
        if draw(st.integers(0, 3)) == 0:
            e["noise"] = {"strength": 0.1, "kernel": draw(KERNELS)}
        e["global_inhibition"] = draw(st.sampled_from([0, -0.01]))
    elif kind in ("memory_trace", "slow_boost"):
        e.update(tau_build="1 s", tau_decay="2 s")
    elif kind == "iterative_boost":
        e.update(rate="1 /s", limit=2)
    elif kind == "boost":
        e.update(amplitude=1)
    elif kind == "gauss_input":
        n = len(e["shape"])
        e.update(center=draw(st.one_of(st.just(1), st.lists(st.just(1), min_size=n, max_size=n))), sigma=draw(st.one_of(st.just(1), st.lists(st.just(1), min_size=n, max_size=n))))
    elif kind == "hebbian":
        e.update(pre_shape=draw(st.one_of(st.just(common), SHAPES)), post_shape=draw(st.one_of(st.just(common), SHAPES)), learning_rate="1 /s")
    elif kind == "gain":
        e["factor"] = draw(st.sampled_from([2, -1]))
    elif kind == "projection":
        e["mapping"] = draw(st.lists(st.sampled_from([0, 1, 2, "drop"]), max_size=3))
        e["compression"] = draw(st.sampled_from(["sum", "mean", "max", "min"]))
    elif kind == "convolution":
        e["kernel"] = draw(st.lists(KERNELS, min_size=1, max_size=2))
    return e


DYNAMIC = ("field", "memory_trace", "slow_boost", "iterative_boost", "hebbian")


def _ndim(element: dict, output: str) -> int:
    if element["kind"] == "hebbian":
        return len(element["post_shape"] if output == "to_post" else element["pre_shape"])
    return len(element.get("shape") or [])


@st.composite
def generated_architecture(draw) -> dict:
    names = [f"e{i}" for i in range(draw(st.integers(1, 6)))]
    common = draw(SHAPES)  # most elements share one shape, so that many couplings are well-formed
    elements = {name: draw(generated_element(common)) for name in names}
    targets = [n for n in names if elements[n]["kind"] not in ("gauss_input", "input_port")] or names
    couplings = []
    for _ in range(draw(st.integers(0, 7))):
        target = draw(st.sampled_from(targets))
        # mostly forward couplings into processing steps, so that not every graph has an algebraic loop
        sources = names if elements[target]["kind"] in DYNAMIC or draw(st.integers(0, 4)) == 0 else names[: names.index(target)] or names
        source = draw(st.sampled_from(sources))
        c: dict[str, Any] = {"from": source, "to": target}
        slots = SLOTS[elements[target]["kind"]]
        if slots and draw(st.booleans()):
            c["slot"] = draw(st.sampled_from(slots))
        output = OUTPUTS[elements[source]["kind"]][0]
        if draw(st.integers(0, 2)) == 0:
            output = c["output"] = draw(st.sampled_from([o for o in OUTPUTS[elements[source]["kind"]] if o != "weights"]))
        ndim = _ndim(elements[source], output)
        mapping = st.one_of(
            st.permutations(list(range(ndim))).map(list),
            st.just(["drop"] * ndim),
            st.lists(st.sampled_from([0, 1, "drop"]), max_size=3),
        )
        if draw(st.integers(0, 5)) == 0:
            steps = st.one_of(st.just({"gain": 2}), KERNELS.map(lambda k: {"kernel": k}), mapping.map(lambda m: {"projection": {"mapping": m}}))
            c["pipeline"] = draw(st.lists(steps, min_size=1, max_size=3))
        else:
            if draw(st.integers(0, 2)) == 0:
                projection: dict[str, Any] = {"mapping": draw(mapping), "compression": draw(st.sampled_from(["sum", "max"]))}
                if draw(st.booleans()):
                    projection["shape"] = draw(st.one_of(st.just(common), SHAPES))
                c["projection"] = projection
            if draw(st.integers(0, 2)) == 0:
                c["kernel"] = draw(KERNELS)
            if draw(st.booleans()):
                c["gain"] = draw(st.sampled_from([-1, 0.5]))
        couplings.append(c)
    return {"name": "generated", "dt": "20 ms", "kernels": {"named": draw(KERNELS.filter(lambda k: k != "named"))}, "elements": elements, "couplings": couplings}


GENERATED = settings(max_examples=200, deadline=None, database=None, report_multiple_bugs=False, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
COMPILED = settings(GENERATED, phases=NO_SHRINK)


@GENERATED
@given(doc=generated_architecture())
def test_generated_architectures_load_or_give_located_diagnostics(scratch: Path, doc: dict) -> None:
    root, main = _materialise(scratch, yaml.safe_dump(doc, sort_keys=False), MODULE_TEXT)
    try:
        assert_load_gives_diagnostics_only(main, root)
    finally:
        shutil.rmtree(root, ignore_errors=True)


@COMPILED
@given(doc=generated_architecture())
def test_generated_architectures_that_validate_also_compile_and_step(scratch: Path, doc: dict) -> None:
    """`dfc validate` saying "valid" is a promise: the compiler and the first steps must not fail on it."""
    root, main = _materialise(scratch, yaml.safe_dump(doc, sort_keys=False), MODULE_TEXT)
    try:
        try:
            network = build_network(dfc.load(main))
        except dfc.DiagnosticError:
            return
        note(main.read_text())
        simulator = dfc.Simulator(dfc.compile(network))
        simulator.run(steps=2)
    finally:
        shutil.rmtree(root, ignore_errors=True)
