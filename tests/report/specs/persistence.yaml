# The report tests' progress sweep: the learning-progress protocol in miniature on the replay world
# (four scripted goals of the cube, two settings, two seeds, 120 s), lp_mt recorded every 50 steps (1 s).
name: persistence
description: Four scripted goals, baseline vs error inhibition, replay world (report tests).
architecture: ../../../architectures/curiosity/curiosity.yaml
grid:
  preset: [baseline, error_inhibition]
seeds: [1, 2]
duration: 120 s
dtype: float32
noise: pool
world: replay
options:
  script: four_goals.yaml
probes:
  - locus_coeruleus.explore_node
  - locus_coeruleus.exploit_node
  - learning_progress.lp_mt
every: 50
metrics:
  goals_discovered: {world: goals_discovered}
  lp_max: {probe: learning_progress.lp_mt, stat: max}
  learning_done_s: {probe: learning_progress.lp_mt, last_above: 0.01}
