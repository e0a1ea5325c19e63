description: The cube in view from the start, the ball from 10 s; one goal found with each.
action_period: 3 s
action_duration: 2 s
trials_per_sample: 1
objects: [{colour: 24}, {colour: 80, from: 10 s}]
discoveries:
  - {exploration: 2, colour: 24, goal: 87, error: 0.6}
  - {exploration: 5, colour: 80, goal: 37, error: 0.5}
goals:
  - {colour: 24, goal: 87, errors: [0.6, 0.4, 0.2, 0.05]}
  - {colour: 80, goal: 37, errors: [0.5, 0.3, 0.1, 0.05]}
