"""The benchmark script runs and prints its tables (a smoke test: it measures nothing)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from dfc.compiler.cbuild import compiler

ROOT = Path(__file__).resolve().parents[2]


def test_benchmark_prints_every_example_and_the_field_table(tmp_path):
    out = tmp_path / "bench.json"
    proc = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "run.py"), "--quick", "--only", "examples", "field", "--json", str(out)],
        capture_output=True, text=True, timeout=600, cwd=ROOT,
    )
    assert proc.returncode == 0, proc.stderr
    for example in sorted((ROOT / "examples").glob("*.yaml")):
        assert f"\n{example.stem} " in proc.stdout, example.stem
    auto = "taps" if compiler() else "banded"  # a native plan goes tap by tap; NumPy alone, by banded products
    assert "one 100 x 100 field" in proc.stdout and f"auto ({auto})" in proc.stdout
    results = json.loads(out.read_text())
    assert {row["name"] for row in results["examples"]} == {p.stem for p in (ROOT / "examples").glob("*.yaml")}
    assert all(row["compiled_steps_per_s"] > 0 and row["reference_steps_per_s"] > 0 for row in results["examples"])
    assert {row["method"] for row in results["field"]} >= {"taps", "banded", "matrix", "fft"}


def test_compare_runs_two_commits_side_by_side_and_removes_its_worktrees():
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True, text=True, check=True).stdout.strip()
    before = subprocess.run(["git", "-C", str(ROOT), "worktree", "list"], capture_output=True, text=True, check=True).stdout
    proc = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "compare.py"), head, head, "--rounds", "1", "--repeats", "1", "--only", "detection"],
                          capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    rows = [line.split() for line in proc.stdout.splitlines()[1:]]
    assert [r[:2] for r in rows] == [["detection", "float64"], ["detection", "float32"]]
    assert all(float(r[3]) > 0 and float(r[4]) > 0 for r in rows)  # steps/s of each commit
    assert subprocess.run(["git", "-C", str(ROOT), "worktree", "list"], capture_output=True, text=True, check=True).stdout == before


def test_the_grid_estimate_sums_every_specs_runs_times_its_duration(capsys):
    import importlib.util

    spec = importlib.util.spec_from_file_location("bench_run", ROOT / "benchmarks" / "run.py")
    run = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(run)
    bench = run.Bench(quick=True, repeats=1)
    run.grid_estimate(bench, 0.05, "pool", 60.0)
    (row,) = bench.results["grid"]
    # 20 x 600 s + 60 x 600 s + 3 x 1800 s + 60 x (2100 + 6000 + 2500) s: exploitation, habituation, incremental, persistence x 3
    assert row["simulated_s"] == 689_400.0 and abs(row["cpu_h"] - 689_400 * 0.05 / 3600) < 1e-9
    assert "the whole grid" in capsys.readouterr().out
