# The report tests' incremental sweep on the replay world: the cube from the start, the ball from 10 s;
# the 2nd exploration yields a goal of the cube, the 4th one of the ball.
name: incremental
description: Two objects in turn, replay world (report tests).
architecture: ../../../architectures/curiosity/curiosity.yaml
presets: [baseline, incremental]
seeds: [1]
duration: 30 s
dtype: float32
noise: pool
world: replay
options:
  script: two_objects.yaml
every: 50
