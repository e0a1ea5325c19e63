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


def test_the_grid_estimate_sums_every_specs_runs_times_its_measured_run(tmp_path):
    """benchmarks/grid.py: a spec's CPU h = its runs x its measured run's CPU s (scaled when only a part of the run
    was measured); and one measured run, the exploitation spec's first 2 s, really runs as dfc sweep runs it."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("bench_grid", ROOT / "benchmarks" / "grid.py")
    grid = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(grid)
    assert [p.stem for p in grid.specs()] == ["exploitation", "habituation", "incremental", "persistence", "persistence_ball", "persistence_cylinder"]
    measured = [{"spec": "a", "runs": 20, "run_s": 600.0, "spec_duration_s": 600.0, "cpu_s": 30.0},
                {"spec": "b", "runs": 3, "run_s": 60.0, "spec_duration_s": 1800.0, "cpu_s": 3.0}]
    got = grid.estimate(measured, cores=2)
    assert [r["cpu_h"] for r in got["rows"]] == [20 * 30.0 / 3600, 3 * 90.0 / 3600]
    assert abs(got["cpu_h"] - (600 + 270) / 3600) < 1e-12 and got["hours_on_the_cores"] == got["cpu_h"] / 2 and got["runs"] == 23
    one = grid.measure(ROOT / "experiments" / "exploitation.yaml", seconds=2.0)
    assert one["run"] == "p000-seed1" and one["runs"] == 20 and one["run_s"] == 2.0 and one["noise"] == "pool"
    assert one["cpu_s"] > 0 and one["wall_s"] > 0


def test_every_section_named_on_the_command_line_has_its_function():
    import importlib.util

    sys.path.insert(0, str(ROOT / "benchmarks"))
    spec = importlib.util.spec_from_file_location("bench_run_sections", ROOT / "benchmarks" / "run.py")
    run = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(run)
    assert [s for s in run.SECTIONS if not callable(getattr(run, f"section_{s}", None))] == []
