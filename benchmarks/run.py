"""dfc's speed, measured side by side in one process (``make bench``).

Sections (``--only`` picks some):

``examples``   every example architecture: steps/s of the generated step and of the reference interpreter,
               float64 and float32, their ratio, the compile time;
``field``      one 100 x 100 field with a 31 x 31 Gaussian lateral kernel: us per step, per convolution method;
``curiosity``  the paper's architecture: steps/s per dtype and noise generator, the reference interpreter,
               compile time, the convolution method each kernel got;
``noise``      ns per number of each noise generator (a 100 x 100 float32 field's draw, scale and add; philox
               in NumPy and in the C kernels) and the curiosity architecture's float32 steps/s with each;
``imports``    mid.json through ``dfc import-cedar`` and the two COSIVINA presets through ``dfc import-cosivina``;
``scene``      a workload the size of COSIVINA's scene representation (benchmarks/architectures/scene_like.yaml);
``peer``       cosivina_python (numba, after its warm-up, and plain) against dfc float32 and float64 on three
               COSIVINA presets, each imported with ``dfc import-cosivina``, noise as in the file and off,
               alternating runs (benchmarks/peer.py);
``world``      the closed loop on the simulated Panda (ground-truth perception) and on the replay world:
               simulated seconds per wall second, CPU s per simulated s;
``grid``       the paper's whole experiment grid in CPU hours and hours on this machine's cores, from one measured
               run of each spec, as ``dfc sweep`` runs it (benchmarks/grid.py; ~7 min);
``live``       ``dfc live`` on the curiosity architecture at its default refresh, with and without a page in a real
               Chromium, against ``dfc run`` headless (benchmarks/bench_live.py).

Each figure is the best of several timed runs (``--repeats``); ``--quick`` shortens every run (a smoke test).
``--json FILE`` also writes the numbers. Timings on a loaded machine are slower: compare ratios.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Callable, Optional

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # one core, as the targets are stated
ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

import dfc  # noqa: E402
from dfc.compiler import native_noise  # noqa: E402
from dfc.semantics.noise import DEFAULT as NOISE_DEFAULT  # noqa: E402

SHARED = ROOT.parent / "shared"
CURIOSITY = ROOT / "architectures" / "curiosity" / "curiosity.yaml"
SECTIONS = ("examples", "field", "curiosity", "noise", "imports", "scene", "peer", "world", "grid", "live")


class Bench:
    def __init__(self, quick: bool, repeats: int):
        self.quick = quick
        self.repeats = repeats
        self.results: dict[str, Any] = {}

    def rate(self, stepper: Any, steps: int, clock: Callable[[], float] = time.perf_counter) -> float:
        """Steps per second: best of ``repeats`` runs of ``steps`` steps, after a warm-up (``clock``: wall time,
        or ``time.process_time`` for this process's CPU time, which a shared machine disturbs less)."""
        steps = max(5, steps // 10) if self.quick else steps
        if hasattr(stepper, "wait_native"):
            stepper.wait_native()  # measure the kernels, not the NumPy step that runs while they are built
        stepper.run(min(steps, 20))
        best = float("inf")
        for _ in range(1 if self.quick else self.repeats):
            start = clock()
            stepper.run(steps)
            best = min(best, clock() - start)
        return steps / best

    def record(self, section: str, row: dict[str, Any]) -> None:
        self.results.setdefault(section, []).append(row)


def table(title: str, header: list[str], rows: list[list[Any]]) -> None:
    cells = [[str(c) for c in header]] + [[_fmt(c) for c in row] for row in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    print(f"\n## {title}")
    for k, row in enumerate(cells):
        print("  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(row, widths))))
        if k == 0:
            print("  ".join("-" * w for w in widths))
    sys.stdout.flush()


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        if value >= 100:
            return f"{value:,.0f}"
        if value >= 10:
            return f"{value:.1f}"
        return f"{value:.2f}"
    return str(value)


def compiled_and_reference(bench: Bench, name: str, network: Any, steps: int, ref_steps: int, rows: list, section: str) -> None:
    for dtype in ("float64", "float32"):
        start = time.perf_counter()
        compiled = dfc.compile(network, dtype=dtype, noise="numpy")
        compile_s = time.perf_counter() - start
        fast = bench.rate(compiled, steps)
        slow = bench.rate(dfc.ReferenceInterpreter(network, dtype=dtype, noise="numpy"), ref_steps)
        rows.append([name, dtype, fast, slow, fast / slow, compile_s])
        bench.record(section, {"name": name, "dtype": dtype, "compiled_steps_per_s": fast, "reference_steps_per_s": slow, "compile_s": compile_s})


def section_examples(bench: Bench) -> None:
    rows: list = []
    for path in sorted((ROOT / "examples").glob("*.yaml")):
        compiled_and_reference(bench, path.stem, dfc.network(str(path)), 2000, 300, rows, "examples")
    table("examples: generated step vs reference interpreter (numpy noise)", ["example", "dtype", "compiled steps/s", "reference steps/s", "ratio", "compile s"], rows)


FIELD_YAML = """
name: field_100x100
dt: 10 ms
kernels:
  lateral: {kind: gauss, amplitude: 1.0, sigma: 6, limit: 5}
elements:
  u: {kind: field, shape: [100, 100], tau: 100 ms, resting_level: -5, sigmoid: {kind: abs, beta: 100}, lateral: [lateral], noise: NOISE}
  stimulus: {kind: gauss_input, shape: [100, 100], center: [50, 50], sigma: [5, 5], amplitude: 7}
couplings:
  - {from: stimulus, to: u}
"""


def section_field(bench: Bench) -> None:
    rows: list = []
    with tempfile.TemporaryDirectory() as tmp:
        for noise in (0.0, 0.2):
            path = Path(tmp) / f"field_{noise}.yaml"
            path.write_text(FIELD_YAML.replace("NOISE", str(noise)))
            network = dfc.network(str(path))
            for method in (None, "taps", "banded", "matrix", "fft"):
                for dtype in ("float32", "float64"):
                    for gen in ("pool", "numpy") if noise else ("numpy",):
                        compiled = dfc.compile(network, dtype=dtype, noise=gen, convolution=method)
                        chosen = compiled.convolutions[0].method
                        us = 1e6 / bench.rate(compiled, 3000)
                        label = f"auto ({chosen})" if method is None else method
                        rows.append([label, dtype, f"{noise:g}" + (f" {gen}" if noise else ""), us])
                        bench.record("field", {"method": label, "dtype": dtype, "noise": noise, "generator": gen, "us_per_step": us})
    table("one 100 x 100 field, 31 x 31 Gaussian lateral kernel (target: <= 60 us/step float32)", ["convolution", "dtype", "noise", "us/step"], rows)


def section_curiosity(bench: Bench) -> None:
    network = dfc.network(str(CURIOSITY))
    rows: list = []
    for dtype, gen in (("float32", "philox"), ("float32", "pool"), ("float64", "philox"), ("float64", "pool")):
        for native in (True, False):
            start = time.perf_counter()
            compiled = dfc.compile(network, dtype=dtype, noise=gen, native=native)
            compile_s = time.perf_counter() - start
            rate = bench.rate(compiled, 1000)
            kind = "native kernels" if compiled.native else "NumPy only"
            rows.append([dtype, gen, kind, rate, rate * network.dt_ms / 1000.0, compile_s])
            bench.record("curiosity", {"dtype": dtype, "noise": gen, "native": bool(compiled.native), "steps_per_s": rate, "compile_s": compile_s})
    ref = bench.rate(dfc.ReferenceInterpreter(network, dtype="float64", noise="pool"), 60)
    rows.append(["float64", "pool", "reference interpreter", ref, ref * network.dt_ms / 1000.0, 0.0])
    bench.record("curiosity", {"dtype": "float64", "noise": "pool", "reference_steps_per_s": ref})
    table(f"curiosity architecture ({len(network.nodes)} graph nodes; target: >= 1000 steps/s float32 with noise; compile s with the C library cached)",
          ["dtype", "noise", "step", "steps/s", "x real time", "compile s"], rows)
    first, ready = cold_start(network)
    bench.record("curiosity", {"cold_first_step_s": first, "cold_native_ready_s": ready})
    table("curiosity: a cold start (nothing cached; target: compile < 1 s)", ["float32 pool", "s"],
          [["dfc.compile + first step (NumPy step; the kernels build on a thread)", first], ["until the kernels are on", ready]])
    compiled = dfc.compile(network, dtype="float32", noise="pool")
    methods: dict[str, int] = {}
    for choice in compiled.convolutions:
        methods[choice.method] = methods.get(choice.method, 0) + 1
    detail = [[c.where, c.kernels, "x".join(map(str, c.shape)) or "0-D", c.method] for c in compiled.convolutions if c.shape and len(c.shape) == 2]
    table("curiosity: convolution method of every 2-D kernel (" + ", ".join(f"{v} {k}" for k, v in sorted(methods.items())) + " in all)",
          ["where", "kernel", "shape", "method"], detail)


def cold_start(network: Any) -> tuple[float, float]:
    """(compile + first step, until the native kernels are on) with an empty kernel cache."""
    saved = os.environ.get("DFC_CACHE_DIR")
    with tempfile.TemporaryDirectory() as cache:
        os.environ["DFC_CACHE_DIR"] = cache
        try:
            start = time.perf_counter()
            compiled = dfc.compile(network, dtype="float32", noise="pool")
            compiled.step()
            first = time.perf_counter() - start
            compiled.wait_native()
            return first, time.perf_counter() - start
        finally:
            if saved is None:
                del os.environ["DFC_CACHE_DIR"]
            else:
                os.environ["DFC_CACHE_DIR"] = saved


def section_imports(bench: Bench) -> None:
    rows: list = []
    with tempfile.TemporaryDirectory() as tmp:
        jobs: list[tuple[str, Callable[[Path], Path]]] = []
        mid = SHARED / "cedar" / "mid.json"
        if mid.exists():
            jobs.append(("mid.json (Cedar)", lambda out: _import("cedar", mid, out)))
        for preset in sorted((SHARED / "cosivina").glob("preset*.json")):
            jobs.append((f"{preset.stem} (COSIVINA)", lambda out, p=preset: _import("cosivina", p, out)))
        for name, job in jobs:
            start = time.perf_counter()
            path = job(Path(tmp) / (name.split()[0].replace(".json", "") + ".yaml"))
            import_s = time.perf_counter() - start
            network = dfc.network(str(path))
            start = time.perf_counter()
            compiled = dfc.compile(network, dtype="float32", noise="pool")
            compile_s = time.perf_counter() - start
            fast32 = bench.rate(compiled, 500)
            fast64 = bench.rate(dfc.compile(network, dtype="float64", noise="numpy"), 500)
            rows.append([name, len(network.nodes), import_s, compile_s, fast32, fast64])
            bench.record("imports", {"name": name, "nodes": len(network.nodes), "import_s": import_s, "compile_s": compile_s, "float32_pool_steps_per_s": fast32, "float64_numpy_steps_per_s": fast64})
    table("imported architectures", ["source", "graph nodes", "import s", "compile s", "float32 pool steps/s", "float64 numpy steps/s"], rows)


def _import(kind: str, source: Path, out: Path) -> Path:
    """Run an importer as ``dfc import-cedar`` / ``dfc import-cosivina`` do; returns the main YAML file."""
    if kind == "cedar":
        from dfc.io.cedar import import_cedar

        import_cedar(source, out, force=True)
        return out / "main.yaml"
    from dfc.io.cosivina import import_file, write_checked

    write_checked(import_file(source).yaml, out)
    return out


def section_scene(bench: Bench) -> None:
    network = dfc.network(str(ROOT / "benchmarks" / "architectures" / "scene_like.yaml"))
    rows: list = []
    for dtype, gen in (("float32", "philox"), ("float32", "pool"), ("float64", "philox"), ("float64", "pool")):
        for native in (True, False):
            compiled = dfc.compile(network, dtype=dtype, noise=gen, native=native)
            rate = bench.rate(compiled, 1000)
            rows.append([dtype, gen, "native kernels" if compiled.native else "NumPy only", rate])
            bench.record("scene", {"dtype": dtype, "noise": gen, "native": bool(compiled.native), "steps_per_s": rate})
    table("six 2-D fields, the size of COSIVINA's scene representation (benchmarks/architectures/scene_like.yaml; the peer itself: section peer)",
          ["dtype", "noise", "step", "steps/s"], rows)


def section_peer(bench: Bench) -> None:
    """cosivina_python measured in this run (benchmarks/peer.py): never a figure from elsewhere."""
    import peer

    if not peer.PEER.is_dir():
        print(f"\n## peer: {peer.PEER} not found (cosivina_python beside the repository); section skipped")
        return
    # CPU time compares work: dfc draws its philox noise in place, as the single-threaded peer does (the noise
    # thread, dfc/compiler/native_noise.py, would make dfc faster in wall time for ~10 % more CPU)
    with native_noise.drawn_in_place(override_user=True), tempfile.TemporaryDirectory() as tmp:
        rows, warm, notes = peer.measure(bench.quick, bench.repeats, Path(tmp), lambda row: bench.record("peer", row))
    for note in notes:
        print(f"\nnote: {note}")
    table("cosivina_python numba: its warm-up (numba compiles on the first 20 steps; s)", ["preset", "variant", "numba warm-up s", "plain first 20 steps s"], warm)
    table(f"the peer in this run: steps/s (CPU time), dfc (noise {NOISE_DEFAULT}, drawn in place) vs cosivina_python, alternating runs, best of {1 if bench.quick else bench.repeats} "
          "(targets: >= 6x numba float32, >= 3x float64)",
          ["preset", "variant", "dfc float32", "dfc float64", "cosivina numba", "cosivina plain", "float32 / numba", "float64 / numba"], rows)


def section_noise(bench: Bench) -> None:
    """What fresh noise costs: each generator's adder on one 100 x 100 float32 field (draw, scale, add: ns
    per number), philox also in the C kernels, and the curiosity architecture's native float32 step with each."""
    from dfc.compiler.cbuild import philox_probe_library
    from dfc.semantics.noise import METHODS, NoiseSource

    rows: list = []
    cells, calls = 100 * 100, 20 if bench.quick else 400
    dst = np.zeros((1, 100, 100), np.float32)
    for method in METHODS:
        add = NoiseSource([1], np.float32, method).adder("u", (100, 100), 0.1)
        rows.append([method, "NumPy step", _ns_per_number(lambda: add(dst), calls, cells, bench.repeats)])
    try:
        ctr = np.array([1, 2, 0, 0], np.uint32)
        pointers = (ctr.ctypes.data, dst.reshape(-1).ctypes.data)  # once: a .ctypes lookup per call costs ~0.1 ns a number
        for vector, where in ((True, "C kernels"), (False, "C kernels, scalar path")):
            lib = philox_probe_library(vector)
            where += " (AVX2)" if lib.dfc_vector() else ""
            rows.append(["philox", where, _ns_per_number(lambda: lib.dfc_noise_f_n(*pointers, cells, 0.1), calls * 5, cells, bench.repeats)])
    except Exception as exc:  # noqa: BLE001 - no compiler: the NumPy rows stand alone
        rows.append(["philox", f"C kernels unavailable: {exc}", ""])
    for row in rows:
        bench.record("noise", {"generator": row[0], "where": row[1], "ns_per_number": row[2]})
    table("noise: ns per number, CPU time (one 100 x 100 float32 field: draw, scale and add)", ["generator", "where", "ns/number"], rows)
    network = dfc.network(str(CURIOSITY))
    compiled = {g: dfc.compile(network, dtype="float32", noise=g) for g in METHODS}
    for c in compiled.values():
        c.wait_native()
    lib = compiled["philox"].ns.get("_native_lib")
    # philox twice: the next step's numbers drawn by the noise thread (dfc/compiler/native_noise.py), and in place
    cases = [("philox", 1), ("philox", 0)] if lib is not None else [("philox", None)]
    cases += [(g, None) for g in METHODS if g != "philox"]
    best = {case: (0.0, 0.0) for case in cases}
    steps = 30 if bench.quick else 300
    for _ in range(1 if bench.quick else bench.repeats):  # alternating: a drifting machine slows each alike
        for case in cases:
            g, thread = case
            if thread is not None:
                lib.dfc_prefetch(thread)
            c = compiled[g]
            c.run(20)
            wall, cpu = time.perf_counter(), time.process_time()
            c.run(steps)
            rates = (steps / (time.perf_counter() - wall), steps / (time.process_time() - cpu))
            best[case] = tuple(max(a, b) for a, b in zip(best[case], rates))
    if lib is not None:
        lib.dfc_prefetch(int(native_noise.prefetch()))
    pool, numpy_ = best[("pool", None)], best[("numpy", None)]
    rows = []
    for (g, thread), (wall, cpu) in best.items():
        label = g if thread is None else f"{g} ({'noise thread' if thread else 'in place'})"
        rows.append([label, wall, wall / pool[0], wall / numpy_[0], cpu, cpu / pool[1], cpu / numpy_[1]])
        bench.record("noise", {"curiosity_float32_steps_per_s": wall, "cpu_steps_per_s": cpu, "generator": g, "noise_thread": thread})
    table("noise: curiosity float32, native kernels, wall time and CPU time (all threads) (targets for philox: >= 95 % of pool, >= 4x numpy)",
          ["generator", "steps/s wall", "x pool", "x numpy", "steps/s CPU", "x pool", "x numpy"], rows)


def _ns_per_number(call: Callable[[], Any], calls: int, cells: int, repeats: int) -> float:
    call()
    best = float("inf")
    for _ in range(max(1, repeats)):
        start = time.process_time()
        for _ in range(calls):
            call()
        best = min(best, time.process_time() - start)
    return best / calls / cells * 1e9


def section_world(bench: Bench) -> None:
    """The closed loop as the grid runs it (experiments/persistence.yaml: the baseline preset, the cube, the fixed
    goals, float32; no recording), 60 s simulated, with the default noise and with the grid's ``pool``, and the
    replay world. Each row runs ``min(repeats, 3)`` times, each in a fresh simulator and world, the noises
    alternating: the best counts, as everywhere here, and the table gives the slowest too (this machine's speed
    varies by ±5 %, more while other work runs). CPU s per simulated s is the process's CPU time of the best run."""
    from dfc.adapters.binding import attach_world
    from dfc.runtime.simulator import Simulator
    from dfc.sweep.spec import load_sweep

    grid = load_sweep(ROOT / "experiments" / "persistence.yaml")
    options = {**grid.spec.options, "objects": list(grid.spec.objects)}
    arch = dfc.load(str(CURIOSITY), presets=list(grid.axes["preset"][0]))  # baseline
    network = dfc.network(arch)
    seconds = 10.0 if bench.quick else 60.0
    runs = 1 if bench.quick else max(1, min(bench.repeats, 3))
    steps = int(round(seconds * 1000.0 / arch.dt_ms))
    noises = list(dict.fromkeys([NOISE_DEFAULT, grid.spec.noise]))
    cases = [("panda", noise, options) for noise in noises] + [("replay", NOISE_DEFAULT, {})]
    timings: dict[int, list[tuple[float, float]]] = {k: [] for k in range(len(cases))}
    summaries: dict[int, str] = {}
    for _ in range(runs):
        for k, (world, noise, world_options) in enumerate(cases):
            compiled = dfc.compile(network, dtype="float32", noise=noise, seed=1)
            compiled.wait_native()  # measure the kernels, not the NumPy step that runs while they are built
            sim = Simulator(compiled)
            attached = attach_world(sim, world, world_options, None, arch)
            wall, cpu = time.perf_counter(), time.process_time()
            sim.run(steps=steps, before_step=attached.before_step, after_step=attached.after_step)
            timings[k].append((time.perf_counter() - wall, time.process_time() - cpu))
            summaries[k] = attached.summary()
            attached.close()
    rows: list = []
    for k, (world, noise, _) in enumerate(cases):
        (best, cpu), worst = min(timings[k]), max(wall for wall, _ in timings[k])
        rows.append([world, noise, seconds, best, seconds / best, seconds / worst, f"{cpu / seconds:.3f}", steps / best, summaries[k]])
        bench.record("world", {"world": world, "noise": noise, "simulated_s": seconds, "wall_s": best, "real_time_factor": seconds / best,
                               "slowest_real_time_factor": seconds / worst, "cpu_s_per_simulated_s": cpu / seconds, "runs": runs, "steps_per_s": steps / best})
    for noise in noises:
        fields_only = bench.rate(dfc.compile(network, dtype="float32", noise=noise), 500)
        rows.append(["(fields alone)", noise, "", "", fields_only * arch.dt_ms / 1000.0, "", "", fields_only, ""])
    table(f"closed loop: curiosity float32 + world as experiments/persistence.yaml runs it, best of {runs} runs (target: >= 25x real time with the Panda and the {NOISE_DEFAULT} noise)",
          ["world", "noise", "simulated s", "wall s", "x real time", "slowest run", "CPU s / simulated s", "steps/s", "counters"], rows)


def section_grid(bench: Bench) -> None:
    from grid import section_grid as measured_grid  # benchmarks/grid.py

    measured_grid(bench, table)


def section_live(bench: Bench) -> None:
    """``dfc live`` on the curiosity architecture at its default refresh: the run's rate without and with a page in
    a real Chromium, against ``dfc run`` headless, and the page's frames per second (benchmarks/bench_live.py)."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import bench_live

    rounds, seconds = (1, 3.0) if bench.quick else (3, 8.0)
    result = bench_live.main(["--rounds", str(rounds), "--seconds", str(seconds)])
    bench.record("live", {k: v for k, v in result.items() if k not in ("samples", "thread")})


def main(argv: Optional[list[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--only", nargs="*", choices=SECTIONS, help="run only these sections")
    parser.add_argument("--quick", action="store_true", help="short runs (a smoke test, not a measurement)")
    parser.add_argument("--repeats", type=int, default=5, help="timed runs per figure (the best counts)")
    parser.add_argument("--json", type=Path, help="also write the numbers here")
    args = parser.parse_args(argv)
    bench = Bench(args.quick, args.repeats)
    print(f"dfc {dfc.__version__} benchmark, numpy {np.__version__}, {os.cpu_count()} CPUs" + (" (quick: not a measurement)" if args.quick else ""))
    for name in args.only or SECTIONS:
        globals()[f"section_{name}"](bench)
    if args.json:
        args.json.write_text(json.dumps(bench.results, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
