"""A fuzzer over checkpoint files: truncated, bit-flipped, overwritten and structurally mutated ``.npz`` files
(over 2,000 of them, in process, derandomized) loaded with ``Simulator.load_state``. The only error allowed is
``CheckpointError`` (a user error naming the file); nothing hangs; and a damaged file that loads all the same
(a flip in a zip field no checksum covers) gives exactly the saved state: never a silently different one.

Run with ``-s`` to see the counts."""

from __future__ import annotations

import io
import json
import tempfile
from collections import Counter
from pathlib import Path
from typing import Any, Callable, Iterator

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dfc
from dfc.runtime.checkpoint import CheckpointError, _encode
from dfc.runtime.simulator import Simulator
from hangs import no_hang

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = 300
FUZZ = settings(max_examples=EXAMPLES, derandomize=True, database=None, deadline=None, suppress_health_check=list(HealthCheck))
TOTAL: Counter[str] = Counter()


def _compiled() -> Any:
    return dfc.compile(str(ROOT / "examples" / "detection.yaml"), seed=2)


def _reference() -> Any:
    return dfc.ReferenceInterpreter(dfc.network(str(ROOT / "examples" / "habituation.yaml")), seed=2)


STEPPERS: dict[str, Callable[[], Any]] = {"compiled": _compiled, "reference": _reference}


class Target:
    """A saved checkpoint (its bytes and state) and a simulator to load mutants into."""

    def __init__(self, make: Callable[[], Any], folder: Path):
        sim = Simulator(make())
        sim.run(steps=7)
        self.file = folder / "saved.npz"
        sim.save_state(self.file)
        self.data = self.file.read_bytes()
        self.state = _fingerprint(sim.stepper.state_dict())
        self.sim = Simulator(make())
        self.mutant = folder / "mutant.npz"

    def load(self, content: bytes) -> str:
        """``loaded`` or ``rejected``; any other exception, or a hang, fails the test."""
        self.mutant.write_bytes(content)
        with no_hang("loading a checkpoint"):
            try:
                self.sim.load_state(self.mutant)
            except CheckpointError as exc:
                assert str(exc).startswith(f"{self.mutant}: error: "), str(exc)
                return "rejected"
        return "loaded"


def _fingerprint(state: dict[str, Any]) -> str:
    return json.dumps(_encode(state), sort_keys=True)


@pytest.fixture(scope="module", params=list(STEPPERS))
def target(request) -> Iterator[Target]:
    with tempfile.TemporaryDirectory(prefix="dfc-fuzz-ckpt-") as folder:
        yield Target(STEPPERS[request.param], Path(folder))


def _report(name: str, counts: Counter[str]) -> None:
    TOTAL.update(counts)
    print(f"\n{name}: {sum(counts.values())} mutants, {counts['rejected']} rejected (CheckpointError), {counts['loaded']} loaded; all files so far: {sum(TOTAL.values())}")
    assert sum(counts.values()) >= EXAMPLES * 0.9  # hypothesis ran the examples (a few may repeat)


def _damaged(target: Target, content: bytes) -> str:
    """A byte-level mutant: if it loads, it must load exactly the saved state."""
    outcome = target.load(content)
    if outcome == "loaded":
        assert _fingerprint(target.sim.stepper.state_dict()) == target.state, "a damaged checkpoint loaded a different state"
    return outcome


def test_truncated_checkpoints(target):
    counts: Counter[str] = Counter()

    @FUZZ
    @given(st.integers(0, len(target.data) - 1))
    def check(length: int) -> None:
        counts[_damaged(target, target.data[:length])] += 1

    check()
    _report("truncated", counts)
    assert counts["loaded"] == 0  # a zip cut short never passes


def test_bit_flipped_checkpoints(target):
    counts: Counter[str] = Counter()

    @FUZZ
    @given(st.lists(st.integers(0, 8 * len(target.data) - 1), min_size=1, max_size=8))
    def check(bits: list[int]) -> None:
        data = bytearray(target.data)
        for bit in bits:
            data[bit // 8] ^= 1 << (bit % 8)
        counts[_damaged(target, bytes(data))] += 1

    check()
    _report("bit-flipped", counts)


def test_overwritten_checkpoints(target):
    counts: Counter[str] = Counter()

    @FUZZ
    @given(st.integers(0, len(target.data) - 1), st.binary(min_size=1, max_size=64), st.booleans())
    def check(offset: int, patch: bytes, insert: bool) -> None:
        data = target.data[:offset] + patch + target.data[offset + (0 if insert else len(patch)):]
        counts[_damaged(target, data)] += 1

    check()
    _report("overwritten or inserted bytes", counts)


JSON = st.recursive(st.none() | st.booleans() | st.integers(-2**70, 2**70) | st.floats() | st.text(max_size=8), lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner, max_size=4), max_leaves=12)
ARRAYS = st.sampled_from(["f8", "f4", "i8", "u1", "?", "U3", "S4", "c16", "O", "V8"]).flatmap(
    lambda dtype: st.lists(st.integers(0, 5), max_size=3).map(lambda shape: _array(dtype, tuple(shape)))
)


def _array(dtype: str, shape: tuple[int, ...]) -> np.ndarray:
    if dtype == "O":
        return np.full(shape, None, dtype=object)
    return np.ones(shape, dtype=dtype)


def test_structurally_mutated_checkpoints(target):
    """Valid zips with a mutated ``__meta__`` (keys dropped or given other JSON values, not JSON at all) or
    mutated buffers (removed, another dtype or shape, NaN, a pickled object array, an unknown entry)."""
    arrays = dict(np.load(io.BytesIO(target.data)))
    meta = json.loads(str(arrays["__meta__"]))
    buffers = [k for k in arrays if k.startswith("b:")]
    counts: Counter[str] = Counter()

    @FUZZ
    @given(st.data())
    def check(data: st.DataObject) -> None:
        mutant = dict(arrays)
        kind = data.draw(st.sampled_from(["meta key", "meta value", "meta text", "buffer", "drop buffer", "nan", "entry"]))
        if kind == "meta key":
            mutant["__meta__"] = np.array(json.dumps({k: v for k, v in meta.items() if k != data.draw(st.sampled_from(sorted(meta)))}))
        elif kind == "meta value":
            mutant["__meta__"] = np.array(json.dumps({**meta, data.draw(st.sampled_from(sorted(meta))): data.draw(JSON)}))
        elif kind == "meta text":
            mutant["__meta__"] = data.draw(st.sampled_from([np.array(data.draw(st.text(max_size=20))), np.array(b"{}"), np.zeros(3), np.array("[" * 5000)]))
        elif kind == "buffer":
            mutant[data.draw(st.sampled_from(buffers))] = data.draw(ARRAYS)
        elif kind == "drop buffer":
            del mutant[data.draw(st.sampled_from(buffers))]
        elif kind == "nan":
            name = data.draw(st.sampled_from(buffers))
            mutant[name] = np.where(np.arange(arrays[name].size).reshape(arrays[name].shape) == 0, np.nan, arrays[name]) if arrays[name].size else arrays[name]
        else:
            mutant[data.draw(st.sampled_from(["b:nonexistent", "extra", "__meta__x"]))] = np.zeros(2)
        stream = io.BytesIO()
        np.savez(stream, **mutant)
        counts[target.load(stream.getvalue())] += 1

    check()
    _report("structurally mutated", counts)


def test_random_bytes_and_foreign_files(target):
    counts: Counter[str] = Counter()

    @FUZZ
    @given(st.one_of(st.binary(max_size=512), st.binary(max_size=64).map(lambda tail: b"PK\x03\x04" + tail), st.just(b"")))
    def check(content: bytes) -> None:
        counts[target.load(content)] += 1

    check()
    _report("random bytes", counts)
    assert counts["loaded"] == 0
