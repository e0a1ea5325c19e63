# A quick, robot-free check of the whole chain (architecture, replay world, sweep, metrics):
# the curiosity architecture with fast vs slow habituation, driven by the replay world's script
# of two goals found while exploring the cube. Slow habituation explores longer, so it finds both
# goals and exploits later (the paper's Fig. "goals discovered" in miniature).
#
#   dfc sweep experiments/smoke.yaml                  # out/sweeps/smoke/
name: smoke
description: Fast vs slow habituation on the replay world (two scripted goals of the cube); well under a minute.
architecture: ../architectures/curiosity/curiosity.yaml
presets: [baseline]                         # names are files of the architecture's presets/
grid:
  preset: [fast_habituation, slow_habituation]
seeds: [1]
duration: 20 s
world: replay
options:
  script: ../examples/paper/scripts/two_goals.yaml
every: 5                                    # record every 100 ms
metrics:
  goals_discovered: {world: goals_discovered}
  first_discovery_s: {world: first_discovery}
  actions: {world: actions}
  first_exploit_s: {probe: exploit, above: 0.8}   # the replay world does not tag its actions
  explore_mean: {probe: explore, stat: mean}
