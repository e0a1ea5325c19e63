"""The peer in the same run: cosivina_python (numba and plain) against dfc on COSIVINA's own presets.

cosivina_python lives beside the repository (``<repo>/../shared/peers/cosivina_python``, see its readme.md);
it is never a dependency of dfc. Each of its two modes runs in a worker subprocess of its own (``python
benchmarks/peer.py --worker numba|nonumba`` with the peer's folder on PYTHONPATH), which holds one
``Simulator`` per preset and variant and answers ``load`` and ``run`` requests on stdin/stdout. The parent
imports the same JSON with ``dfc import-cosivina`` (``import_file`` + ``write_checked``) and alternates the
timed runs: dfc float32, the peer with numba, dfc float64, the plain peer, and again, so that a machine
whose speed drifts slows every column alike; each figure is the best of the repeats. Both sides time their
own CPU time (``time.process_time``; every BLAS and numba pool is one thread), which other processes on a
shared machine disturb far less than wall time. numba compiles on a
simulator's first steps: that warm-up is timed on its own and reported beside the rates.

Variants of each preset: noise as in the file, and noise off (every NormalNoise amplitude 0; dfc's importer
then drops the noise). The scene representation's stimuli are switched on as COSIVINA's own
exampleSceneRepresentation.py does (six inputs of amplitude 6), in both variants.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Callable, Optional

ROOT = Path(__file__).resolve().parent.parent
PEER = ROOT.parent / "shared" / "peers" / "cosivina_python"
PRESETS = ("presetSceneRepresentation.json", "presetCouplingFFT.json", "presetThreeLayerField_changeDetection.json")
SCENE_STIMULI = ("i1 for vis_f1", "i1 for vis_f2", "i2 for vis_f1", "i2 for vis_f2", "i3 for vis_f1", "i3 for vis_f2")
MODES = ("numba", "nonumba")


def variants(preset: Path, out: Path) -> dict[str, Path]:
    """The preset's JSON as run here: {"noise as in the file": path, "noise off": path}."""
    data = json.loads(preset.read_text())
    elements = data["simulator"]["elements"]
    if preset.name == "presetSceneRepresentation.json":
        for e in elements:
            if e["label"] in SCENE_STIMULI:
                e["param"]["amplitude"] = 6
    files = {}
    for name in ("noise as in the file", "noise off"):
        if name == "noise off":
            for e in elements:
                if e["class"] == "NormalNoise":
                    e["param"]["amplitude"] = 0
        path = out / f"{preset.stem}{'_quiet' if name == 'noise off' else ''}.json"
        path.write_text(json.dumps(data))
        files[name] = path
    return files


class PeerWorker:
    """One cosivina_python mode in a subprocess: ``load(key, file)`` -> warm-up s, ``run(key, steps)`` -> s."""

    def __init__(self, mode: str):
        env = dict(os.environ, PYTHONPATH=str(PEER), OPENBLAS_NUM_THREADS="1", NUMBA_NUM_THREADS="1", OMP_NUM_THREADS="1")
        self.mode = mode
        self.proc = subprocess.Popen([sys.executable, str(Path(__file__).resolve()), "--worker", mode], cwd=str(PEER), env=env,
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, bufsize=1)
        self.error = ""
        reply = self._ask(None)
        if reply.get("error"):
            self.error = reply["error"]

    def _ask(self, request: Optional[dict]) -> dict:
        assert self.proc.stdin and self.proc.stdout
        if request is not None:
            self.proc.stdin.write(json.dumps(request) + "\n")
            self.proc.stdin.flush()
        line = self.proc.stdout.readline()
        if not line:
            return {"error": f"cosivina_python ({self.mode}) worker ended (exit code {self.proc.poll()})"}
        return json.loads(line)

    def load(self, key: str, file: Path, warmup_steps: int) -> float:
        reply = self._ask({"op": "load", "key": key, "file": str(file), "steps": warmup_steps})
        if "error" in reply:
            raise RuntimeError(reply["error"])
        return float(reply["seconds"])

    def run(self, key: str, steps: int) -> float:
        reply = self._ask({"op": "run", "key": key, "steps": steps})
        if "error" in reply:
            raise RuntimeError(reply["error"])
        return float(reply["seconds"])

    def close(self) -> None:
        if self.proc.poll() is None:
            assert self.proc.stdin
            self.proc.stdin.close()
            self.proc.wait(timeout=60)


def worker(mode: str) -> int:
    """The subprocess: cosivina_python in ``mode`` (numba or nonumba), driven by JSON lines on stdin."""
    try:
        if mode == "numba":
            import numba  # noqa: F401 - cosivina falls back to plain Python silently without it

            from cosivina.numba import Simulator, options  # type: ignore[import-not-found]

            if not options.useNumba:
                raise ImportError("cosivina.numba did not enable numba")
        else:
            from cosivina.nonumba import Simulator  # type: ignore[import-not-found]
    except ImportError as exc:
        print(json.dumps({"error": f"{exc} (install the benchmark extra: pip install -e '.[bench]')"}), flush=True)
        return 0
    print(json.dumps({"ready": mode}), flush=True)
    sims: dict[str, Any] = {}

    def steps(sim: Any, n: int) -> float:
        start = time.process_time()
        sim.run(sim.t + (n - 0.5) * sim.deltaT)  # run() steps while t < tMax: exactly n steps
        return time.process_time() - start

    for line in sys.stdin:
        request = json.loads(line)
        try:
            if request["op"] == "load":
                sim = Simulator(file=request["file"])
                sim.init()
                sims[request["key"]] = sim
                seconds = steps(sim, request["steps"])  # numba compiles here: the warm-up
            else:
                seconds = steps(sims[request["key"]], request["steps"])
            print(json.dumps({"seconds": seconds}), flush=True)
        except Exception as exc:  # noqa: BLE001 - reported to the parent as a row's error
            import traceback

            print(json.dumps({"error": f"{type(exc).__name__}: {exc} ({traceback.format_exc(limit=-3)!r})"}), flush=True)
    return 0


def _short(error: str) -> str:
    """An error of the worker: its message and the innermost place it names (the traceback's last File)."""
    head, _, trace = error.partition(" (")
    places = [line.strip() for line in trace.replace("\\n", "\n").split("\n") if line.strip().startswith("File ")]
    return f"{head.strip()} in {places[-1]}" if places else head.strip()


def _dfc_rate(compiled: Any, steps: int) -> float:
    start = time.process_time()
    compiled.run(steps)
    return steps / max(time.process_time() - start, 1e-9)


def measure(quick: bool, repeats: int, tmp: Path, record: Callable[[dict], None]) -> tuple[list, list, list[str]]:
    """(rows of the rate table, rows of the warm-up table, notes): every preset and variant, alternating."""
    import dfc
    from dfc.io.cosivina import import_file, write_checked

    notes: list[str] = []
    workers: dict[str, PeerWorker] = {}
    for mode in MODES:
        w = PeerWorker(mode)
        if w.error:
            notes.append(f"cosivina_python {mode}: {w.error}")
            w.close()
        else:
            workers[mode] = w
    rows, warm = [], []
    seconds_per_run = 0.15 if quick else 1.0
    try:
        for preset in PRESETS:
            for variant, path in variants(PEER / preset, tmp).items():
                key = f"{preset}:{variant}"
                yaml_path = tmp / f"{path.stem}.yaml"
                write_checked(import_file(path).yaml, yaml_path)
                network = dfc.network(str(yaml_path))
                compiled = {}
                for dtype in ("float32", "float64"):
                    compiled[dtype] = dfc.compile(network, dtype=dtype)
                    compiled[dtype].wait_native()  # the kernels, not the NumPy step of the tiered start
                    compiled[dtype].run(20)
                warm_s, running = {}, {}
                for m, w in workers.items():
                    try:
                        warm_s[m] = w.load(key, path, 20)
                        running[m] = w
                    except RuntimeError as exc:  # the peer fails on this preset: its columns stay empty
                        notes.append(f"cosivina_python {m} fails on {preset} ({variant}): {_short(str(exc))}")
                warm.append([preset.removesuffix(".json"), variant] + [warm_s.get(m, "") for m in MODES])
                # steps per timed run: about seconds_per_run of each
                n_dfc = {d: max(20, int(seconds_per_run * _dfc_rate(c, 20))) for d, c in compiled.items()}
                n_peer = {m: max(5, int(seconds_per_run * 10 / max(w.run(key, 10), 1e-6))) for m, w in running.items()}
                best: dict[str, float] = {}
                for _ in range(1 if quick else repeats):
                    for name, timed in (("float32", lambda: _dfc_rate(compiled["float32"], n_dfc["float32"])),
                                        ("numba", lambda: n_peer["numba"] / running["numba"].run(key, n_peer["numba"]) if "numba" in running else 0.0),
                                        ("float64", lambda: _dfc_rate(compiled["float64"], n_dfc["float64"])),
                                        ("nonumba", lambda: n_peer["nonumba"] / running["nonumba"].run(key, n_peer["nonumba"]) if "nonumba" in running else 0.0)):
                        best[name] = max(best.get(name, 0.0), timed())
                numba = best["numba"] or float("nan")
                ratios = [best[d] / numba if best["numba"] else "-" for d in ("float32", "float64")]
                rows.append([preset.removesuffix(".json"), variant, best["float32"], best["float64"], best["numba"] or "-", best["nonumba"] or "-"] + ratios)
                record({"preset": preset, "variant": variant, "noise": compiled["float32"].noise_method, "dfc_float32_steps_per_s": best["float32"],
                        "dfc_float64_steps_per_s": best["float64"], "cosivina_numba_steps_per_s": best["numba"], "cosivina_plain_steps_per_s": best["nonumba"],
                        "numba_warmup_s": warm_s.get("numba"), "float32_vs_numba": best["float32"] / numba, "float64_vs_numba": best["float64"] / numba})
    finally:
        for w in workers.values():
            w.close()
    return rows, warm, notes


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--worker":
        raise SystemExit(worker(sys.argv[2]))
    raise SystemExit("usage: peer.py --worker numba|nonumba (started by benchmarks/run.py --only peer)")
