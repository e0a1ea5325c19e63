"""Sweep specs: grid expansion, run ids, resolved files, and located errors for bad specs."""

from __future__ import annotations

from pathlib import Path

import pytest

from dfc.lang.diagnostics import DiagnosticError
from dfc.sweep import load_sweep, settings_of, task_for

from sweep_helpers import CURIOSITY, HABITUATION, write


def errors(spec: Path) -> list[str]:
    with pytest.raises(DiagnosticError) as info:
        load_sweep(spec)
    return [d.format() for d in info.value.diagnostics.sorted()]


def test_the_grid_is_a_cartesian_product_with_deterministic_run_ids(tmp_path):
    spec = write(tmp_path / "g.yaml", f"""
        architecture: {HABITUATION}
        grid:
          trace.tau_build: [1 s, 2 s, 4 s]
          u.resting_level: [-5, -4]
        seeds: {{from: 7, count: 2}}
        duration: 1 s
    """)
    runs = load_sweep(spec).runs()
    assert [r.id for r in runs[:3]] == ["p000-seed7", "p000-seed8", "p001-seed7"]
    assert len(runs) == 3 * 2 * 2 and len({r.id for r in runs}) == 12
    assert runs[-1].id == "p005-seed8" and dict(runs[-1].values) == {"trace.tau_build": "4 s", "u.resting_level": -4}
    assert dict(runs[2].values) == {"trace.tau_build": "1 s", "u.resting_level": -4}  # the first axis varies slowest
    assert [r.id for r in load_sweep(spec).runs()] == [r.id for r in runs]  # the same spec, the same ids


def test_without_a_grid_there_is_one_point_per_seed(tmp_path):
    spec = write(tmp_path / "one.yaml", f"architecture: {HABITUATION}\nduration: 1 s\nseeds: [3, 1]\n")
    sweep = load_sweep(spec)
    assert [r.id for r in sweep.runs()] == ["p000-seed3", "p000-seed1"]
    assert sweep.name == "one" and sweep.metrics == {}


def test_a_run_becomes_the_job_of_dfc_run(tmp_path):
    """Overrides, presets by name, world options and files relative to the spec reach the job."""
    (tmp_path / "script.yaml").write_text("objects: [{colour: 24}]\n")
    spec = write(tmp_path / "w.yaml", f"""
        architecture: {CURIOSITY}
        presets: [baseline]
        parameters: {{learning_progress.lp_tau_build: 2000 ms}}
        grid:
          preset: [fast_habituation, [slow_habituation, incremental]]
          habituation.tau_decay: [20 s]
          world.trials_per_sample: [3, 5]
        duration: 3 s
        world: replay
        options: {{script: script.yaml}}
    """)
    sweep = load_sweep(spec)
    runs = sweep.runs()
    assert len(runs) == 4 and sweep.metrics and "goals_discovered" in sweep.metrics  # world sweeps get world metrics
    task = task_for(sweep, runs[3], tmp_path / "out")
    presets = [Path(p).name for p in task.job.presets]
    assert presets == ["baseline.yaml", "slow_habituation.yaml", "incremental.yaml"]
    assert task.job.overrides == ['learning_progress.lp_tau_build="2000 ms"', 'habituation.tau_decay="20 s"']
    assert task.job.world_options == {"script": str((tmp_path / "script.yaml").resolve()), "trials_per_sample": 5}
    assert task.job.seed == 1 and task.job.duration == "3 s" and task.job.record == (tmp_path / "out" / "p003-seed1" / "run.h5").resolve()
    assert settings_of(sweep, runs[3])["values"] == {"preset": ["slow_habituation", "incremental"], "habituation.tau_decay": "20 s", "world.trials_per_sample": 5}
    assert settings_of(sweep, runs[3]) != settings_of(sweep, runs[2])


def test_an_unknown_key_is_reported_at_its_line_with_a_suggestion(tmp_path):
    spec = write(tmp_path / "typo.yaml", f"""
        architecture: {HABITUATION}
        duration: 1 s
        seed: [1, 2]
    """)
    (message,) = errors(spec)
    assert message.startswith(f"{spec}:3:1: error: unknown key `seed`") and "did you mean `seeds`?" in message


def test_bad_values_are_reported_at_their_lines(tmp_path):
    spec = write(tmp_path / "bad.yaml", f"""
        architecture: {HABITUATION}
        duration: 2
        seeds: 3
        dtype: float16
        every: 0
        metrics:
          peak: {{probe: u}}
          found: {{event: goal_discoverd}}
        world: replay
    """)
    text = "\n".join(errors(spec))
    assert f"{spec}:2:11: error: `duration`: the duration 2 has no unit; write it with one, e.g. `2 ms` or `2 s`" in text
    assert f"{spec}:3:8: error: `seeds`: must be a list of integers, e.g. [1, 2, 3], or a range such as {{from: 1, count: 10}}" in text
    assert f"{spec}:4:8: error: `dtype` cannot be 'float16'" in text and "did you mean `float64`?" in text
    assert f"{spec}:5:8: error: `every`:" in text
    assert f"{spec}:7:9: error: `peak`: a probe metric has one of `stat: final|mean|max|min`" in text
    assert f"{spec}:8:10: error: `found`: `goal_discoverd` is not a world event kind (did you mean `goal_discovered`?)" in text


def test_a_missing_architecture_is_reported_at_its_line(tmp_path):
    spec = write(tmp_path / "missing.yaml", """
        name: missing
        architecture: ../nowhere/arch.yaml
        duration: 1 s
    """)
    (message,) = errors(spec)
    assert message.startswith(f"{spec}:2:15: error: the architecture {tmp_path.parent / 'nowhere' / 'arch.yaml'} does not exist")
    assert "paths in a sweep spec are relative to the spec file" in message


def test_grid_problems_name_the_axis_and_the_fix(tmp_path):
    spec = write(tmp_path / "grid.yaml", f"""
        architecture: {CURIOSITY}
        grid:
          presets: [baseline]
          preset: [baseline, fast_habituaton]
          world.objects: [cube]
          trace.tau_build: [1 s, 1 s]
        duration: 1 s
        objects: cube
    """)
    text = "\n".join(errors(spec))
    assert f"{spec}:3:3: error: `presets` is not a grid axis" in text and "did you mean `preset`" in text
    assert f"{spec}:4:22: error: the architecture has no preset `fast_habituaton`" in text and "did you mean `fast_habituation`?" in text
    assert f"{spec}:5:3: error: grid axis `world.objects` needs `world`" in text
    assert f"{spec}:6:20: error: grid axis `trace.tau_build` lists a value twice" in text
    assert f"{spec}:8:1: error: `objects` needs `world`" in text


def test_a_yaml_syntax_error_is_located(tmp_path):
    spec = write(tmp_path / "syntax.yaml", f"architecture: {HABITUATION}\ngrid: [1, 2\nduration: 1 s\n")
    (message,) = errors(spec)
    assert message.startswith(f"{spec}:3:") and "YAML syntax error" in message


def test_the_experiment_specs_are_valid_and_name_existing_probes():
    from dfc.graph.network import build_network
    from dfc.lang.loader import load
    from sweep_helpers import ROOT

    expected = {"smoke": 2, "habituation": 60, "persistence": 60, "persistence_cylinder": 60, "persistence_ball": 60, "incremental": 3, "exploitation": 20}
    sweeps = {path.stem: load_sweep(path) for path in sorted((ROOT / "experiments").glob("*.yaml"))}
    assert {name: len(s.runs()) for name, s in sweeps.items()} == expected
    nodes = build_network(load(CURIOSITY)).nodes
    for name, sweep in sweeps.items():
        probes = (sweep.spec.probes or []) + [m.probe for m in sweep.metrics.values() if m.probe]
        assert all(p.partition(":")[0] in nodes for p in probes), name
        assert sweep.architecture == CURIOSITY.resolve() and (sweep.spec.world in ("panda", "replay")), name


def test_the_learning_progress_specs_follow_the_papers_protocol():
    """Twenty runs per preset, the same four fixed goals, per-run model weights, LP every 1 s, the paper's intervals."""
    from sweep_helpers import ROOT

    durations = {"persistence": 2100_000, "persistence_cylinder": 2500_000, "persistence_ball": 6000_000}
    for name, duration_ms in durations.items():
        sweep = load_sweep(ROOT / "experiments" / f"{name}.yaml")
        spec = sweep.spec
        assert spec.grid == {"preset": ["baseline", "error_inhibition", "persistence"]} and spec.seeds == list(range(1, 21)), name
        assert spec.options["fixed_goals"] == ["up", "left", "right", "down"], name
        assert spec.options["learning"] == {"models": {"init_per_run": True}}, name
        assert "learning_progress.lp_mt" in spec.probes and spec.every == 50, name  # dt 20 ms: every 1 s
        assert spec.duration == duration_ms and spec.dtype == "float32", name
