"""``dfc plot``: the right panel per probe dimensionality, labelled axes, world events marked."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from matplotlib import image as mpimg
from typer.testing import CliRunner

from dfc.cli.main import app
from dfc.viz.plots import events_timeline, plot_learning, plot_probes, quantity
from dfc.viz.run import RecordingError, Run
from viz_helpers import dfc_cli

runner = CliRunner()


def test_auto_picks_timecourse_heatmap_and_snapshots(recording: Path):
    run = Run.open(recording)
    plot = plot_probes(run)
    assert plot.kinds == {"intention": "timecourse", "cos": "timecourse", "perception": "heatmap", "memory": "heatmap", "space": "snapshot", "weights:weights": "snapshot"}

    (course,) = plot.panels["intention"]
    assert course.get_xlabel() == "time (s)" and course.get_ylabel() == "f(u), output", "a field's default probe is its sigmoid output"
    (line,) = course.get_lines()
    np.testing.assert_allclose(line.get_ydata(), run.values("intention"))
    np.testing.assert_allclose(line.get_xdata(), run.time_ms / 1000)

    (heat,) = plot.panels["perception"]
    assert heat.get_xlabel() == "time (s)" and heat.get_ylabel() == "cell"
    (picture,) = heat.get_images()
    assert picture.get_array().shape == (60, run.steps)
    np.testing.assert_allclose(picture.get_array(), run.values("perception").T)
    assert picture.colorbar.ax.get_ylabel() == "f(u), output"
    left, right, _, top = picture.get_extent()
    assert left < 0.02 and right == pytest.approx(1.5, abs=0.01) and top == 59.5

    frames = plot.panels["space"]
    assert len(frames) == 5
    assert all(ax.get_xlabel() == "cell (dim 0)" for ax in frames) and frames[0].get_ylabel() == "cell (dim 1)"
    assert [im.get_array().shape for ax in frames for im in ax.get_images()] == [(40, 60)] * 5
    np.testing.assert_allclose(frames[-1].get_images()[0].get_array(), run.values("space")[-1].T)
    assert frames[-1].get_title() == "t = 1.5 s"
    assert frames[-1].get_images()[0].colorbar.ax.get_ylabel() == "f(u), output"
    colour_bars = {name: axes[-1].get_images()[0].colorbar.ax.get_ylabel() for name, axes in plot.panels.items() if axes[-1].get_images()}
    assert colour_bars == {"perception": "f(u), output", "memory": "memory trace", "space": "f(u), output", "weights:weights": "weight"}


def test_snapshots_at_the_asked_times(recording: Path):
    run = Run.open(recording)
    plot = plot_probes(run, ["space", "perception"], kind="snapshot", at_ms=[500.0, 1000.0])
    assert [ax.get_title() for ax in plot.panels["space"]] == ["t = 0.5 s", "t = 1 s"]
    (profile,) = plot.panels["perception"]
    assert profile.get_xlabel() == "cell" and len(profile.get_lines()) == 2
    np.testing.assert_allclose(profile.get_lines()[1].get_ydata(), run.values("perception")[run.nearest_step(1000.0)])


def test_a_timecourse_of_a_field_is_its_maximum(recording: Path):
    run = Run.open(recording)
    (ax,) = plot_probes(run, ["memory"], kind="timecourse").panels["memory"]
    assert ax.get_ylabel() == "max over cells:\nmemory trace"
    np.testing.assert_allclose(ax.get_lines()[0].get_ydata(), run.values("memory").max(axis=1))


@pytest.mark.parametrize("probe, kind, message", [("intention", "heatmap", "use timecourse"), ("intention", "snapshot", "is 0-D"), ("space", "heatmap", "snapshot or timecourse"), ("nope", "auto", "no probe `nope`"), ("intention", "bars", "unknown plot kind")])
def test_impossible_requests_say_why(recording: Path, probe: str, kind: str, message: str):
    with pytest.raises(RecordingError, match=message):
        plot_probes(Run.open(recording), [probe], kind=kind)


def test_world_events_are_marked_by_kind(world_recording: Path):
    run = Run.open(world_recording)
    plot = plot_probes(run, ["choice", "left.field"])
    (course,) = plot.panels["choice"]
    marks = {c.get_gid(): c for c in course.collections}
    assert set(marks) == {"events-object_introduced", "events-action_start", "events-action_end", "events-goal_discovered", "events-error"}
    assert len(marks["events-error"].get_segments()) == 3
    assert [seg[0][0] for seg in marks["events-goal_discovered"].get_segments()] == [0.72, 1.5]
    legend = [t.get_text() for t in course.get_legend().get_texts()]
    assert {"goal discovered", "error", "action start"} <= set(legend)
    (heat,) = plot.panels["left.field"]
    ticks = {line.get_gid(): line for line in heat.get_lines()}
    assert list(ticks["events-goal_discovered"].get_xdata()) == [0.72, 1.5]


def test_no_marks_without_events(recording: Path):
    (course,) = plot_probes(Run.open(recording), ["intention"]).panels["intention"]
    assert not course.collections and course.get_legend() is None


def test_a_batch_has_one_line_per_instance_or_the_chosen_one(batch_recording: Path):
    run = Run.open(batch_recording)
    assert run.batch == 3 and run.probes["perception"] == (60,)
    (ax,) = plot_probes(run, ["intention"]).panels["intention"]
    assert len(ax.get_lines()) == 3
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [f"instance {b} (seed {s})" for b, s in enumerate(run.seeds)]
    (one,) = plot_probes(run, ["intention", "perception"], instance=2).panels["intention"]
    (line,) = one.get_lines()
    np.testing.assert_allclose(line.get_ydata(), run.values("intention")[:, 2])
    (heat,) = plot_probes(run, ["perception"], instance=1).panels["perception"]
    np.testing.assert_allclose(heat.get_images()[0].get_array(), run.values("perception")[:, 1].T)
    assert "instance 1 of 3" in heat.get_title(loc="left")
    with pytest.raises(RecordingError, match="out of range"):
        plot_probes(run, ["intention"], instance=3)


def test_learning_draws_the_error_of_every_goal(world_recording: Path, recording: Path):
    (ax,) = plot_learning(Run.open(world_recording)).panels["learning"]
    lines = {line.get_label(): line for line in ax.get_lines()}
    assert set(lines) == {"cube, goal at field position 40 (angle 17°)", "cube, goal at field position 75 (angle -57°)"}
    assert list(lines["cube, goal at field position 40 (angle 17°)"].get_ydata()) == [0.9, 0.5]
    assert ax.get_ylabel() == "error" and ax.get_xlabel() == "time (s)"
    with pytest.raises(RecordingError, match="no `error` world events"):
        plot_learning(Run.open(recording))


def test_events_timeline_has_a_row_per_kind(world_recording: Path, recording: Path):
    (ax,) = events_timeline(Run.open(world_recording)).panels["events"]
    assert [t.get_text() for t in ax.get_yticklabels()] == ["action start", "action end", "goal discovered", "error", "object introduced"]
    assert events_timeline(Run.open(recording)) is None


# ----------------------------------------------------------------------------------------------
def test_plot_command_writes_a_non_blank_png(tmp_path: Path, recording: Path):
    out = tmp_path / "fig.png"
    result = runner.invoke(app, ["plot", str(recording), "--probe", "intention", "--probe", "perception", "--probe", "space", "--at", "0.5s", "--at", "1 s", "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert out.read_bytes().startswith(b"\x89PNG")
    pixels = mpimg.imread(out)
    assert pixels.shape[0] > 500 and pixels.shape[1] > 800
    assert pixels[..., :3].std() > 0.05


@pytest.mark.parametrize("args, message", [(["--probe", "nope"], "no probe `nope`"), (["--at", "soon"], "--at"), (["-o", "fig.gif"], "must end in .png"), (["--kind", "heatmap", "--probe", "space"], "a heatmap shows a 1-D probe"), (["--probe", "space", "--at", "9s"], "--at 9 s is outside the recording (0 to 1.5 s)")])
def test_plot_command_errors(tmp_path: Path, recording: Path, args: list[str], message: str):
    result = runner.invoke(app, ["plot", str(recording), "-o", str(tmp_path / "fig.png"), *args] if "-o" not in args else ["plot", str(recording), *args])
    assert result.exit_code == 1
    assert message in result.stderr and "Traceback" not in result.output


def test_plot_command_rejects_what_is_not_a_recording(tmp_path: Path):
    bogus = tmp_path / "bogus.h5"
    bogus.write_text("not hdf5")
    result = runner.invoke(app, ["plot", str(bogus), "-o", str(tmp_path / "x.png")])
    assert result.exit_code == 1 and "not an HDF5 recording" in result.stderr


def test_learning_shows_explore_and_exploit_when_recorded(tmp_path: Path, world_recording: Path):
    """A recording with the curiosity architecture's `explore` / `exploit` outputs gets a phase panel."""
    import h5py

    out = tmp_path / "phases.h5"
    with h5py.File(world_recording, "r") as src, h5py.File(out, "w") as dst:
        for key in ("time", "world"):
            src.copy(key, dst)
        dst.attrs.update(src.attrs)
        steps = len(src["time"])
        probes = dst.create_group("probes")
        probes["explore"] = np.linspace(1.0, 0.0, steps)
        probes["exploit"] = np.linspace(0.0, 1.0, steps)
    figure = plot_learning(Run.open(out))
    assert set(figure.panels) == {"learning", "phase"} and figure.kinds["phase"] == "timecourse"
    (below,) = figure.panels["phase"]
    lines = {line.get_label(): line for line in below.get_lines()}
    assert set(lines) >= {"explore", "exploit"}
    np.testing.assert_allclose(lines["exploit"].get_ydata(), np.linspace(0.0, 1.0, steps))
    assert below.get_xlabel() == "time (s)" and figure.panels["learning"][0].get_xlabel() == ""
    assert set(plot_learning(Run.open(world_recording)).panels) == {"learning"}  # without them: one panel


def test_what_a_probe_holds_is_named_by_its_element_and_output(tmp_path: Path):
    """u (no output named): the field's sigmoid output f(u); u:activation: the activation u."""
    out = tmp_path / "wm.h5"
    done = dfc_cli("run", "examples/working_memory.yaml", "--steps", "20", "--record", str(out), "--probe", "memory", "--probe", "memory:activation", "--probe", "cue", "-q")
    assert done.returncode == 0, done.stderr
    plot = plot_probes(Run.open(out))
    labels = {name: axes[0].get_images()[0].colorbar.ax.get_ylabel() for name, axes in plot.panels.items()}
    assert labels == {"memory": "f(u), output", "memory:activation": "u, activation", "cue": "port value"}
    assert quantity(Run.open(out), "nowhere") == "value"
