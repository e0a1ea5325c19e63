"""Who wins the LC race from a reset boost when no object is in view: the tonic NF (uniform input, the boost
only) or the phasic NF (one goal whose input is P = 0.4 E, the error gain times its stored error E).

The paper (section "Locus Coeruleus"): "LC can see a peak in tonic NF when cumulative learning progress and error
are below 0.05". Each race: the force (1 for 3 s) cuts the active node, the boost restarts from 0 and ramps at
0.35 /s; 11 s later the explore and exploit nodes say which NF won. docs/architecture.md §4 item 1 gives the table.

    python examples/paper/lc_race.py H_TONIC E1,E2,... [RACES] [SEED]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import dfc
from dfc.runtime.schedule import load_schedule
from dfc.runtime.simulator import Simulator

HERE = Path(__file__).resolve().parent
GOAL, COLOUR, PERIOD_S = (38, 24), 24, 15


def races(h_tonic: float | None, error: float, count: int = 20, seed: int = 1, tmp: Path = Path(".")) -> list[str]:
    """The winner of each of ``count`` races ("T" tonic, "P" phasic, "-" neither) with a stored error ``error``;
    ``h_tonic`` None keeps the architecture's tonic resting level."""
    schedule = tmp / f"lc_race_{error:g}.yaml"
    schedule.write_text(
        "inputs:\n"
        f"  errors: [{{at: 0 s, bump: {{center: [{GOAL[0]}, {GOAL[1]}], sigma: 3, amplitude: {error}}}}}]\n"
        f"  force: [{{at: {PERIOD_S - 3} s, for: 3 s, every: {PERIOD_S} s, count: {count}, value: 1}}]\n"
    )
    overrides = [] if h_tonic is None else [f"lc.tonic_resting_level={h_tonic}"]
    arch = dfc.load(HERE / "lc_race.yaml", overrides=overrides)
    stepper = dfc.compile(arch, dtype="float32", seed=seed, noise="pool")
    ports = {p: (tuple(n.shape), float(n.spec.default)) for p, n in stepper.input_ports.items()}
    sim = Simulator(stepper, schedule=load_schedule(schedule, ports))
    schedule.unlink()
    out = []
    for _ in range(count):
        sim.run(duration=f"{PERIOD_S - 4} s")
        explore, exploit = (float(np.asarray(sim.read(f"lc.{n}")).ravel()[0]) for n in ("explore_node", "exploit_node"))
        out.append("T" if explore > 0.5 else "P" if exploit > 0.5 else "-")
        sim.run(duration="4 s")
    return out


if __name__ == "__main__":
    h_tonic, errors = float(sys.argv[1]), [float(e) for e in sys.argv[2].split(",")]
    count = int(sys.argv[3]) if len(sys.argv) > 3 else 20
    seed = int(sys.argv[4]) if len(sys.argv) > 4 else 1
    for e in errors:
        won = races(h_tonic, e, count, seed)
        print(f"h_tonic {h_tonic:g}, E {e:g} (P {0.4 * e:.3f}): phasic {won.count('P')}/{count}, tonic {won.count('T')}/{count}")
