"""Fuzzers over the four input file kinds dfc reads: architectures, schedules (YAML and CSV), COSIVINA and
Cedar files. Each input is a mutation of a real file (examples/, <repo>/../shared/cosivina,
<repo>/../shared/cedar-validation, <repo>/../shared/cedar/mid.json) passed to the same in-process call
the CLI makes; the only exception allowed is the user-error type of that reader (``DiagnosticError``,
``CosivinaImportError``, ``CedarImportError``), which the CLI prints as ``FILE:LINE:COL: error: ...``.
Any other exception is a traceback or an "internal error" at the command line, and fails the test.

Mutations: a value replaced by a hostile one (NaN, inf, 1e308, a 60-digit integer, a list, a mapping,
a string, an unknown reference), a key deleted, renamed or added, a list item duplicated, or the text
cut, a character inserted, a line repeated. The counts are printed at the end of the module.
"""

from __future__ import annotations

import copy
import json
import re
import shutil
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hangs import no_hang

REPO = Path(__file__).resolve().parents[2]
SHARED = REPO.parent / "shared"
CORPUS = Path(__file__).parent / "corpus"
COUNTS: Counter[str] = Counter()


def _settings(examples: int) -> settings:
    return settings(max_examples=examples, deadline=None, derandomize=True, database=None, suppress_health_check=list(HealthCheck))


OUTCOMES: Counter[tuple[str, str]] = Counter()


def _count(kind: str, outcome: str) -> None:
    """One input of ``kind`` went through without a traceback, an internal error or a hang."""
    COUNTS[kind] += 1
    OUTCOMES[kind, outcome] += 1


@pytest.fixture(scope="module", autouse=True)
def _print_counts(request):
    """At the end of the module: how many inputs of each kind passed (printed past pytest's capture)."""
    yield
    lines = [f"fuzzed inputs without a traceback, an internal error or a hang: {sum(COUNTS.values())}"]
    for kind, n in sorted(COUNTS.items()):
        split = ", ".join(f"{m} {outcome}" for (k, outcome), m in sorted(OUTCOMES.items()) if k == kind)
        lines.append(f"  {kind}: {n} ({split})")
    capture = request.config.pluginmanager.getplugin("capturemanager")
    with capture.global_and_fixture_disabled():
        print("\n" + "\n".join(lines))


@pytest.fixture(scope="module")
def work(tmp_path_factory) -> Path:
    """A copy of examples/ and of the corpus's architectures, so mutants sit next to the files they include."""
    root = tmp_path_factory.mktemp("fuzz")
    shutil.copytree(REPO / "examples", root / "examples")
    shutil.copy(CORPUS / "ports.yaml", root / "ports.yaml")
    return root


# ----------------------------------------------------------------------------------------------
# Mutations

HOSTILE = [
    None, True, False, 0, -1, 1, 2.5, -1e-320, 1e308, -1e308, float("nan"), float("inf"), float("-inf"), 10**60,
    "", "x", "nan", "inf ms", "-5 ms", "0 s", "1e400 s", "10 ms", "1e9 s", "${nope}", "${", "$${x}", "u.output", "..",
    "\u2028", "é", [], {}, [0], [1, 2, 3], [[1, 2], [3]], [1e308, 1e308], {"kind": "field"}, {"kind": "gauss", "sigma": 1e9},
    {"kind": "box", "width": 10**9}, {"<<": {}}, list(range(40)),
]


def _paths(data, prefix=()):
    """Every (container, key) of a nested document, the root excluded."""
    found = []
    if isinstance(data, dict):
        for k, v in data.items():
            found.append((data, k))
            found.extend(_paths(v))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            found.append((data, i))
            found.extend(_paths(v))
    return found


@st.composite
def mutations(draw, max_count: int = 3):
    """A list of (what, position, hostile value) applied by ``mutate_data`` / ``mutate_text``."""
    n = draw(st.integers(1, max_count))
    return [
        (draw(st.sampled_from(["replace", "replace", "replace", "delete", "rename", "add", "duplicate"])), draw(st.integers(0, 10**6)), draw(st.sampled_from(HOSTILE)))
        for _ in range(n)
    ]


def mutate_data(data, steps):
    for what, position, hostile in steps:
        value = copy.deepcopy(hostile)  # never the shared constant: a later step may change it
        places = _paths(data)
        if not places:
            return value
        container, key = places[position % len(places)]
        if what == "replace":
            container[key] = value
        elif what == "delete":
            del container[key]
        elif what == "rename" and isinstance(container, dict):
            container[f"{key}x" if position % 2 else str(value)[:20]] = container.pop(key)
        elif what == "add" and isinstance(container, dict):
            container[f"k{position % 7}"] = value
        elif what == "duplicate" and isinstance(container, list):
            container.insert(key, container[key])
        else:
            container[key] = value
    return data


@st.composite
def text_mutation(draw):
    """None (keep the text) or one of: cut at a fraction, insert a character, repeat a line."""
    kind = draw(st.sampled_from([None, None, None, "cut", "insert", "repeat"]))
    return kind, draw(st.floats(0, 1)), draw(st.sampled_from(list(":-[]{}&*!|>'\"#%@`\t\x00\x07\ufeff\u00e9\n ,")))


def mutate_text(text: str, mutation) -> str:
    kind, where, char = mutation
    at = int(where * len(text))
    if kind == "cut":
        return text[:at]
    if kind == "insert":
        return text[:at] + char + text[at:]
    if kind == "repeat":
        lines = text.splitlines(keepends=True)
        i = int(where * (len(lines) - 1)) if lines else 0
        return "".join(lines[: i + 1] + lines[i:])
    return text


def _dump_yaml(data) -> str:
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True, width=200)


# ----------------------------------------------------------------------------------------------
# Architectures: load + build_network (dfc validate); a valid mutant is also compiled and stepped.

ARCHITECTURES = ["detection.yaml", "habituation.yaml", "selection.yaml", "working_memory.yaml", "field_2d.yaml", "modules_twice.yaml"]


def check_architecture(path: Path) -> str:
    import dfc
    from dfc.graph.network import build_network
    from dfc.lang.diagnostics import DiagnosticError, Diagnostics
    from dfc.lang.loader import load

    diag = Diagnostics()
    try:
        network = build_network(load(path, [], [], diag), diag)
    except DiagnosticError as exc:
        assert exc.diagnostics.errors, "a DiagnosticError must carry an error"
        return "invalid"
    compiled = dfc.compile(network, native=False)
    compiled.run(3)
    return "valid (compiled, 3 steps)"


@_settings(2400)
@given(base=st.sampled_from(ARCHITECTURES), steps=mutations(), text=text_mutation())
def test_architectures(work, base, steps, text):
    source = work / "examples" / base
    data = yaml.safe_load(source.read_text(encoding="utf-8"))
    mutant = source.with_name("_mutant.yaml")
    mutant.write_text(mutate_text(_dump_yaml(mutate_data(data, steps)), text), encoding="utf-8")
    with no_hang(f"architecture from {base}"):
        outcome = check_architecture(mutant)
    _count("architectures", outcome)


# ----------------------------------------------------------------------------------------------
# Schedules: load_schedule with the ports of the corpus architecture (a [20] port `cue`, a 0-D `go`)

PORTS = {"cue": ((20,), 0.0), "go": ((), 0.0)}
YAML_SCHEDULES = {
    "events": {"inputs": {
        "cue": [{"at": "0 s", "until": "1 s", "bump": {"center": 5, "sigma": 2, "amplitude": 4}},
                {"at": "2 s", "for": "1 s", "bumps": [{"center": 3, "sigma": 1, "amplitude": 2}, {"center": 9, "sigma": 2, "amplitude": 1, "cyclic": True}]},
                {"at": "4 s", "for": "100 ms", "every": "1 s", "count": 3, "value": [0.5] * 20}],
        "go": [{"at": "0.5 s", "for": "0.5 s", "every": "2 s", "count": 4, "value": 1}],
    }},
    "working_memory": yaml.safe_load((REPO / "examples/schedules/working_memory.yaml").read_text(encoding="utf-8")),
}


def check_schedule(path: Path) -> str:
    from dfc.lang.diagnostics import DiagnosticError
    from dfc.runtime.schedule import load_schedule

    ports = dict(PORTS, cue=((100,), 0.0)) if "working_memory" in path.name else PORTS
    try:
        schedule = load_schedule(path, ports)
    except DiagnosticError as exc:
        assert exc.diagnostics.errors
        return "invalid"
    for t in (0.0, 500.0, 1e9):
        for value in schedule.values(t).values():
            assert np.all(np.isfinite(value)), f"a schedule read as valid sets a non-finite value at {t} ms"
    return "valid"


@_settings(1800)
@given(base=st.sampled_from(sorted(YAML_SCHEDULES)), steps=mutations(), text=text_mutation())
def test_yaml_schedules(tmp_path_factory, base, steps, text):
    data = mutate_data(copy.deepcopy(YAML_SCHEDULES[base]), steps)
    path = tmp_path_factory.getbasetemp() / f"{base}_mutant.yaml"
    path.write_text(mutate_text(_dump_yaml(data), text), encoding="utf-8")
    with no_hang(f"schedule from {base}"):
        outcome = check_schedule(path)
    _count("schedules (YAML)", outcome)


CSV_CELLS = ["0", "-1", "1e400", "nan", "inf", "-inf", "", "x", "1,5", '"', "1e-320", "99999999999999999999999", " 3 ", "\x00", "é", "0x10"]


@_settings(1500)
@given(
    header=st.sampled_from(["time_ms,go", "time_s,go", "time_ms", "go,time_ms", "time_ms,cue", "time_ms,go,go", "", "time_ms,nothere"]),
    rows=st.lists(st.lists(st.one_of(st.sampled_from(CSV_CELLS), st.floats(allow_nan=True).map(repr)), min_size=0, max_size=3), max_size=6),
    raw=st.one_of(st.none(), st.binary(max_size=64)),
)
def test_csv_schedules(tmp_path_factory, header, rows, raw):
    path = tmp_path_factory.getbasetemp() / "mutant.csv"
    text = header + "\n" + "\n".join(",".join(r) for r in rows) + "\n"
    path.write_bytes(raw if raw is not None else text.encode("utf-8"))
    with no_hang("CSV schedule"):
        outcome = check_schedule(path)
    _count("schedules (CSV)", outcome)


# ----------------------------------------------------------------------------------------------
# COSIVINA and Cedar JSON: the text's tokens replaced (both formats), as `dfc import-*` reads them

_JSON_TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?|true|false|null')
JSON_HOSTILE = [
    "null", "true", "false", "0", "-1", "1", "0.5", "1e308", "-1e999", "NaN", "Infinity", "-Infinity", "1" + "0" * 60, "9" * 5000,
    '""', '"x"', '"nan"', '"inf"', '"-inf"', '"1e999"', '"99999999999999999999999"', '"-0"', '"0"', '"true"', '"false"', '"[1, 2]"',
    "[]", "{}", "[1, 2]", "[[1, 2], [3]]", '{"label": "x"}', '["output"]', "[" * 50 + "]" * 50, '"field u"', '"output"',
    '"cedar.dynamics.NeuralField"', '"Neural Field.sigmoided activation"', '["100", "100"]', '["1e9"]', '["0"]',
]


@st.composite
def json_mutations(draw):
    n = draw(st.integers(1, 3))
    return [(draw(st.integers(0, 10**6)), draw(st.sampled_from(JSON_HOSTILE))) for _ in range(n)], draw(text_mutation())


def mutate_json(text: str, mutation) -> str:
    replacements, cut = mutation
    for position, value in replacements:
        tokens = list(_JSON_TOKEN.finditer(text))
        if not tokens:
            break
        token = tokens[position % len(tokens)]
        text = text[: token.start()] + value + text[token.end():]
    return mutate_text(text, cut)


COSIVINA = sorted((SHARED / "cosivina").glob("*.json"))


def check_cosivina(path: Path, out: Path) -> str:
    from dfc.io.cosivina import CosivinaImportError, GeneratedInvalid, import_file, write_checked

    try:
        write_checked(import_file(path).yaml, out)
    except GeneratedInvalid:  # an internal error: the importer wrote YAML dfc refuses
        raise
    except CosivinaImportError as exc:  # the file's own error (also: values beyond dfc's limits)
        assert str(exc)
        return "refused"
    return "imported"


def _small_cosivina(text: str, keep: list[int]) -> str:
    """The file with only some of its elements (keeps each import small and fast)."""
    document = json.loads(text)
    elements = document["simulator"]["elements"]
    chosen = [elements[i % len(elements)] for i in keep] or elements[:1]
    document["simulator"]["elements"] = list({id(e): e for e in chosen}.values())
    document["simulator"]["nElements"] = len(document["simulator"]["elements"])
    return json.dumps(document, indent=1)


@pytest.mark.skipif(not COSIVINA, reason="no COSIVINA files in <repo>/../shared/cosivina")
@_settings(1300)
@given(base=st.sampled_from(COSIVINA), keep=st.lists(st.integers(0, 100), max_size=6), mutation=json_mutations())
def test_cosivina(tmp_path_factory, base, keep, mutation):
    text = base.read_text(encoding="utf-8")
    path = tmp_path_factory.getbasetemp() / "mutant.json"
    path.write_text(mutate_json(_small_cosivina(text, keep) if keep else text, mutation), encoding="utf-8")
    with no_hang(f"COSIVINA file from {base.name}"):
        outcome = check_cosivina(path, tmp_path_factory.getbasetemp() / "mutant.yaml")
    _count("COSIVINA files", outcome)


CEDAR = sorted((SHARED / "cedar-validation").glob("*/sim_*.json"))
CEDAR_MID = SHARED / "cedar" / "mid.json"


def check_cedar(path: Path, out: Path) -> str:
    from dfc.io.cedar import CedarImportError, import_cedar

    try:
        import_cedar(path, out, dt="20 ms", force=True)
    except CedarImportError as exc:
        assert "bug in the importer" not in str(exc), str(exc)  # its own output did not validate
        return "refused"
    return "imported"


@pytest.mark.skipif(not CEDAR, reason="no Cedar files in <repo>/../shared/cedar-validation")
@_settings(1300)
@given(base=st.sampled_from(CEDAR), mutation=json_mutations())
def test_cedar(tmp_path_factory, base, mutation):
    path = tmp_path_factory.getbasetemp() / "mutant.json"
    path.write_text(mutate_json(base.read_text(encoding="utf-8"), mutation), encoding="utf-8")
    with no_hang(f"Cedar file from {base.name}"):
        outcome = check_cedar(path, tmp_path_factory.getbasetemp() / "cedar_out")
    _count("Cedar files", outcome)


@pytest.mark.skipif(not CEDAR_MID.exists(), reason="no <repo>/../shared/cedar/mid.json")
@_settings(6)
@given(mutation=json_mutations())
def test_cedar_mid(tmp_path_factory, mutation):
    """The paper-sized Cedar file (344 KB, ~1.5 s an import): a few mutants."""
    path = tmp_path_factory.getbasetemp() / "mid_mutant.json"
    path.write_text(mutate_json(CEDAR_MID.read_text(encoding="utf-8"), mutation), encoding="utf-8")
    with no_hang("Cedar file from mid.json"):
        outcome = check_cedar(path, tmp_path_factory.getbasetemp() / "mid_out")
    _count("Cedar files", outcome)
