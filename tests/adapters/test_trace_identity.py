"""A closed-loop run's recorded trace stays bit-identical: speed work on the world, the adapters and the recording
must not move a single number (the committed results under experiments/results/ depend on the trajectories).

The run is the grid's (experiments/persistence.yaml: float32, ``pool`` noise, the baseline preset, the cube, the
fixed goals, models initialised per run), 25 s simulated: the architecture's first exploratory push (≈ 20-24 s),
its demonstration, the goal it discovers and the first error. Every step of the world-facing ports and the 0-D
nodes, the cube's pose at every step and the event log are compared with ``trace/cube_25s.npz``, recorded by the
code before the speed work of issue 16 (``record_trace`` below, run on commit b123f51).

If a change moves the trace BY DESIGN (new physics, a new model), the committed results move with it: re-record
with ``.venv/bin/python tests/adapters/test_trace_identity.py`` and say so in the commit (docs/sim.md, "where the
time goes").
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from adapters_helpers import BASELINE, CURIOSITY, PROBES

REFERENCE = Path(__file__).resolve().parent / "trace" / "cube_25s.npz"
NODES = ("locus_coeruleus.explore_node", "locus_coeruleus.exploit_node", "locus_coeruleus.slow_boost", "persistence.transient_action_mt", "persistence.threshold_node")
WORLD_OPTIONS = {"objects": ["cube"], "fixed_goals": ["up", "left", "right", "down"], "learning": {"models": {"init_per_run": True}}}
EVENT_NUMBERS = ("time_ms", "goal_angle", "field_position", "ee_x", "ee_y", "ee_z", "value")
EVENT_TEXTS = ("kind", "object", "detail")


def record_trace(directory: Path, seconds: float = 25.0) -> dict[str, np.ndarray]:
    """The grid's run for ``seconds``, recorded every step; its datasets as plain arrays."""
    import h5py

    from dfc.app.job import Job, execute, prepare, start
    from dfc.lang.diagnostics import Diagnostics

    record = directory / "trace.h5"
    job = Job(CURIOSITY, duration=f"{seconds} s", presets=[BASELINE], seed=1, dtype="float32", noise="pool", record=record,
              probes=[*PROBES, *NODES], every=1, world="panda", world_options=WORLD_OPTIONS)
    prepared = prepare(job, Diagnostics())
    outcome = execute(start(job, prepared), prepared.total)
    assert outcome.code == 0, outcome.message
    with h5py.File(record, "r") as f:
        trace = {"time": f["time"][:], "cube": f["world/objects/cube"][:]}
        trace.update({f"probe:{name}": f["probes"][name][:] for name in f["probes"]})
        events = f["world/events"][:]
    trace.update({f"event:{name}": events[name] for name in EVENT_NUMBERS})
    trace.update({f"event:{name}": np.array([v.decode() if isinstance(v, bytes) else str(v) for v in events[name]]) for name in EVENT_TEXTS})
    return trace


def first_difference(a: np.ndarray, b: np.ndarray) -> str:
    if a.shape != b.shape:
        return f"shape {list(a.shape)} instead of {list(b.shape)}"
    if a.dtype.kind in "fc":
        differs = ~((a == b) | (np.isnan(a) & np.isnan(b)))
    else:
        differs = a != b
    rows = np.flatnonzero(differs.reshape(len(a), -1).any(axis=1)) if a.ndim else np.array([0])
    return f"{len(rows)} rows differ, the first at row {rows[0]}: {a[rows[0]]!r} instead of {b[rows[0]]!r}"


def test_the_closed_loop_trace_is_bit_identical_to_the_reference(tmp_path):
    reference = dict(np.load(REFERENCE))
    trace = record_trace(tmp_path)
    assert len(reference["event:kind"]) >= 6 and "goal_discovered" in reference["event:kind"], "the reference run must include a push and its goal"
    assert sorted(trace) == sorted(reference), f"datasets {sorted(set(trace) ^ set(reference))} appeared or vanished"
    moved = {name: first_difference(trace[name], reference[name]) for name in reference if not np.array_equal(trace[name], reference[name], equal_nan=trace[name].dtype.kind == "f")}
    assert not moved, "the closed-loop trace moved (tests/adapters/test_trace_identity.py explains when to re-record):\n" + "\n".join(f"  {k}: {v}" for k, v in moved.items())


if __name__ == "__main__":  # re-record the reference (only when a change moves the trace by design)
    import tempfile

    with tempfile.TemporaryDirectory() as directory:
        arrays = record_trace(Path(directory), float(sys.argv[1]) if len(sys.argv) > 1 else 25.0)
    REFERENCE.parent.mkdir(exist_ok=True)
    np.savez_compressed(REFERENCE, **arrays)
    print(f"{REFERENCE}: {len(arrays)} arrays, {REFERENCE.stat().st_size} bytes")
