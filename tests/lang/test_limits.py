"""The YAML reader's limits and the refusal of non-finite numbers, in process: each error names its limit
and points at the line and column where the limit was crossed."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dfc.lang.diagnostics import DiagnosticError, Diagnostics
from dfc.lang.loader import load
from dfc.lang.yamlsource import MAX_ALIAS_VALUES, MAX_DEPTH, MAX_FILE_BYTES, read_yaml, read_yaml_file
from dfc.runtime.schedule import load_schedule


def errors_of(text: str) -> list[str]:
    diag = Diagnostics()
    read_yaml(text, "t.yaml", diag)
    return [d.format() for d in diag.errors]


def test_billion_laughs_stops_at_the_alias_limit():
    lines = ["a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    lines += [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, 10)]
    (error,) = errors_of("\n".join(lines))
    assert f"more than {MAX_ALIAS_VALUES:,} values (dfc's limit)" in error


def test_a_few_aliases_are_fine():
    diag = Diagnostics()
    data, _ = read_yaml("base: &b {tau: 10 ms}\nx: *b\ny: *b\nz: {<<: *b, h: -5}\n", "t.yaml", diag)
    assert not diag.errors and data["z"] == {"tau": "10 ms", "h": -5}


@pytest.mark.parametrize("text", ["x: " + "[" * 1000 + "]" * 1000, "x: " + "{a: " * 3000 + "1" + "}" * 3000])
def test_deep_nesting_is_an_error_not_a_recursion_error(text):
    (error,) = errors_of(text)
    assert f"nests deeper than {MAX_DEPTH} levels" in error


def test_block_nesting_just_past_the_limit_is_located():
    text = "".join(" " * i + f"k{i}:\n" for i in range(MAX_DEPTH + 5)) + " " * (MAX_DEPTH + 5) + "x\n"
    (error,) = errors_of(text)
    assert error.startswith(f"t.yaml:{MAX_DEPTH + 1}:")


@pytest.mark.parametrize("text", ["x: &a [*a]", "x: &a {y: *a}", "x: &a {<<: *a}"])
def test_an_alias_inside_itself(text):
    (error,) = errors_of(text)
    assert "refers to" in error


def test_numbers_too_long_or_too_large():
    assert "at most 100 digits" in errors_of("x: " + "9" * 5000)[0]
    assert "too large for a 64-bit float" in errors_of("x: 1e400")[0]
    assert errors_of("x: " + "9" * 100) == []


@pytest.mark.parametrize("tag", ["!!python/object/apply:os.system [ls]", "!!set {a, b}", "!!binary aGVsbG8="])
def test_tags_are_refused(tag):
    errors = errors_of(f"x: {tag}")
    assert errors and ("not supported" in errors[0] or "constructor" in errors[0])


def test_a_control_character_is_located_in_characters_not_bytes():
    (error,) = errors_of('dt: 1 ms\ndescription: "héllo wörld" \x07\n')
    assert error.startswith("t.yaml:2:28: error: the character U+0007")


def test_file_size_is_checked_before_reading(tmp_path):
    big = tmp_path / "big.yaml"
    big.write_bytes(b"#" * (MAX_FILE_BYTES + 1))
    diag = Diagnostics()
    data, _ = read_yaml_file(big, diag)
    assert data is None
    assert "dfc reads files of at most 2.0 MB" in diag.errors[0].message


def test_not_utf8(tmp_path):
    path = tmp_path / "b.yaml"
    path.write_bytes("dt: 1 ms\n".encode("utf-16"))
    diag = Diagnostics()
    read_yaml_file(path, diag)
    assert "not UTF-8 text" in diag.errors[0].message


def _load_errors(tmp_path: Path, text: str) -> list[str]:
    path = tmp_path / "a.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(DiagnosticError) as info:
        load(path, [], [], Diagnostics())
    return [d.format() for d in info.value.diagnostics.errors]


FIELD = "dt: 1 ms\n{parameters}elements:\n  u: {{kind: field, shape: {shape}, tau: 10 ms, resting_level: {h}{extra}}}\n"


@pytest.mark.parametrize("h", [".nan", "-.inf", ".inf"])
def test_non_finite_element_values(tmp_path, h):
    (error,) = _load_errors(tmp_path, FIELD.format(parameters="", shape="[10]", h=h, extra=""))
    assert "a.yaml:3:" in error and "`resting_level`: must be a finite number" in error


def test_non_finite_parameters_even_unused(tmp_path):
    errors = _load_errors(tmp_path, FIELD.format(parameters="parameters: {a: .nan}\n", shape="[10]", h=-5, extra=""))
    assert any("a.yaml:2:" in e and "parameter `a` is nan, not a finite number" in e for e in errors)


def test_shapes_kernels_and_sigmas_are_bounded(tmp_path):
    assert "cells per element" in _load_errors(tmp_path, FIELD.format(parameters="", shape="[5000, 5000]", h=-5, extra=""))[0]
    huge = ", lateral: {kind: gauss, amplitude: 1, sigma: 5000}"
    assert "exceeds dfc's limit of 10,000 cells" in _load_errors(tmp_path, FIELD.format(parameters="", shape="[10]", h=-5, extra=huge))[0]
    wide = ", lateral: {kind: gauss, amplitude: 1, sigma: 1e9, discretization: cosivina}"
    assert "less than or equal to 1000000" in _load_errors(tmp_path, FIELD.format(parameters="", shape="[10]", h=-5, extra=wide))[0]
    box = ", lateral: {kind: box, amplitude: 1, width: 1000001}"
    assert "width" in _load_errors(tmp_path, FIELD.format(parameters="", shape="[10]", h=-5, extra=box))[0]


PORTS = {"go": ((), 0.0), "cue": ((5,), 0.0)}


def _schedule_errors(path: Path, text: str) -> list[str]:
    path.write_text(text, encoding="utf-8")
    with pytest.raises(DiagnosticError) as info:
        load_schedule(path, PORTS)
    return [d.format() for d in info.value.diagnostics.errors]


def test_schedule_repeats_are_bounded(tmp_path):
    s = tmp_path / "s.yaml"
    assert "`every` must be a positive duration" in _schedule_errors(s, "inputs:\n  go:\n    - {at: 0 s, every: 0 s, count: 1000000000, value: 1}\n")[0]
    assert "limit of 1,000,000 events" in _schedule_errors(s, "inputs:\n  go:\n    - {at: 0 s, for: 1 ms, every: 1 ms, count: 1000000000, value: 1}\n")[0]


def test_schedule_non_finite_values_are_located(tmp_path):
    assert _schedule_errors(tmp_path / "s.csv", "time_ms,go\n0,1\n100,nan\n")[0].startswith(f"{tmp_path / 's.csv'}:3:2: error: `nan` is not a finite number")
    assert "NaN or infinity" in _schedule_errors(tmp_path / "s.yaml", "inputs:\n  cue:\n    - {at: 0 s, until: 1 s, value: [0, 0, .inf, 0, 0]}\n")[0]
    assert "finite" in _schedule_errors(tmp_path / "s.yaml", "inputs:\n  cue:\n    - {at: 0 s, until: 1 s, bump: {center: .nan, sigma: 1}}\n")[0]


def test_binary_csv_schedule(tmp_path):
    path = tmp_path / "s.csv"
    path.write_bytes(bytes(range(256)))
    with pytest.raises(DiagnosticError) as info:
        load_schedule(path, PORTS)
    assert "not UTF-8 text" in info.value.diagnostics.errors[0].message


def test_port_schedule_sweep_matches_the_definition():
    """The sweep's value at t is the default outside every interval, else the sum of the intervals with
    start <= t < end: checked against that definition on random overlapping intervals, times asked in
    increasing order, repeated, and going back (a rewind)."""
    from dfc.runtime.schedule import PortSchedule, _Interval

    rng = np.random.default_rng(3)
    starts = rng.integers(0, 1000, 300).astype(float)
    intervals = [_Interval(a, a + float(rng.integers(1, 200)) if k % 7 else np.inf, rng.normal(size=4)) for k, a in enumerate(starts)]
    port = PortSchedule("cue", (4,), 0.5, intervals)
    times = list(np.sort(rng.uniform(-10, 1300, 400))) + [600.0, 600.0, 5.0, 999.0, 1000.0]
    for t in times:
        active = [iv.value for iv in intervals if iv.start <= t < iv.end]
        expected = np.sum(active, axis=0) if active else np.full(4, 0.5)
        np.testing.assert_allclose(port(t), expected, rtol=1e-12, atol=1e-12)


def test_a_million_events_cost_little_per_step(tmp_path):
    """At dfc's limit of events, stepping through the schedule touches each interval once (a sweep), not
    every interval at every step: 30,000 steps over 1,000,000 one-step events give on, off, on, off..."""
    path = tmp_path / "s.yaml"
    path.write_text("inputs:\n  go:\n    - {at: 0 s, for: 1 ms, every: 2 ms, count: 1000000, value: 1}\n", encoding="utf-8")
    port = load_schedule(path, PORTS).ports["go"]
    values = [float(port(t * 1.0)) for t in range(30_000)]
    assert values[:4] == [1.0, 0.0, 1.0, 0.0] and sum(values) == 15_000
