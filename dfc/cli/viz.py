"""``dfc render``, ``dfc plot``, ``dfc inspect``, ``dfc view``: seeing architectures and runs."""

from __future__ import annotations

import subprocess
from pathlib import Path
from typing import Any, Callable, Optional, TypeVar

import typer

from dfc.cli.common import OverrideOption, PresetOption, fail, guarded
from dfc.lang.diagnostics import Diagnostics

T = TypeVar("T")
RECORDING_SUFFIXES = (".h5", ".hdf5")


def _checked(action: Callable[[], T]) -> T:
    """Run ``action``: diagnostics of an architecture print as FILE:LINE:COL; a bad request (unknown
    probe, module, format) or a graphviz failure exits 1; anything else is an internal error (exit 3)."""
    import graphviz

    from dfc.viz.diagram import DiagramError
    from dfc.viz.run import RecordingError

    def attempt(_: Diagnostics) -> T:
        try:
            return action()
        except (RecordingError, DiagramError) as exc:
            raise fail(str(exc)) from None
        except graphviz.ExecutableNotFound:
            raise fail("graphviz's `dot` program is not installed (apt-get install graphviz)") from None
        except (graphviz.CalledProcessError, subprocess.CalledProcessError) as exc:
            raise fail(f"graphviz failed: {getattr(exc, 'stderr', b'').decode(errors='replace').strip() or exc}") from None

    return guarded(attempt, show_warnings=False)


def render(
    file: Path = typer.Argument(..., help="architecture file (or a recording: its architecture is drawn)"),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="OUT.svg, .png, .pdf or .dot (default: FILE's name, .svg)"),
    module: Optional[str] = typer.Option(None, "--module", help="draw this module (dotted path or unique name)"),
    full: bool = typer.Option(False, "--full", metavar="", help="draw every element of every module in one diagram (not the overview)"),
    depth: Optional[int] = typer.Option(None, "--depth", min=1, help="one diagram opening this many module levels; deeper modules are one node each"),
    overrides: Optional[list[str]] = OverrideOption,
    presets: Optional[list[Path]] = PresetOption,
) -> None:
    """Draw an architecture. By default the module overview (one box per module, couplings between modules
    aggregated) and, in OUT's name + .modules/, one such diagram per module, each box a link to its own;
    --full or --depth N: one diagram, modules as clusters."""
    from dfc.graph.network import build_network
    from dfc.lang.loader import load
    from dfc.viz.diagram import diagram, find_module, write
    from dfc.viz.overview import write_overviews
    from dfc.viz.run import Run

    recording = file.suffix.lower() in RECORDING_SUFFIXES
    if recording and (overrides or presets):
        raise fail("-p and --preset apply to architecture files, not to recordings")

    def load_network() -> Any:
        if recording:
            return Run.open(file).network()
        diag = Diagnostics()
        return build_network(load(file, overrides or [], [str(p) for p in presets or []], diag), diag)

    network = _checked(load_network)
    out = output or Path(file.stem + ".svg")

    if full and depth is not None:
        raise fail("--full draws every module level; give --full or --depth N, not both", 2)

    def draw() -> list[Path]:
        root = find_module(network, module) if module else ""
        if full or depth is not None:
            return [write(diagram(network, module=root, depth=depth), out)]
        return write_overviews(network, out, root)

    written = _checked(draw)
    more = f" and {len(written) - 1} module diagrams in {written[1].parent}/ (each box links to its own)" if len(written) > 1 else ""
    print(f"wrote {written[0]}{more}")


def plot(
    run_file: Path = typer.Argument(..., metavar="RUN.h5", help="a recording (dfc run --record)"),
    probes: Optional[list[str]] = typer.Option(None, "--probe", help="probe to plot (repeatable; default: every probe)"),
    kind: str = typer.Option("auto", "--kind", help="auto, timecourse, heatmap, snapshot, or learning (world error events per goal)"),
    at: Optional[list[str]] = typer.Option(None, "--at", help="snapshot time, e.g. 12s (repeatable; default: 5 evenly spaced)"),
    instance: Optional[int] = typer.Option(None, "--instance", min=0, help="batch recordings: plot only this instance"),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="FIG.png, .svg or .pdf (default: RUN's name, .png)"),
) -> None:
    """Plot probes: 0-D as time courses, 1-D as space–time heatmaps, 2-D as snapshots; world events marked."""
    from dfc.cli.run import time_option
    from dfc.viz.plots import plot_learning, plot_probes
    from dfc.viz.run import Run

    times = [time_option("--at", t, "s", code=1) for t in at or []]
    out = output or Path(run_file.stem + ".png")
    if out.suffix.lower() not in (".png", ".svg", ".pdf"):
        raise fail(f"cannot write `{out.name}`: the figure must end in .png, .svg or .pdf")

    def draw() -> Path:
        run = Run.open(run_file)
        figure = plot_learning(run) if kind == "learning" else plot_probes(run, probes, kind, times, instance)
        out.parent.mkdir(parents=True, exist_ok=True)
        figure.figure.savefig(out, dpi=110)
        return out

    print(f"wrote {_checked(draw)}")


def inspect(run_file: Path = typer.Argument(..., metavar="RUN.h5", help="a recording")) -> None:
    """Summarise a recording: probes and shapes, steps, dt, seeds, architecture and hash, events."""
    from dfc.viz.inspect import describe_run
    from dfc.viz.run import Run

    print("\n".join(_checked(lambda: describe_run(Run.open(run_file)))))


def view(
    run_file: Path = typer.Argument(..., metavar="RUN.h5", help="a recording"),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="run.html (default: RUN's name, .html)"),
) -> None:
    """Write one self-contained HTML report: the diagram, one panel per probe, the world events."""
    from dfc.viz.report import build_report
    from dfc.viz.run import Run

    out = output or Path(run_file.stem + ".html")

    def write() -> Path:
        text = build_report(Run.open(run_file))
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(text, encoding="utf-8")
        return out

    print(f"wrote {_checked(write)}")


def register(app: typer.Typer) -> None:
    app.command("render")(render)
    app.command("plot")(plot)
    app.command("inspect")(inspect)
    app.command("view")(view)
