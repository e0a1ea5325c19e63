"""`dfc report` on small real sweeps (replay world): the files, the numbers against values computed here from the
run.h5 files, the N of every number, a partial sweep, the compaction round trip and the command line."""

from __future__ import annotations

import json
import re
from pathlib import Path

import h5py
import numpy as np
import pytest
from scipy import stats as sps
from typer.testing import CliRunner

from dfc.cli.main import app
from dfc.report import build_report, compact, load_sweep_data


def dfc(*args: object):
    result = CliRunner().invoke(app, [str(a) for a in args])
    assert result.exception is None or isinstance(result.exception, SystemExit), result.exception
    return result


def lp_from_h5(path: Path, row: int, col: int) -> tuple[np.ndarray, np.ndarray]:
    """Time (s) and the LP of the goal at (row, col), straight from the recording: max over +-2 cells."""
    with h5py.File(path, "r") as f:
        return f["time"][:] / 1000.0, f["probes/learning_progress.lp_mt"][:, row - 2 : row + 3, col - 2 : col + 3].max(axis=(1, 2))


def table_rows(md: str, first_cell: str) -> list[list[str]]:
    return [[c.strip() for c in line.strip("|").split("|")] for line in md.splitlines() if line.startswith(f"| {first_cell} ")]


@pytest.fixture(scope="module")
def report(sweeps, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("report")
    build_report([sweeps["progress"], sweeps["smoke"], sweeps["incremental"]], out)
    return out


def test_the_report_writes_markdown_html_and_figures(report):
    names = {p.name for p in report.iterdir()}
    assert {"report.md", "report.html", "habituation.png", "lp_baseline.png", "lp_error_inhibition.png", "incremental.png"} <= names
    html = (report / "report.html").read_text()
    assert html.count('src="data:image/png;base64,') == 4 and "<table>" in html  # self-contained
    md = (report / "report.md").read_text()
    for heading in ("## Habituation", "## Learning progress of the four goals", "## The incremental loop",
                    "## Where dfc agrees with the paper and where it does not"):
        assert heading in md


def test_learning_times_match_the_recordings(report, sweeps):
    """Per setting, goal 1 (row 75, colour 24 in the script): mean over the runs of the last time its LP > 0.01."""
    md = (report / "report.md").read_text()
    manifest = json.loads((sweeps["progress"] / "manifest.json").read_text())
    for title, preset in (("Baseline", "baseline"), ("Error inhibition", "error_inhibition")):
        times, all_goals = [], []
        for run_id, entry in manifest["runs"].items():
            if entry["values"]["preset"] == preset:
                last = []
                for goal_row in (75, 50, 25, 10):  # the script's four goals
                    t, lp = lp_from_h5(sweeps["progress"] / run_id / "run.h5", goal_row, 24)
                    last.append(t[np.flatnonzero(lp > 0.01)[-1]] if (lp > 0.01).any() else -1.0)
                times.append(last[0])
                all_goals.append(max(last))
        row = table_rows(md, title)[0]
        assert row[1:3] == ["cube", "2/2"]
        expected = f"{np.mean(times):.0f} ± {np.std(times, ddof=1):.0f} (n = 2"
        assert row[4].startswith(expected), (row[4], expected)
        assert row[-1] == "`persistence`"
        assert row[-2].startswith(f"{np.mean(all_goals):.0f} ± {np.std(all_goals, ddof=1):.0f} (n = 2"), (row[-2], all_goals)


def test_time_course_mann_whitney_matches_scipy_on_the_recordings(report, sweeps):
    """Reading B, baseline, goal 1 -> goal 2: the mean LP across runs at each second of [0, 120] s, scipy's test."""
    manifest = json.loads((sweeps["progress"] / "manifest.json").read_text())
    runs = [r for r, e in manifest["runs"].items() if e["values"]["preset"] == "baseline"]
    means = [np.mean([lp_from_h5(sweeps["progress"] / r / "run.h5", row, 24)[1] for r in runs], axis=0) for row in (75, 50)]
    p = sps.mannwhitneyu(means[0], means[1], alternative="two-sided").pvalue
    md = (report / "report.md").read_text()
    section = md.split("reading B (time course): ours (paper)")[1]
    cell = table_rows(section, "up → left")[0][1]
    assert cell.split(" (")[0] == (f"{p:.3g}" if p >= 1e-3 else f"{p:.2e}")
    assert "(N = 2/2)" in section.splitlines()[2]


def test_habituation_numbers_match_the_recordings(report, sweeps):
    counts = {}
    for run in ("p000-seed1", "p001-seed1"):
        with h5py.File(sweeps["smoke"] / run / "run.h5", "r") as f:
            counts[run] = sum(k == b"goal_discovered" for k in f["world/events"]["kind"])
    row = table_rows((report / "report.md").read_text(), "cube")[0]
    assert row[1] == f"{counts['p000-seed1']:.2f} (N = 1/1)" and row[2] == f"{counts['p001-seed1']:.2f} (N = 1/1)"
    assert row[3] == f"{counts['p001-seed1'] / counts['p000-seed1']:.2f}" and row[4] == "1.53"


def test_incremental_discovery_times_match_the_recordings(report, sweeps):
    with h5py.File(sweeps["incremental"] / "p000-seed1" / "run.h5", "r") as f:
        events = f["world/events"][:]
    found = [e["time_ms"] / 1000.0 for e in events if e["kind"] == b"goal_discovered"]
    rows = table_rows((report / "report.md").read_text(), "p000-seed1")
    shown = [float(t) for r in rows if r[1] in ("cube", "ball") for t in r[4].split(", ")]
    assert sorted(shown) == pytest.approx(sorted(found), abs=0.5) and len(found) == 2


def test_a_partial_sweep_gives_a_partial_report(sweeps, tmp_path):
    build_report([sweeps["partial"]], tmp_path)
    md = (tmp_path / "report.md").read_text()
    assert table_rows(md, "`persistence`")[0][1:] == ["progress", "raw", "4", "1", "1", "2"]
    assert "p001-seed1 failed: " in md and "must be greater than 0" in md
    assert [r[2] for r in table_rows(md, "Baseline")] == ["1/2", "1/2"]  # learning times, Kruskal-Wallis
    assert [r[2] for r in table_rows(md, "Error inhibition")] == ["0/2", "0/2"]
    assert "(N = 0/2)" in md  # error inhibition: nothing done, the layout is kept


def test_report_from_compact_results_equals_the_report_from_the_sweeps(sweeps, tmp_path):
    raw, packed = tmp_path / "raw", tmp_path / "packed"
    sources = [sweeps["progress"], sweeps["smoke"], sweeps["incremental"], sweeps["partial"]]
    results = [compact(s, tmp_path / "results" / s.name) for s in sources]
    assert all(r.layout == "raw" for r in results)
    build_report(sources, raw)
    build_report([tmp_path / "results" / s.name for s in sources], packed)
    assert (packed / "report.md").read_text() == (raw / "report.md").read_text().replace("| raw |", "| compact |")
    for png in raw.glob("*.png"):
        assert (packed / png.name).read_bytes() == png.read_bytes()
    files = list((tmp_path / "results").rglob("*"))
    assert not [p for p in files if p.name == "run.h5"] and sum(p.stat().st_size for p in files if p.is_file()) < 1_000_000
    with np.load(tmp_path / "results" / "progress" / "p000-seed1" / "series.npz") as series:
        assert series["lp"].dtype == np.float32 and series["lp"].shape == (120, 4) and list(series["goal_names"]) == ["goal 1", "goal 2", "goal 3", "goal 4"]
        assert np.diff(series["time_s"]).min() == 1.0
    failed = json.loads((tmp_path / "results" / "partial" / "p001-seed1" / "run.json").read_text())
    assert failed["status"] == "failed" and not (tmp_path / "results" / "partial" / "p001-seed1" / "series.npz").exists()
    again = load_sweep_data(tmp_path / "results" / "progress")
    assert again.layout == "compact" and again.count() == "4/4"


def test_the_command_line_reports_compacts_and_skips_what_is_not_a_sweep(sweeps, tmp_path):
    result = dfc("report", "--compact", sweeps["smoke"], "-o", tmp_path / "results", "-q")
    assert result.exit_code == 0 and (tmp_path / "results" / "smoke" / "compact.json").is_file()
    result = dfc("report", tmp_path / "results" / "smoke", tmp_path / "nothing", "-o", tmp_path / "report")
    assert result.exit_code == 0 and (tmp_path / "report" / "report.html").is_file()
    assert "nothing: warning: neither a sweep's output" in result.output and "(skipped)" in result.output
    assert re.search(r"read .*smoke: 2 runs", result.output)
    result = dfc("report", tmp_path / "results" / "smoke", "-o", tmp_path / "docs" / "results", "--markdown", tmp_path / "docs" / "results.md", "-q")
    assert result.exit_code == 0 and "](results/habituation.png)" in (tmp_path / "docs" / "results.md").read_text()
    assert (tmp_path / "docs" / "results" / "habituation.png").is_file() and not (tmp_path / "docs" / "results" / "report.md").exists()
    result = dfc("report", tmp_path / "nothing", "-o", tmp_path / "none")
    assert result.exit_code == 1 and "none of the directories given" in result.output and "Traceback" not in result.output


def test_compacting_again_drops_the_runs_the_new_manifest_does_not_have(sweeps, tmp_path):
    compact(sweeps["progress"], tmp_path / "persistence")
    assert (tmp_path / "persistence" / "p001-seed2" / "series.npz").is_file()
    compact(sweeps["partial"], tmp_path / "persistence")  # the same name, other runs
    assert sorted(p.name for p in (tmp_path / "persistence").iterdir() if p.is_dir()) == ["p000-seed1", "p001-seed1", "p002-seed1", "p003-seed1"]
    assert not (tmp_path / "persistence" / "p001-seed1" / "series.npz").exists()  # now a failed run


def test_a_sweep_of_no_paper_experiment_gets_its_metrics_with_n(sweeps, tmp_path):
    build_report([sweeps["other"]], tmp_path)
    md = (tmp_path / "report.md").read_text()
    maxima = []
    for run in ("p000-seed1", "p000-seed2", "p001-seed1", "p001-seed2"):
        with h5py.File(sweeps["other"] / run / "run.h5", "r") as f:
            maxima.append(float(f["probes/u"][:].max()))
    assert "## Other sweeps" in md and "No comparison possible yet" in md
    assert table_rows(md, "`u_max`")[0][1:] == [f"{np.mean(maxima):.2f} ± {np.std(maxima, ddof=1):.2f}", "4 of 4 done (4 in the spec)"]


def test_each_sweep_has_its_own_habituation_table_and_a_directory_given_twice_counts_once(sweeps, tmp_path):
    build_report([sweeps["smoke"], Path(str(sweeps["smoke"]) + "/"), sweeps["progress"]], tmp_path)
    md = (tmp_path / "report.md").read_text()
    assert len(table_rows(md, "`smoke`")) == 1 and md.count("Sweep `smoke`") == 1 and (tmp_path / "habituation.png").is_file()


def test_a_markdown_file_among_the_inputs_becomes_the_reports_notes(sweeps, tmp_path):
    notes = tmp_path / "notes.md"
    notes.write_text("## Reasons, where known\n\nThe boost creeps up.\nIt stays above the tonic level.\n\n- one reason\n- another `code` reason\n")
    build_report([sweeps["partial"], notes], tmp_path / "out")
    md = (tmp_path / "out" / "report.md").read_text()
    assert md.index("## Reasons, where known") > md.index("Where dfc agrees with the paper")
    assert "The boost creeps up. It stays above the tonic level." in md and "* another `code` reason" in md
    assert "The boost creeps up." in (tmp_path / "out" / "report.html").read_text()
    assert "notes.md" not in md  # read as notes, not warned about as a directory that is no sweep
