name: incremental
description: >
  The incremental-learning loop (section "A loop for incremental learning"): a reduced habituation time
  (visual memory tau+ 1 s; the paper gives no number), so each object is explored briefly before its
  goals are learned. Bring the objects in one after another with the world, e.g.
    dfc run architectures/curiosity/curiosity.yaml --world panda --object cube,cylinder,ball
      --world-option 'introductions=[[0, cube], [600000, cylinder], [1200000, ball]]'
      --preset architectures/curiosity/presets/baseline.yaml --preset architectures/curiosity/presets/incremental.yaml
parameters:
  habituation.tau_build: 1 s
