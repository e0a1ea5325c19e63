"""The compiler's behaviour against the golden record taken before the step-IR refactor (issue 15; golden.py says
how it was recorded): the generated NumPy source of every example and of the curiosity architecture, unchanged, and
their 200-step float64 traces bit-identical — the NumPy step, the C step (when a C compiler works) and a batch."""

from __future__ import annotations

import json

import pytest
from golden import ARCHITECTURES, BATCHED, GOLDEN, compiled, key, portable, trace

from dfc.compiler.cbuild import NativeUnavailable, check_compiler

RECORD = json.loads((GOLDEN / "traces.json").read_text())


def _same(recorded: dict[str, str], now: dict[str, str]) -> None:
    missing = sorted(set(recorded) - set(now))
    assert not missing, f"outputs no longer readable: {missing}"
    changed = sorted(name for name in recorded if recorded[name] != now[name])
    assert not changed, f"{len(changed)} of {len(recorded)} outputs differ from the golden trace, first: {changed[:5]}"


@pytest.mark.parametrize("path", ARCHITECTURES)
def test_numpy_source_and_trace_are_unchanged(path):
    stepper = compiled(path)
    assert portable(stepper.source, path) == (GOLDEN / f"{key(path)}.numpy.py.txt").read_text()
    _same(RECORD[path]["numpy"], trace(stepper))


@pytest.mark.parametrize("path", ARCHITECTURES)
def test_c_step_trace_is_unchanged(path):
    try:
        check_compiler()
    except NativeUnavailable as exc:
        pytest.skip(f"no working C compiler: {exc}")
    stepper = compiled(path, native=True)
    assert portable(stepper.generated.source, path) == (GOLDEN / f"{key(path)}.native.py.txt").read_text()
    _same(RECORD[path]["native"], trace(stepper))


@pytest.mark.parametrize("path", sorted(BATCHED))
def test_batched_trace_is_unchanged(path):
    _same(RECORD[path][f"numpy_batch{BATCHED[path]}"], trace(compiled(path, batch=BATCHED[path])))


def test_the_record_covers_every_architecture_with_many_outputs():
    assert sorted(RECORD) == sorted(ARCHITECTURES)
    assert len(RECORD["architectures/curiosity/curiosity.yaml"]["numpy"]) > 100
