# The paper's section "A loop for incremental learning" (Fig. "time course of object discovery"): a
# reduced habituation time, the cube first, then the cylinder, then the ball; each newcomer draws the
# LC back to exploration (bottom-up attention) before its goals are learned.
# The Panda world takes `introductions` as [time in ms, object]: the object is put on the table then
# (or as soon as the current action ends); objects not listed are there from the start.
#
#   dfc sweep experiments/incremental.yaml -j 2        # or --dask local -j 3
name: incremental
description: Cube, then cylinder (600 s), then ball (1200 s) introduced over time (Panda, PyBullet).
architecture: ../architectures/curiosity/curiosity.yaml
presets: [baseline, incremental]
seeds: [1, 2, 3]
duration: 1800 s
dtype: float32                              # Cedar's numerics; the native kernels (docs/semantics.md)
noise: pool
world: panda
objects: [cube, cylinder, ball]
options:
  introductions: [[0, cube], [600000, cylinder], [1200000, ball]]
probes:                                     # the LC's modes and what the habituation selects (Fig. fig:attention)
  - locus_coeruleus.explore_node
  - locus_coeruleus.exploit_node
  - locus_coeruleus.slow_boost
  - habituation.object_selection_nf            # 100 (colour): which object is attended
  - habituation.visual_memory
every: 50                                   # record every 1 s
metrics:
  goals_discovered: {world: goals_discovered}
  cube_goals: {world: goals_discovered, object: cube}
  cylinder_goals: {world: goals_discovered, object: cylinder}
  ball_goals: {world: goals_discovered, object: ball}
  cube_first_goal_s: {world: first_discovery, object: cube}
  cylinder_first_goal_s: {world: first_discovery, object: cylinder}
  ball_first_goal_s: {world: first_discovery, object: ball}
  first_exploitation_s: {world: first_exploitation}
  introduced: {event: object_introduced}
  actions: {world: actions}
