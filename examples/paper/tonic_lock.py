"""The tonic lock of the fixed-goal protocol (docs/architecture.md §5; issue 14 item 2): does the paper's own LC
(mid.json's `Core` group, imported) lock the way dfc's `locus_coeruleus` module does when driven by the same inputs?

    python examples/paper/tonic_lock.py record [SEED] [SECONDS] [OVERRIDE...]   # the closed loop of
        # experiments/persistence.yaml (baseline, cube): the LC's inputs and state -> out/tonic_lock/seedSEED.h5
        # (with overrides: seedSEED-changed.h5)
    python examples/paper/tonic_lock.py replay SEED [SECONDS] [N]      # the recording through both LCs, noise seeds 1..N
    python examples/paper/tonic_lock.py excerpt SEED                   # keep the seconds around the collapse (npz)
    python examples/paper/tonic_lock.py grid SEED [N] [FILTER]         # the excerpt through VARIANTS, noise seeds 1..N
    python examples/paper/tonic_lock.py fixes SEED [N] [FILTER]        # the same for FIXES (changes of dfc's LC)
    python examples/paper/tonic_lock.py threshold [dfc|mid] [OVERRIDE...]   # the boost at which a tonic peak holds itself
    python examples/paper/tonic_lock.py race dfc|mid E1,E2,... [OVERRIDE...]  # lc_race.py's race for either LC

examples/paper/README.md ("tonic_lock.py") has the numbers and their reading.
"""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
OUT = ROOT / "out" / "tonic_lock"
LC = "locus_coeruleus"
INPUTS = ("object_selection", "errors", "learning_progress", "attempts", "force", "unstuck")
STATE = ("slow_boost", "stop_node", "explore_node", "exploit_node", "active_node")
RECORD_EVERY = 5  # steps of 20 ms: 100 ms


def record(seed: int = 6, seconds: float = 400.0, out: Path | None = None, overrides: tuple[str, ...] = ()) -> Path:
    """Run the baseline run ``seed`` of experiments/persistence.yaml (its world, options, dtype and noise) for
    ``seconds`` and record the LC's inputs and state every 100 ms into ``out`` (an HDF5 recording); ``overrides``
    (``locus_coeruleus.…=…``) are added to the run's, to measure a change in the closed loop."""
    from dfc.app.job import execute, prepare, start
    from dfc.lang.diagnostics import Diagnostics
    from dfc.sweep import load_sweep, task_for

    sweep = load_sweep(ROOT / "experiments" / "persistence.yaml")
    run = next(r for r in sweep.runs() if r.values.get("preset") == "baseline" and r.seed == seed)
    out = out or OUT / f"seed{seed}.h5"
    out.parent.mkdir(parents=True, exist_ok=True)
    task = task_for(sweep, run, out.parent / "sweep")
    probes = [f"{LC}.{n}" for n in INPUTS] + [f"{LC}.{n}" for n in STATE]
    probes += [f"{LC}.tonic_nf:activation", f"{LC}.phasic_nf:activation", f"{LC}.object_decision_nf:activation"]
    job = replace(task.job, duration=f"{seconds:g} s", record=out, probes=probes, every=RECORD_EVERY,
                  overrides=[*task.job.overrides, *overrides],
                  command=f"examples/paper/tonic_lock.py record {seed} {seconds:g}")
    prepared = prepare(job, Diagnostics())
    outcome = execute(start(job, prepared), prepared.total)
    if outcome.code:
        raise SystemExit(outcome.message)
    print(f"{out}: {outcome.steps} steps in {outcome.wall_seconds:.0f} s")
    return out



# ------------------------------------------------------------------------------------------------
# The two LCs: dfc's module (in examples/paper/lc_race.yaml, the LC alone with its six inputs as ports) and
# mid.json's `Core` group, in a harness written next to its import with the same six ports.

MID_JSON = Path("/work/shared/cedar/mid.json")
MID_HARNESS = """# written by examples/paper/tonic_lock.py: mid.json's `Core` group (imported by dfc import-cedar) alone,
# with the ports of examples/paper/lc_race.yaml (dfc's LC alone) and the steps mid.json puts between those
# signals and Core
name: tonic_lock_mid
description: mid.json's Core group alone, its inputs as ports (replay of a closed-loop run).
dt: 20 ms
seed: 1
elements:
  object_selection: {kind: input_port, shape: [100]}
  errors: {kind: input_port, shape: [100, 100]}
  learning_progress: {kind: input_port, shape: [100, 100]}
  attempts: {kind: input_port, shape: [100, 100]}
  force: {kind: input_port}
  unstuck: {kind: input_port}
modules:
  Core: {file: Core.yaml}
couplings:
  - {from: object_selection, to: Core.external_input_30, kernel: {kind: gauss, amplitude: 1.5, sigma: 2}}  # Habbit/Convolution 7
  - {from: object_selection, to: Core.external_input_22, projection: {mapping: [drop], compression: max}}  # Habbit/Projection 3
  - {from: errors, to: Core.external_input_14}                 # IM update 2 -> Core (errors)
  - {from: learning_progress, to: Core.external_input_17}      # LP -> Core
  - {from: attempts, to: Core.external_input_32, gain: -0.4}   # persistence/Static Gain 4
  - {from: force, to: Core.external_input_31, gain: -2}        # persistence/Static Gain 16
  - {from: unstuck, to: Core.Ros_Float_3}
"""


class Harness:
    """One of the two LCs: its harness file and the paths of its elements."""

    def __init__(self, name: str, file: Path, prefix: str, tonic: str, phasic: str, boost: str, stop: str,
                 explore: str, exploit: str, limit: str, tonic_level: str):
        self.name, self.file = name, file
        self.tonic, self.phasic, self.boost, self.stop = (f"{prefix}.{n}" for n in (tonic, phasic, boost, stop))
        self.explore, self.exploit = f"{prefix}.{explore}", f"{prefix}.{exploit}"
        self.limit, self.tonic_level = limit, tonic_level  # override keys


def lcs(out: Path = OUT) -> dict[str, Harness]:
    """dfc's LC and mid.json's (imported into ``out``/mid when missing)."""
    mid = out / "mid"
    if not (mid / "harness.yaml").is_file():
        from dfc.io.cedar import import_cedar

        import_cedar(MID_JSON, mid, force=True)
        (mid / "harness.yaml").write_text(MID_HARNESS)
    return {
        "dfc": Harness("dfc", HERE / "lc_race.yaml", "lc", "tonic_nf", "phasic_nf", "slow_boost", "stop_node",
                  "explore_node", "exploit_node", "lc.boost_limit", "lc.tonic_resting_level"),
        "mid": Harness("mid", mid / "harness.yaml", "Core", "decision_tonic", "decision_phasic", "Iterative_Boost", "stop",
                  "explore", "exploit", "Core.Iterative_Boost.limit", "Core.decision_tonic.resting_level"),
    }


def simulator(lc: Harness, seed: int = 1, overrides: tuple[str, ...] = ()):
    import dfc
    from dfc.runtime.simulator import Simulator

    arch = dfc.load(lc.file, overrides=list(overrides))
    return Simulator(dfc.compile(arch, dtype="float32", seed=seed, noise="pool"))


def value(sim, element: str, output: str | None = None) -> np.ndarray:
    return np.asarray(sim.read(element, output))[0]


# ------------------------------------------------------------------------------------------------
# Replay: the recorded inputs, sample and hold at the recording's 100 ms


class Recorded:
    """The LC's inputs of a ``record`` recording, read frame by frame (one frame per 100 ms)."""

    def __init__(self, path: Path, scale_object: float = 1.0):
        import h5py

        self.file = h5py.File(path, "r")
        self.probes = self.file["probes"]
        self.frames = len(self.file["time"])
        self.step_ms = float(self.file["time"][0])
        self.scale_object = scale_object
        self.cache: dict[str, tuple[int, np.ndarray]] = {}

    def source(self, port: str):
        data = self.probes[f"{LC}.{port}"]
        scale = self.scale_object if port == "object_selection" else 1.0

        def at(time_ms: float) -> np.ndarray:
            i = min(int(time_ms // self.step_ms), self.frames - 1)
            hit = self.cache.get(port)
            if hit is None or hit[0] != i:
                hit = (i, np.asarray(data[i], dtype=np.float32) * scale)
                self.cache[port] = hit
            return hit[1]

        return at

    def series(self, name: str) -> np.ndarray:
        return self.probes[f"{LC}.{name}"][:]


def replay(lc: Harness, recording: Path, seconds: float, seed: int = 1, scale_object: float = 1.0,
           overrides: tuple[str, ...] = ()) -> dict[str, np.ndarray]:
    """Drive ``lc`` with the recorded inputs for ``seconds``; its boost, explore/exploit nodes and tonic-peak
    size every 100 ms."""
    rec = Recorded(recording, scale_object)
    sim = simulator(lc, seed, overrides)
    for port in INPUTS:
        sim.set_input(port, rec.source(port))
    frames = rec.probes[f"{LC}.object_selection"][: int(round(seconds * 1000 / rec.step_ms))] * np.float32(scale_object)
    return _trace(sim, lc, frames, rec.step_ms, 0.0)


def lock(trace: dict[str, np.ndarray], hold_s: float = 30.0) -> dict[str, float | str | bool | None]:
    """What the LC decides once the object-carried tonic peak collapses (the explore node's first fall): the
    first ignition after it (``decision`` tonic or phasic, its time and boost) and the state at the end (``end``).
    *Locked*: the explore node on for the last ``hold_s`` while the object input has faded (< 0.2), i.e. a tonic
    peak that holds itself."""
    t, boost, explore, exploit, obj = trace["time_s"], trace["boost"], trace["explore"], trace["exploit"], trace["object"]
    on, last = explore > 0.5, t >= t[-1] - hold_s
    locked = bool(on[last].all() and obj[last].max() < 0.2)
    end = "tonic" if on[-1] else "phasic" if exploit[-1] > 0.5 else "none"
    out: dict[str, float | str | bool | None] = {"locked": locked, "end": end, "end_boost": round(float(boost[-1]), 3),
                                                 "collapse_s": None, "decision": None, "decision_s": None, "boost": None}
    off = np.flatnonzero(on[:-1] & ~on[1:])
    if len(off) == 0:
        return out
    c = off[0] + 1
    lit = np.flatnonzero((explore[c:] > 0.5) | (exploit[c:] > 0.5))
    out["collapse_s"] = round(float(t[c]), 2)
    if len(lit):
        i = lit[0] + c
        out.update(decision="tonic" if explore[i] > 0.5 else "phasic", decision_s=round(float(t[i]), 2), boost=round(float(boost[i]), 3),
                   object_at_decision=round(float(obj[i]), 3))
    return out


# ------------------------------------------------------------------------------------------------
# The excerpt: the seconds around the collapse, small enough to keep (examples/paper/tonic_lock_seed6.npz)

EXCERPT = HERE / "tonic_lock_seed6.npz"
WINDOW_S = {6: (185.0, 265.0), 9: (177.0, 257.0)}  # 14 s before the collapse to 66 s after it


def excerpt_of(seed: int) -> Path:
    return HERE / f"tonic_lock_seed{seed}.npz"


def excerpt(recording: Path, out: Path, window: tuple[float, float]) -> Path:
    """Keep the LC's inputs of ``window`` (seconds) of a recording: object selection every 100 ms and the errors
    MT, which must be constant there (learning progress, attempts, force and unstuck zero), as in seed 6."""
    rec = Recorded(recording)
    a, b = (int(round(w * 1000 / rec.step_ms)) for w in window)
    errors = rec.probes[f"{LC}.errors"]
    for port in ("learning_progress", "attempts", "force", "unstuck"):
        peak = max(float(np.abs(rec.probes[f"{LC}.{port}"][i]).max()) for i in range(a, b))
        assert peak == 0.0, f"{recording}: `{port}` is not zero in {window} s ({peak}): the excerpt keeps only object selection and errors"
    change = max(float(np.abs(errors[i] - errors[a]).max()) for i in range(a, b))
    assert change == 0.0, f"{recording}: the errors MT changes in {window} s (by {change})"
    np.savez_compressed(out, object_selection=rec.probes[f"{LC}.object_selection"][a:b], errors=errors[a],
                        start_s=window[0], step_ms=rec.step_ms)
    return out


def replay_excerpt(lc: Harness, seed: int = 1, scale_object: float = 1.0, overrides: tuple[str, ...] = (),
                   path: Path = EXCERPT) -> dict[str, np.ndarray]:
    """Drive ``lc`` with the excerpt from a reset LC: the boost ramps from 0, the object lights the tonic NF as
    in the closed loop, then the object selection narrows and fades (at 199 s in seed 6)."""
    data = np.load(path)
    frames, step_ms, start = data["object_selection"] * np.float32(scale_object), float(data["step_ms"]), float(data["start_s"])
    sim = simulator(lc, seed, overrides)
    sim.set_input("errors", data["errors"])
    sim.set_input("object_selection", lambda t: frames[min(int(t // step_ms), len(frames) - 1)])
    return _trace(sim, lc, frames, step_ms, start)


def _trace(sim, lc: Harness, frames: np.ndarray, step_ms: float, start_s: float) -> dict[str, np.ndarray]:
    out: dict[str, list[float]] = {k: [] for k in ("time_s", "boost", "explore", "exploit", "tonic_cells", "object")}
    for i in range(len(frames)):
        sim.run(duration=f"{step_ms:g} ms")
        out["time_s"].append(start_s + (i + 1) * step_ms / 1000)
        out["boost"].append(float(value(sim, lc.boost)))
        out["explore"].append(float(value(sim, lc.explore)))
        out["exploit"].append(float(value(sim, lc.exploit)))
        out["tonic_cells"].append(int((value(sim, lc.tonic, "activation") > 0).sum()))
        out["object"].append(float(frames[i].max()))
    return {k: np.asarray(v) for k, v in out.items()}


VARIANTS = [  # (name, LC, overrides, object scale)
    ("dfc (tonic -1.0, phasic -1.05)", "dfc", (), 1.0),
    ("dfc, tonic -1.035", "dfc", ("lc.tonic_resting_level=-1.035",), 1.0),
    ("dfc, tonic -1.1 (mid.json's)", "dfc", ("lc.tonic_resting_level=-1.1",), 1.0),
    ("dfc, phasic -1.0 (mid.json's)", "dfc", ("lc.phasic_resting_level=-1.0",), 1.0),
    ("mid.json (tonic -1.1, phasic -1.0)", "mid", (), 1.0),
    ("mid.json, tonic -1.0 (dfc's)", "mid", ("Core.decision_tonic.resting_level=-1.0",), 1.0),
    ("mid.json, tonic -1.0, phasic -1.05 (= dfc)", "mid", ("Core.decision_tonic.resting_level=-1.0", "Core.decision_phasic.resting_level=-1.05"), 1.0),
    ("mid.json, object selection x 1.25", "mid", (), 1.25),
    ("mid.json, object selection x 1.5", "mid", (), 1.5),
    ("mid.json, object selection x 2", "mid", (), 2.0),
]

WEAK = 'lc.tonic_nf.lateral={"kind": "gauss", "sigma": 3, "amplitude": %s}'
FIXES = [  # candidate changes of dfc's LC (proposals; architectures/curiosity/ is unchanged)
    ("dfc, tonic kernel amplitude 0.7", "dfc", (WEAK % 0.7,), 1.0),
    ("dfc, tonic kernel amplitude 0.5", "dfc", (WEAK % 0.5,), 1.0),
    ("dfc, tonic kernel amplitude 0.3", "dfc", (WEAK % 0.3,), 1.0),
    ("dfc, tonic kernel amplitude 0.1", "dfc", (WEAK % 0.1,), 1.0),
    ("dfc, tonic global inhibition -0.03", "dfc", ("lc.tonic_nf.global_inhibition=-0.03",), 1.0),
]


def summary(name: str, results: list[dict]) -> str:
    """One line: how many runs lock, the first decision after the collapse (with its boost) and the end state."""
    def span(values: list[float]) -> str:
        return f"{min(values):.3f}-{max(values):.3f}" if values else "-"

    tonic = [r["boost"] for r in results if r["decision"] == "tonic"]
    phasic = [r["boost"] for r in results if r["decision"] == "phasic"]
    ends = {e: sum(r["end"] == e for r in results) for e in ("tonic", "phasic", "none")}
    return (f"{name}: locked {sum(bool(r['locked']) for r in results)}/{len(results)}; first decision after the collapse: "
            f"tonic {len(tonic)} (boost {span(tonic)}), phasic {len(phasic)} (boost {span(phasic)}); "
            f"at the end: tonic {ends['tonic']}, phasic {ends['phasic']}, none {ends['none']}")


# ------------------------------------------------------------------------------------------------
# The boost at which a tonic peak holds itself without object input


def sustains(lc: Harness, boost: float, seed: int = 1, object_profile: np.ndarray | None = None, hold_s: float = 30.0,
             overrides: tuple[str, ...] = ()) -> bool:
    """With the slow boost clamped at ``boost`` (its limit) and the phasic NF held down (attempts 5 everywhere:
    -2), light a tonic peak with the object input ``object_profile`` for 5 s, take the input away and say whether
    the peak is still there ``hold_s`` later."""
    sim = simulator(lc, seed, (f"{lc.limit}={boost}",) + tuple(overrides))
    sim.set_input("attempts", np.full((100, 100), 5.0, dtype=np.float32))
    sim.run(duration=f"{boost / 0.35 + 2:.2f} s")  # the ramp reaches the limit
    if int((value(sim, lc.tonic, "activation") > 0).sum()):
        return True  # the boost alone lit the tonic NF (h + boost + noise > 0)
    assert abs(float(value(sim, lc.boost)) - boost) < 1e-3, (lc.name, boost, float(value(sim, lc.boost)))
    if object_profile is None:
        object_profile = np.exp(-0.5 * ((np.arange(100) - 24) / 3.0) ** 2).astype(np.float32)
    sim.set_input("object_selection", object_profile)
    sim.run(duration="5 s")
    sim.set_input("object_selection", np.zeros(100, dtype=np.float32))
    sim.run(duration=f"{hold_s:g} s")
    return int((value(sim, lc.tonic, "activation") > 0).sum()) > 0


def threshold(lc: Harness, low: float = 0.3, high: float = 1.05, seed: int = 1, tol: float = 0.005, **kw) -> float:
    """The least clamped boost at which a tonic peak holds itself without object input (bisection)."""
    assert sustains(lc, high, seed, **kw) and not sustains(lc, low, seed, **kw), (lc.name, low, high)
    while high - low > tol:
        mid = 0.5 * (low + high)
        low, high = (low, mid) if sustains(lc, mid, seed, **kw) else (mid, high)
    return round(high, 3)


# ------------------------------------------------------------------------------------------------
# The paper's 0.05 criterion (the LC race of examples/paper/lc_race.py, for either LC and any overrides)

RACE_GOAL, RACE_PERIOD_S = (38, 24), 15.0


def race(lc: Harness, error: float, count: int = 20, seed: int = 1, overrides: tuple[str, ...] = ()) -> str:
    """lc_race.py's protocol: one goal with stored error ``error`` (a σ-3 bump at goal 38, colour 24), no object;
    the force (1 for 3 s every 15 s) cuts the active node and resets the boost; 11 s into each period the winner:
    one letter per race, T tonic, P phasic, - neither."""
    g = np.arange(100, dtype=np.float32)
    bump = np.exp(-0.5 * (((g[:, None] - RACE_GOAL[0]) / 3) ** 2 + ((g[None, :] - RACE_GOAL[1]) / 3) ** 2)) * np.float32(error)
    sim = simulator(lc, seed, overrides)
    sim.set_input("errors", bump.astype(np.float32))
    period = RACE_PERIOD_S * 1000
    sim.set_input("force", lambda t: np.float32(1.0 if (t % period) >= period - 3000 and t >= period - 3000 else 0.0))
    out = ""
    for _ in range(count):
        sim.run(duration=f"{RACE_PERIOD_S - 4:g} s")
        out += "T" if value(sim, lc.explore) > 0.5 else "P" if value(sim, lc.exploit) > 0.5 else "-"
        sim.run(duration="4 s")
    return out


if __name__ == "__main__":
    what, args = sys.argv[1], sys.argv[2:]
    if what == "record":
        seed = int(args[0]) if args else 6
        name = f"seed{seed}" + ("-changed" if len(args) > 2 else "")
        record(seed, float(args[1]) if len(args) > 1 else 400.0, OUT / f"{name}.h5", tuple(args[2:]))
    elif what == "replay":
        seed = int(args[0]) if args else 6
        seconds = float(args[1]) if len(args) > 1 else 300.0
        noise_seeds = range(1, 1 + (int(args[2]) if len(args) > 2 else 1))
        for lc in lcs().values():
            for s in noise_seeds:
                print(lc.name, "noise seed", s, lock(replay(lc, OUT / f"seed{seed}.h5", seconds, s)), flush=True)
    elif what == "excerpt":
        seed = int(args[0]) if args else 6
        print(excerpt(OUT / f"seed{seed}.h5", excerpt_of(seed), WINDOW_S[seed]))
    elif what in ("grid", "fixes"):  # fixes SEED N: the same for the candidate changes of FIXES; grid SEED N: the excerpt of SEED through both LCs and their variants, noise seeds 1..N
        seed, count = (int(args[0]) if args else 6), (int(args[1]) if len(args) > 1 else 10)
        only = args[2] if len(args) > 2 else ""
        for name, key, overrides, scale in [v for v in (VARIANTS if what == "grid" else FIXES) if only in v[0]]:
            lc = lcs()[key]
            results = [lock(replay_excerpt(lc, s, scale, overrides, excerpt_of(seed))) for s in range(1, count + 1)]
            print(summary(name, results), flush=True)
    elif what == "race":  # race LC E1,E2,... [overrides...]
        lc, errors = lcs()[args[0]], [float(e) for e in args[1].split(",")]
        for e in errors:
            won = race(lc, e, overrides=tuple(args[2:]))
            print(f"{lc.name} {' '.join(args[2:])} E {e:g} (P {0.4 * e:.3f}): phasic {won.count('P')}/20, tonic {won.count('T')}/20", flush=True)
    elif what == "threshold":
        which = [args[0]] if args else ["dfc", "mid"]
        for name in which:
            print(name, " ".join(args[1:]), "self-sustaining boost", threshold(lcs()[name], overrides=tuple(args[1:])), flush=True)
