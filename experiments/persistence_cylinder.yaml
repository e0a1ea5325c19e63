# The paper's sections "Goal learning progress" and "Influence of inhibition and persistence"
# (Fig. "learning progress, baseline", Fig. "learning progress, inhibition / persistence", Table
# "Mann-Whitney U"): baseline (transient action MT tau+ 4500 ms, no error inhibition), error inhibition
# (attempts MT tau+ 2000 ms, tau- 1500 ms) and persistence (transient action MT tau+ 6000 ms), twenty runs
# each, with the cylinder. The paper's tests use t in [0, 2250] s (baseline) and [0, 2500] s (inhibition)
# for the cylinder; the duration covers the longer. The same experiment with the other objects:
# persistence.yaml (cube), persistence_ball.yaml.
#
#   dfc sweep experiments/persistence_cylinder.yaml -j 2                 # or --dask local -j 4, --dask tcp://host:8786
name: persistence_cylinder
description: Baseline vs error inhibition vs persistence, twenty runs with the cylinder (Panda, PyBullet).
architecture: ../architectures/curiosity/curiosity.yaml
grid:
  preset: [baseline, error_inhibition, persistence]
seeds: {from: 1, count: 20}
duration: 2500 s
dtype: float32                              # Cedar's numerics; the native kernels (docs/semantics.md)
noise: pool
world: panda
objects: [cylinder]
options:                                    # the paper's protocol: "we fixed the same four goals" (docs/sim.md)
  fixed_goals: [up, left, right, down]
  learning: {models: {init_per_run: true}}  # seeds vary the forward models' initial weights, and the noise
probes:                                     # the 0-D nodes, and the LP field for the learning curves
  - locus_coeruleus.explore_node
  - locus_coeruleus.exploit_node
  - locus_coeruleus.slow_boost
  - persistence.transient_action_mt
  - persistence.threshold_node
  - learning_progress.lp_mt                 # 100 x 100 (goal angle x colour): the per-goal learning progress
every: 50                                   # record every 1 s (lp_mt is 40 kB a step in float32)
metrics:
  goals_discovered: {world: goals_discovered}
  first_exploitation_s: {world: first_exploitation}
  actions: {world: actions}
  errors: {event: error}                    # error samples delivered by the forward models
  lp_max: {probe: learning_progress.lp_mt, stat: max}
  learning_done_s: {probe: learning_progress.lp_mt, last_above: 0.01}   # the paper's "until LP falls below 0.01"
