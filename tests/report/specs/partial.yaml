# The report tests' partial sweep: the four scripted goals, two settings, and a time constant of 0 ms that
# the architecture refuses (that point's runs fail); the tests run only some of the runs.
name: persistence
description: A partial progress sweep for the report tests (replay world).
architecture: ../../../architectures/curiosity/curiosity.yaml
grid:
  preset: [baseline, error_inhibition]
  learning_progress.lp_tau_build: [2000 ms, 0 ms]
seeds: [1]
duration: 30 s
dtype: float32
noise: pool
world: replay
options:
  script: four_goals.yaml
probes: [learning_progress.lp_mt]
every: 50
metrics:
  goals_discovered: {world: goals_discovered}
  learning_done_s: {probe: learning_progress.lp_mt, last_above: 0.01}
