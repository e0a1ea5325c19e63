"""Figures of the paper's appendix simulations, from dfc recordings (laid out like the paper's panels).

    python examples/paper/figures.py habituation      # runs the three habituation conditions, writes out/paper/habituation.png
    python examples/paper/figures.py all              # every figure
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
import scenarios  # noqa: E402

from dfc.runtime.recording import read_recording  # noqa: E402

PUSH_UP, PULL_DOWN, CUBE = 87, 37, 24


def _recording(name: str, out_dir: Path, variant: str = "") -> dict:
    path = out_dir / f"{name}{'_' + variant if variant else ''}.h5"
    if not path.exists():
        scenarios.run(name, path, variant=variant)
    return read_recording(path)


def habituation(out_dir: Path) -> Path:
    """Paper Fig. "Simulation of the habituation module": columns = conditions; rows = the input of the
    object selection NF, its output, and the CoS EoA node, WM colours and visual memory at the objects."""
    names = ["habituation_cube", "habituation_new_goal", "habituation_cube_ball"]
    fig, axes = plt.subplots(3, 3, figsize=(13, 8.5), sharex="col")
    for col, name in enumerate(names):
        r = _recording(name, out_dir)
        t, p = r["time"] / 1000, r["probes"]
        extent = (t[0], t[-1], 0, 100)
        axes[0, col].imshow(p["habituation.object_selection_nf:input"].T, aspect="auto", origin="lower", extent=extent, cmap="RdBu_r", vmin=-1.5, vmax=1.5)
        axes[0, col].set_title(scenarios.SCENARIOS[name].description)
        axes[1, col].imshow(p["habituation.object_selection_nf"].T, aspect="auto", origin="lower", extent=extent, cmap="viridis", vmin=0, vmax=1)
        colours = [CUBE] + ([80] if "ball" in name else [])
        axes[2, col].plot(t, p["habituation.cos_eoa"], color="0.6", lw=0.8, label="CoS EoA")
        for c, style in zip(colours, ("-", "--")):
            axes[2, col].plot(t, p["habituation.wm_colours"][:, c], "C0" + style, label=f"WM colours @{c}")
            axes[2, col].plot(t, p["habituation.visual_memory"][:, c], "C3" + style, label=f"visual memory @{c}")
        axes[2, col].set_xlabel("time [s]")
        axes[2, col].legend(fontsize=7, loc="upper right")
    for row, label in enumerate(["input to object selection\n(colour)", "object selection output\n(colour)", "activation"]):
        axes[row, 0].set_ylabel(label)
    fig.tight_layout()
    return _save(fig, out_dir / "habituation.png")


def _goal_traces(axes, r, title: str) -> None:
    t, p = r["time"] / 1000, r["probes"]
    for goal, colour, label in ((PUSH_UP, "C3", "push up (87)"), (PULL_DOWN, "C0", "pull down (37)")):
        axes[0].plot(t, p["error.errors_mt"][:, goal, CUBE], colour, label=label)
        axes[1].plot(t, p["learning_progress.lp_mt"][:, goal, CUBE], colour, label=label)
    axes[0].set_title(title)
    axes[0].set_ylabel("errors MT")
    axes[1].set_ylabel("LP MT")
    axes[2].plot(t, p["locus_coeruleus.slow_boost"], "k", label="slow boost")
    axes[2].plot(t, p["persistence.threshold_node:input"], "C2", lw=0.8, label="threshold node input")
    axes[2].plot(t, p["persistence.transient_action_mt"], "C1", lw=0.8, label="transient action MT")
    axes[2].plot(t, p["locus_coeruleus.explore_node"], "0.6", lw=0.8, label="explore")
    axes[2].set_xlabel("time [s]")
    for a in axes:
        a.legend(fontsize=7, loc="upper right")


def persistence(out_dir: Path) -> Path:
    """Paper Fig. "Simulation of the Persistence mechanism": left without, right with error inhibition."""
    fig, axes = plt.subplots(3, 2, figsize=(12, 8), sharex=True)
    for col, name in enumerate(["persistence", "persistence_inhibition"]):
        _goal_traces(axes[:, col], _recording(name, out_dir), scenarios.SCENARIOS[name].description)
    fig.tight_layout()
    return _save(fig, out_dir / "persistence.png")


def long_persistence(out_dir: Path) -> Path:
    """Paper Fig. "... long persistence": errors, learning progress, boost / threshold activation."""
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    _goal_traces(axes, _recording("long_persistence", out_dir), scenarios.SCENARIOS["long_persistence"].description)
    fig.tight_layout()
    return _save(fig, out_dir / "long_persistence.png")


def lc(out_dir: Path) -> Path:
    """Paper Fig. "tonic and phasic activation": the LC's nodes, the boost, the goals' errors and LP."""
    r = _recording("lc", out_dir)
    t, p = r["time"] / 1000, r["probes"]
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    axes[0].plot(t, p["locus_coeruleus.explore_node"], "C2", label="explore (tonic)")
    axes[0].plot(t, p["locus_coeruleus.exploit_node"], "C4", label="exploit (phasic)")
    axes[0].plot(t, p["habituation.object_selection_nf"].max(axis=1), "0.6", lw=0.8, label="object selection (max)")
    axes[0].set_ylabel("output")
    axes[1].plot(t, p["locus_coeruleus.slow_boost"], "k", label="slow boost")
    axes[1].set_ylabel("boost")
    for goal, colour in ((PUSH_UP, "C3"), (PULL_DOWN, "C0")):
        axes[2].plot(t, p["error.errors_mt"][:, goal, CUBE], colour, label=f"error @{goal}")
        axes[2].plot(t, p["learning_progress.lp_mt"][:, goal, CUBE], colour + ":", label=f"LP @{goal}")
    axes[2].set_ylabel("errors MT / LP MT")
    axes[2].set_xlabel("time [s]")
    for a in axes:
        a.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    return _save(fig, out_dir / "lc_tonic_phasic.png")


def learning_progress(out_dir: Path) -> Path:
    """The learning-progress component: previous vs updated error, the rise and low nodes, the LP."""
    r = _recording("learning_progress", out_dir)
    t, p = r["time"] / 1000, r["probes"]
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    axes[0].plot(t, p["error_module.previous_error"], "C0", label="previous error (local goal NF)")
    axes[0].plot(t, p["error_module.updated_error"], "C3", label="updated error (updated error NF)")
    axes[1].plot(t, p["lp.rise_node"], "C3", label="rise node")
    axes[1].plot(t, p["lp.low_node"], "C2", label="low node")
    axes[2].plot(t, p["lp.lp_mt"][:, 50, CUBE], "k", label="LP MT at the goal")
    axes[2].set_xlabel("time [s]")
    for a in axes:
        a.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    return _save(fig, out_dir / "learning_progress.png")


def similar_goals(out_dir: Path) -> Path:
    """Paper Fig. "similar goals": the errors MT along the cube's column, and goal B's stored error while
    goal A is learned, for three widths of A's inhibition."""
    fig, axes = plt.subplots(1, 2, figsize=(12, 4))
    for variant, colour in (("sigma2", "C0"), ("sigma3", "C1"), ("sigma5", "C3")):
        r = _recording("similar_goals", out_dir, variant)
        t, e = r["time"] / 1000, r["probes"]["error_module.errors_mt"]
        axes[0].plot(e[-1][:, CUBE], colour, label=f"end, {variant}")
        axes[1].plot(t, e[:, 60, CUBE], colour, label=f"goal B, {variant}")
    r = _recording("similar_goals", out_dir, "sigma3")
    axes[0].plot(r["probes"]["error_module.errors_mt"][int(np.searchsorted(r["time"], 22000))][:, CUBE], "k:", label="both stored (22 s)")
    axes[0].set_xlabel("goal (angle cell)")
    axes[0].set_ylabel("errors MT, colour 24")
    axes[1].set_xlabel("time [s]")
    axes[1].set_ylabel("stored error of B")
    for a in axes:
        a.legend(fontsize=7)
    fig.tight_layout()
    return _save(fig, out_dir / "similar_goals.png")


FIGURES = {"habituation": habituation, "persistence": persistence, "long_persistence": long_persistence, "lc": lc, "learning_progress": learning_progress, "similar_goals": similar_goals}


def _save(fig, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(argv: list[str]) -> None:
    names = list(FIGURES) if not argv or argv[0] == "all" else argv
    out_dir = Path("out/paper")
    for name in names:
        print(FIGURES[name](out_dir))


if __name__ == "__main__":
    main(sys.argv[1:])
