# The paper's section "Habituation" (Fig. "goals discovered"): ten explorations of each object with
# fast (visual memory tau+ 2 s) and slow (4 s) habituation; the figure compares the mean number of
# goals discovered, and the ratio slow/fast per object (paper: cube 1.53, cylinder 2.04, ball 1.69).
#
#   dfc sweep experiments/habituation.yaml -j 2                   # or --dask local -j 4, --dask tcp://host:8786
name: habituation
description: Goals discovered with fast vs slow habituation, each object, ten seeds (Panda, PyBullet).
architecture: ../architectures/curiosity/curiosity.yaml
presets: [baseline]
grid:
  preset: [fast_habituation, slow_habituation]
  world.objects: [cube, cylinder, ball]
seeds: {from: 1, count: 10}
duration: 600 s                             # the exploration phase (fast: ~170 s with the cube) and exploitation
dtype: float32                              # Cedar's numerics; the native kernels (docs/semantics.md)
noise: pool
world: panda
probes:
  - locus_coeruleus.explore_node
  - locus_coeruleus.exploit_node
  - locus_coeruleus.slow_boost
every: 50                                   # record every 1 s
metrics:
  goals_explored: {world: goals_discovered, until: first_exploitation}   # the figure's quantity
  goals_discovered: {world: goals_discovered}
  first_discovery_s: {world: first_discovery}
  first_exploitation_s: {world: first_exploitation}   # the end of the first exploration phase
  actions: {world: actions}
  events: {world: events}
