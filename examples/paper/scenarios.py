"""The paper's appendix simulations as dfc runs: each scenario is an architecture, its inputs (a schedule
or a replay-world script), presets and overrides, a duration and the probes its figure needs.

    python examples/paper/figures.py habituation        # run it and draw its figure
    python -c "from examples.paper import scenarios; scenarios.run('lc', 'lc.h5')"   # from the repository root

The equivalent `dfc run` command of every scenario is ``command(name)``; examples/paper/README.md lists them.
"""

from __future__ import annotations

import shlex
from dataclasses import dataclass, field
from pathlib import Path

import dfc
from dfc.adapters.binding import attach_world
from dfc.runtime.events import GENERIC_EVENTS, schema_of
from dfc.runtime.recording import Recorder, architecture_attributes
from dfc.runtime.schedule import load_schedule
from dfc.runtime.simulator import Simulator

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
CURIOSITY = ROOT / "architectures/curiosity/curiosity.yaml"
PRESETS = ROOT / "architectures/curiosity/presets"


@dataclass(frozen=True)
class Scenario:
    name: str
    architecture: Path
    duration: str
    probes: tuple[str, ...]
    schedule: Path | None = None
    script: Path | None = None
    presets: tuple[str, ...] = ()
    overrides: tuple[str, ...] = ()
    every: int = 5
    description: str = ""
    variants: dict[str, tuple[str, ...]] = field(default_factory=dict)  # extra overrides per variant


LC_PROBES = (
    "locus_coeruleus.explore_node", "locus_coeruleus.exploit_node", "locus_coeruleus.slow_boost",
    "locus_coeruleus.tonic_nf", "error.errors_mt", "error.current_goal_nf", "learning_progress.lp_mt",
    "persistence.threshold_node", "persistence.threshold_node:input", "persistence.transient_action_mt",
    "persistence.attempts_mt", "habituation.object_selection_nf",
)
HABITUATION_PROBES = ("habituation.object_selection_nf", "habituation.object_selection_nf:input", "habituation.wm_colours", "habituation.visual_memory", "habituation.cos_eoa", "end_of_action")
LP_PROBES = ("lp.rise_node", "lp.low_node", "error_module.previous_error", "error_module.updated_error", "lp.lp_mt", "lp.variation_nf", "error_module.errors_mt", "error_module.filter_mt", "time_node")

SCENARIOS = {
    s.name: s
    for s in [
        Scenario("habituation_cube", HERE / "habituation.yaml", "90 s", HABITUATION_PROBES, schedule=HERE / "schedules/habituation_cube.yaml", every=2,
                 description="the cube alone, no new goal"),
        Scenario("habituation_new_goal", HERE / "habituation.yaml", "90 s", HABITUATION_PROBES, schedule=HERE / "schedules/habituation_new_goal.yaml", every=2,
                 description="the cube, a new goal at 30 s"),
        Scenario("habituation_cube_ball", HERE / "habituation.yaml", "90 s", HABITUATION_PROBES, schedule=HERE / "schedules/habituation_cube_ball.yaml", every=2,
                 description="the cube and the ball"),
        Scenario("persistence", CURIOSITY, "400 s", LC_PROBES, script=HERE / "scripts/persistence.yaml", presets=("baseline",),
                 description="short persistence, no error inhibition"),
        Scenario("persistence_inhibition", CURIOSITY, "400 s", LC_PROBES, script=HERE / "scripts/persistence.yaml", presets=("error_inhibition",),
                 description="short persistence with error inhibition"),
        Scenario("long_persistence", CURIOSITY, "400 s", LC_PROBES, script=HERE / "scripts/long_persistence.yaml", presets=("persistence",),
                 description="long persistence (transient action tau+ 6000 ms)"),
        Scenario("lc", CURIOSITY, "200 s", LC_PROBES, script=HERE / "scripts/lc_tonic_phasic.yaml", presets=("baseline",),
                 description="tonic, phasic, and back to tonic"),
        Scenario("learning_progress", HERE / "learning_progress.yaml", "80 s", LP_PROBES, schedule=HERE / "schedules/learning_progress.yaml",
                 overrides=("error_module.noise=0", "lp.noise=0"), every=1, description="rise and low nodes, noise off"),
        Scenario("similar_goals", HERE / "learning_progress.yaml", "90 s", LP_PROBES, schedule=HERE / "schedules/similar_goals.yaml",
                 overrides=("error_module.noise=0", "lp.noise=0"), every=2, description="two goals 10 cells apart",
                 variants={"sigma2": ("inhibition_sigma=2",), "sigma3": ("inhibition_sigma=3",), "sigma5": ("inhibition_sigma=5",)}),
    ]
}


def command(name: str, out: str = "run.h5", variant: str = "", seed: int = 1, dtype: str = "float32", noise: str = "pool") -> str:
    """The `dfc run` command line of ``run(name)`` (the same recording, step for step)."""
    s = SCENARIOS[name]
    args = ["dfc", "run", str(s.architecture.relative_to(ROOT)), "--duration", s.duration.replace(" ", ""),
            "--seed", str(seed), "--dtype", dtype, "--noise", noise]
    if s.schedule:
        args += ["--inputs", str(s.schedule.relative_to(ROOT))]
    if s.script:
        args += ["--world", "replay", "--world-option", f"script={s.script.relative_to(ROOT)}"]
    for preset in s.presets:
        args += ["--preset", str((PRESETS / f"{preset}.yaml").relative_to(ROOT))]
    for o in s.overrides + s.variants.get(variant, ()):
        args += ["-p", o]
    args += ["--record", out, "--every", str(s.every)] + [a for p in s.probes for a in ("--probe", p)]
    return shlex.join(args)


def run(name: str, out: Path, variant: str = "", seed: int = 1, dtype: str = "float32", noise: str = "pool") -> Path:
    """Run a scenario and write its recording (the same run as ``command(name)`` with these options)."""
    s = SCENARIOS[name]
    presets = [str(PRESETS / f"{p}.yaml") for p in s.presets]
    arch = dfc.load(s.architecture, overrides=list(s.overrides + s.variants.get(variant, ())), presets=presets)
    stepper = dfc.compile(arch, dtype=dtype, seed=seed, noise=noise)
    ports = {p: (tuple(n.shape), float(n.spec.default)) for p, n in stepper.input_ports.items()}
    sim = Simulator(stepper, schedule=load_schedule(s.schedule, ports) if s.schedule else None, probes=list(s.probes), every=s.every)
    attached = attach_world(sim, "replay", {"script": str(s.script)}, None, arch) if s.script else None
    events = schema_of(attached.world) if attached is not None else GENERIC_EVENTS  # the world's event kinds, as `dfc run` records them
    recorder = Recorder(out, architecture_attributes(arch, stepper.noise.seeds, stepper.dtype, 1, noise, command(name, str(out), variant, seed, dtype, noise)), sim.probe_shapes(), dtype=stepper.dtype, events=events)
    sim.recorder = recorder
    if attached is not None:
        attached.recorder = recorder
    try:
        sim.run(duration=s.duration, before_step=attached.before_step if attached else None, after_step=attached.after_step if attached else None)
    finally:
        recorder.close()
        if attached is not None:
            attached.close()
    return out
