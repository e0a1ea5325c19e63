"""Hostile input at the real command line: every file of tests/robustness/corpus/ (and a few made here)
through `dfc` in a subprocess with a timeout. Each must end in a user error: an exit code other than 0
(accepted) and 3 (internal error), a line ``FILE[:LINE:COL]: error: ...`` or ``error: ...``, no
"Traceback", no "internal error", no signal (a segfault), and an answer within ``TIMEOUT_S``.

The corpus: YAML built to exhaust the reader (9 levels of 9 aliases, 1000 nested ``[``, 3000 nested
mappings, recursive aliases and merges), numbers of 5000 digits or beyond float64, NaN and infinity in
parameters, kernels, durations and schedules, huge shapes, sigmas and kernel windows, schedules of a
billion events, binary and non-UTF-8 files, unsupported tags, and COSIVINA and Cedar files with wrong
types (``"input": true``, a list as ``component``), NaN, 23-digit parameters and deep nesting.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

CORPUS = Path(__file__).parent / "corpus"
REPO = Path(__file__).resolve().parents[2]
TIMEOUT_S = 60  # the slowest case answers in ~3 s; a hang is what this catches
PORTS = CORPUS / "ports.yaml"


def _dfc() -> list[str]:
    script = Path(sys.executable).with_name("dfc")
    return [str(script)] if script.exists() else [sys.executable, "-m", "dfc.cli.main"]


def run_dfc(*args: str, cwd: Path = CORPUS) -> subprocess.CompletedProcess:
    try:
        return subprocess.run([*_dfc(), *args], cwd=cwd, capture_output=True, text=True, timeout=TIMEOUT_S, errors="replace")
    except subprocess.TimeoutExpired:
        pytest.fail(f"dfc {' '.join(args)}: no answer after {TIMEOUT_S} s (a hang)")


def assert_user_error(result: subprocess.CompletedProcess, expected: str = "") -> None:
    output = result.stdout + result.stderr
    where = f"dfc {' '.join(result.args[len(_dfc()):])}\n{output[-2000:]}"
    assert result.returncode not in (0, 3) and result.returncode > 0, f"exit code {result.returncode}: {where}"
    assert "Traceback" not in output, where
    assert "internal error" not in output, where
    assert "error:" in output, where
    assert expected in output, f"expected {expected!r}: {where}"


# (corpus file, what the message must say): `dfc validate FILE`
ARCHITECTURES = {
    "arch_billion_laughs.yaml": "aliases (`*name`) expand to more than 100,000 values (dfc's limit)",
    "arch_nested_brackets.yaml": "nests deeper than 100 levels",
    "arch_deep_mapping.yaml": "nests deeper than 100 levels",
    "arch_deep_block_mapping.yaml": "nests deeper than 100 levels",
    "arch_deep_block_list.yaml": "nests deeper than 100 levels",
    "arch_recursive_alias.yaml": "refers to a value that contains it",
    "arch_recursive_alias_list.yaml": "refers to a value that contains it",
    "arch_huge_integer.yaml": "at most 100 digits",
    "arch_huge_float.yaml": "at most 100 digits",
    "arch_overflow_float.yaml": "too large for a 64-bit float",
    "arch_nan_resting_level.yaml": "must be a finite number",
    "arch_inf_resting_level.yaml": "must be a finite number",
    "arch_nan_parameter.yaml": "finite",
    "arch_nan_unused_parameter.yaml": "parameter `h` is nan, not a finite number",
    "arch_nan_kernel_sigma.yaml": "finite",
    "arch_inf_kernel_amplitude.yaml": "finite",
    "arch_nan_tau.yaml": "tau",
    "arch_nan_dt.yaml": "dt",
    "arch_nan_unit.yaml": "duration",
    "arch_huge_dt.yaml": "not finite",
    "arch_huge_kernel_sigma.yaml": "less than or equal to 1000000",
    "arch_huge_kernel_sigma2.yaml": "less than or equal to 1000000",
    "arch_huge_shape.yaml": "cells per element",
    "arch_huge_shape_2d.yaml": "cells per element",
    "arch_many_dims.yaml": "at most 3 items",
    "arch_negative_shape.yaml": "shape",
    "arch_zero_shape.yaml": "shape",
    "arch_negative_seed.yaml": "seed",
    "arch_binary.yaml": "not UTF-8 text",
    "arch_utf16.yaml": "not UTF-8 text",
    "arch_nul.yaml": "U+0000",
    "arch_tags.yaml": "is not supported",
    "arch_binary_tag.yaml": "binary",
    "arch_set_tag.yaml": "",
    "arch_merge_key_scalar.yaml": "",
    "arch_empty.yaml": "empty",
    "arch_only_comment.yaml": "empty",
    "arch_scalar.yaml": "must be a mapping",
    "arch_list.yaml": "must be a mapping",
    "arch_long_key.yaml": "",
    "arch_many_documents.yaml": "",
    "arch_include_self.yaml": "include cycle",
    "arch_include_missing.yaml": "file not found",
    "arch_include_dir.yaml": "cannot read",
    "arch_include_binary.yaml": "not UTF-8 text",
    "arch_null_key.yaml": "",
    "arch_int_key.yaml": "not a valid name",
    "arch_param_cycle.yaml": "cycle",
    "arch_param_expr_huge.yaml": "",
    "arch_param_deep_chain.yaml": "more than 100 levels deep (dfc's limit)",
    "arch_param_expr_deep.yaml": "dfc's limit is 500",
    "arch_initial_nan.yaml": "holds NaN or infinity",
    "arch_initial_archive.yaml": "not a .npy array",
    "arch_initial_huge_header.yaml": "cannot read initial state",
    "arch_module_laughs.yaml": "grows past 10,000 module instances or 50,000 elements (dfc's limit)",
    "arch_parameter_laughs.yaml": "parameters expand to more than 2,000,000 values (dfc's limit); the largest is `a`",
}
INITIAL_STATES = {"initial_nan.npy", "initial_archive.npy", "initial_huge_header.npy"}  # read by the three above


@pytest.mark.parametrize("name", sorted(ARCHITECTURES))
def test_architecture_validate(name):
    assert_user_error(run_dfc("validate", name), ARCHITECTURES[name])


# The same files past `validate`: the commands that compile, run or draw them stop at the same error.
@pytest.mark.parametrize("command", [["run", "--steps", "2", "-q"], ["compile"], ["show"], ["render", "-o", "{tmp}/d.svg"]])
@pytest.mark.parametrize("name", ["arch_nan_resting_level.yaml", "arch_huge_shape.yaml", "arch_huge_kernel_sigma.yaml", "arch_billion_laughs.yaml", "arch_nested_brackets.yaml"])
def test_architecture_other_commands(tmp_path, command, name):
    args = [a.replace("{tmp}", str(tmp_path)) for a in command]
    assert_user_error(run_dfc(args[0], name, *args[1:]))


@pytest.mark.parametrize("command", [["plot"], ["inspect"], ["view"], ["sweep"], ["export-cosivina", "-o", "{tmp}/e.json"]])
@pytest.mark.parametrize("name", ["arch_binary.yaml", "arch_billion_laughs.yaml"])
def test_every_command_on_a_hostile_file(tmp_path, command, name):
    """The commands reading recordings, sweep specs or architectures to export: a user error too."""
    args = [a.replace("{tmp}", str(tmp_path)) for a in command]
    assert_user_error(run_dfc(args[0], name, *args[1:]))


SCHEDULES = {
    "sched_huge_count.yaml": "`every` must be a positive duration",
    "sched_huge_count_positive.yaml": "exceeds dfc's limit of 1,000,000 events",
    "sched_many_ports_count.yaml": "more than 1,000,000 events (dfc's limit)",
    "sched_nan_value.yaml": "NaN or infinity",
    "sched_inf_value_list.yaml": "NaN or infinity",
    "sched_nan_bump.yaml": "finite",
    "sched_inf_amplitude.yaml": "finite",
    "sched_nan_at.yaml": "duration",
    "sched_huge_sigma.yaml": "less than or equal to 1000000",
    "sched_billion_laughs.yaml": "dfc's limit",
    "sched_nested.yaml": "nests deeper than 100 levels",
    "sched_value_string.yaml": "must be a number",
    "sched_value_nested_ragged.yaml": "must be a number",
    "sched_not_mapping.yaml": "a schedule is a mapping",
    "sched_events_not_list.yaml": "list",
    "sched_empty.yaml": "a schedule is a mapping",
    "sched_yaml_binary.yaml": "not UTF-8 text",
    "sched_csv_nan.csv": "sched_csv_nan.csv:3:2: error: `nan` is not a finite number",
    "sched_csv_inf_time.csv": "sched_csv_inf_time.csv:2:1: error: `inf` is not a finite number",
    "sched_csv_overflow.csv": "`1e400` is not a finite number",
    "sched_csv_binary.csv": "not UTF-8 text",
    "sched_csv_nul.csv": "number",
    "sched_csv_empty.csv": "empty",
    "sched_csv_ragged.csv": "cells",
    "sched_csv_text.csv": "number",
    "sched_csv_unknown_port.csv": "no input port",
    "sched_csv_1d_port.csv": "not 0-D",
    "sched_csv_huge_field.csv": "field limit",
}


@pytest.mark.parametrize("name", sorted(SCHEDULES))
def test_schedule(name):
    """`dfc run ports.yaml --inputs FILE`: the schedule is refused when it is read, before any step."""
    result = run_dfc("run", PORTS.name, "--steps", "3", "-q", "--inputs", name)
    assert_user_error(result, SCHEDULES[name])
    assert "steps (" not in result.stderr, "the run must not start"


COSIVINA = {
    "cos_input_true.json": "`input` must be a list",
    "cos_component_list.json": "`component` of input 'stimulus 1' must be a name",
    "cos_component_dict.json": "must be a name",
    "cos_class_list.json": "unknown COSIVINA class",
    "cos_huge_size.json": "",
    "cos_huge_sigma.json": "outside what dfc accepts",
    "cos_elements_string.json": "must be a list of elements",
    "cos_deltat_string.json": "deltaT",
    "cos_nan.json": "`NaN` is not a finite number",
    "cos_infinity.json": "`Infinity` is not a finite number",
    "cos_huge_integer.json": "at most 100 digits",
    "cos_deep_nesting.json": "nests too deeply",
    "cos_truncated.json": "truncated",
    "cos_binary.json": "not UTF-8 text",
    "cos_not_object.json": "no `simulator` object",
}


CEDAR = {
    "cedar_huge_dimensionality.json": "dimensionality",
    "cedar_huge_sizes.json": "cells per element",
    "cedar_nan_resting_level.json": "`resting level` = 'nan' is not finite",
    "cedar_inf_sigma.json": "not finite",
    "cedar_huge_sigma.json": "less than or equal to 1000000",
    "cedar_nan_in_vector.json": "not finite",
    "cedar_sizes_object.json": "not a list of numbers",
    "cedar_json_nan.json": "`NaN` is not a finite number",
    "cedar_truncated.json": "truncated",
    "cedar_deep_nesting.json": "nests too deeply",
    "cedar_binary.json": "not UTF-8 text",
    "cedar_huge_integer.json": "at most 100 digits",
}


@pytest.mark.parametrize("name", sorted(COSIVINA) + sorted(CEDAR))
def test_import(tmp_path, name):
    """`dfc import-cosivina FILE -o x.yaml`, `dfc import-cedar FILE -o DIR --dt '20 ms'`: refused, nothing written."""
    if name in COSIVINA:
        out, args, expected = tmp_path / "imported.yaml", ["import-cosivina"], COSIVINA[name]
    else:
        out, args, expected = tmp_path / "imported", ["import-cedar"], CEDAR[name]
    extra = ["--dt", "20 ms"] if name in CEDAR else []
    assert_user_error(run_dfc(*args, name, "-o", str(out), *extra), expected)
    assert not out.exists(), "nothing is written on error"


def test_cedar_huge_parameter_is_a_value(tmp_path):
    """A 23-digit Cedar parameter (a time scale of 1e23 ms) is a number, not an OverflowError."""
    result = run_dfc("import-cedar", "cedar_huge_parameter.json", "-o", str(tmp_path / "out"), "--dt", "20 ms")
    assert result.returncode == 0, result.stderr
    assert "tau: 9.9999999999999992e+22 ms" in (tmp_path / "out" / "main.yaml").read_text(encoding="utf-8")


# Hostile-looking but valid: accepted, and they run.
ACCEPTED = {
    "arch_huge_seed.yaml": ["run", "arch_huge_seed.yaml", "--steps", "2", "-q"],  # a 29-digit seed
    "sched_csv_quote.csv": ["run", PORTS.name, "--steps", "3", "-q", "--inputs", "sched_csv_quote.csv"],  # an unclosed quote
    "sched_csv_header_only.csv": ["run", PORTS.name, "--steps", "3", "-q", "--inputs", "sched_csv_header_only.csv"],
    "sched_huge_every.yaml": ["run", PORTS.name, "--steps", "3", "-q", "--inputs", "sched_huge_every.yaml"],  # every 1e300 s
}


@pytest.mark.parametrize("name", sorted(ACCEPTED))
def test_hostile_looking_but_valid(name):
    result = run_dfc(*ACCEPTED[name])
    assert result.returncode == 0, result.stdout + result.stderr
    assert "steps (" in result.stderr and "Traceback" not in result.stderr


OVERRIDES = {
    "u.resting_level=.nan": "finite",
    "u.resting_level=1e999": "",
    "stimulus_strength=.inf": "finite",
    "u.shape=[100000000000]": "cells per element",
    "u.tau=nan ms": "duration",
}


@pytest.mark.parametrize("override", sorted(OVERRIDES))
def test_hostile_overrides(override):
    assert_user_error(run_dfc("validate", str(REPO / "examples/detection.yaml"), "-p", override), OVERRIDES[override])


def test_hostile_preset():
    assert_user_error(run_dfc("validate", str(REPO / "examples/detection.yaml"), "--preset", "arch_billion_laughs.yaml"), "dfc's limit")


def test_file_size_limit(tmp_path):
    """A 3 MB architecture is refused by its size before it is parsed (2 MB is dfc's limit)."""
    big = tmp_path / "big.yaml"
    lines = "".join(f"  u{i}: {{kind: field, shape: [10], tau: 10 ms, resting_level: -5}}\n" for i in range(45_000))
    big.write_text("dt: 1 ms\nelements:\n" + lines, encoding="utf-8")
    assert big.stat().st_size > 3_000_000
    assert_user_error(run_dfc("validate", str(big)), "dfc reads files of at most 2.0 MB")


def test_missing_and_directory_arguments(tmp_path):
    assert_user_error(run_dfc("validate", str(tmp_path / "nothere.yaml")), "file not found")
    assert_user_error(run_dfc("validate", str(tmp_path)), "")
    assert_user_error(run_dfc("import-cosivina", str(tmp_path), "-o", str(tmp_path / "x.yaml")), "")
    assert_user_error(run_dfc("import-cedar", str(tmp_path / "nothere.json"), "-o", str(tmp_path / "o")), "")


def test_the_corpus_is_all_tested():
    """Every corpus file is in one of the tables above (a file added there must say what it expects)."""
    tested = set(ARCHITECTURES) | set(SCHEDULES) | set(COSIVINA) | set(CEDAR) | set(ACCEPTED) | INITIAL_STATES | {"ports.yaml", "cedar_huge_parameter.json", "modules_laughs"}
    assert {p.name for p in CORPUS.iterdir()} == tested


def test_ports_architecture_runs_with_a_valid_schedule(tmp_path):
    """The corpus architecture itself is valid: the schedule errors above are the schedules' own."""
    schedule = tmp_path / "ok.csv"
    schedule.write_text("time_ms,go\n0,1\n20,0\n", encoding="utf-8")
    result = run_dfc("run", PORTS.name, "--steps", "3", "-q", "--inputs", str(schedule))
    assert result.returncode == 0, result.stderr
    assert "3 steps" in result.stderr
