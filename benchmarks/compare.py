"""Two commits of dfc side by side: steps/s of the compiled step on the same architecture files, alternating.

    python benchmarks/compare.py OLD NEW [--rounds 3] [--repeats 5]

Each commit is checked out in a detached git worktree (removed afterwards) that uses this checkout's virtual
environment; every measurement runs in a fresh process of that worktree, alternating OLD and NEW for ``--rounds``
rounds, on the example architectures, the curiosity architecture and benchmarks/architectures/scene_like.yaml as
OLD has them (so both compile the same files). Steps/s of CPU time (``time.process_time``), best of ``--repeats``
runs; ``pool`` noise, so that a change of the noise generator does not enter; float64 and float32, the C step (the
NumPy-only step too for the two large ones). A refactor that should not change speed is held to it by this
(docs/compiler.md quotes a run).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

MEASURE = r'''
import json, os, sys, time
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
import dfc
src, repeats, only = sys.argv[1], int(sys.argv[2]), sys.argv[3]
cases = sorted(f"{src}/examples/{f}" for f in os.listdir(f"{src}/examples") if f.endswith(".yaml"))
cases += [f"{src}/architectures/curiosity/curiosity.yaml", f"{src}/benchmarks/architectures/scene_like.yaml"]
cases = [c for c in cases if only in os.path.basename(c)]
out = {}
for path in cases:
    net = dfc.network(path)
    big = "curiosity" in path or "scene" in path
    for dtype in ("float64", "float32"):
        for native in ((True, False) if big else (True,)):
            c = dfc.compile(net, dtype=dtype, noise="pool", native=native)
            if hasattr(c, "wait_native"):
                c.wait_native()
            steps = 300 if big else 2000
            c.run(20)
            best = min((lambda t: (c.run(steps), time.process_time() - t)[1])(time.process_time()) for _ in range(repeats))
            out[f"{os.path.basename(path)[:-5]} {dtype} {'C' if c.native else 'NumPy'}"] = steps / best
print(json.dumps(out))
'''


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old")
    parser.add_argument("new")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--only", default="", help="only the architecture files whose name contains this")
    args = parser.parse_args(argv)
    python = sys.executable  # this interpreter (the checkout's virtual environment) runs both
    with tempfile.TemporaryDirectory(prefix="dfc-compare-") as tmp:
        trees = {}
        for label in ("old", "new"):
            tree = Path(tmp) / label
            subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree), getattr(args, label)], check=True, capture_output=True)
            trees[label] = tree
        try:
            results: dict[str, list[dict[str, float]]] = {"old": [], "new": []}
            for _ in range(args.rounds):
                for label, tree in trees.items():
                    env = {**os.environ, "PYTHONPATH": str(tree)}
                    run = subprocess.run([str(python), "-c", MEASURE, str(trees["old"]), str(args.repeats), args.only], env=env, check=True, capture_output=True, text=True, cwd=tree)
                    results[label].append(json.loads(run.stdout.strip().splitlines()[-1]))
        finally:
            for tree in trees.values():
                subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tree)], capture_output=True)
    print(f"{'case':40s} {args.old[:10]:>10s} {args.new[:10]:>10s}      ×")
    for key in results["old"][0]:
        old, new = (max(r[key] for r in results[label]) for label in ("old", "new"))
        print(f"{key:40s} {old:10.0f} {new:10.0f} {new / old:6.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
