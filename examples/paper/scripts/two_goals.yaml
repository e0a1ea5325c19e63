description: A cube in view; two goals found while exploring; replayed errors.
action_period: 5 s
action_duration: 3 s
trials_per_sample: 5
objects: [{colour: 24}]
discoveries:
  - {exploration: 2, colour: 24, goal: 87, error: 0.6}
  - {exploration: 4, colour: 24, goal: 37, error: 0.5}
goals:
  - {colour: 24, goal: 87, errors: [0.6, 0.59, 0.58, 0.57, 0.56, 0.4, 0.25, 0.12, 0.06, 0.04, 0.03]}
  - {colour: 24, goal: 37, errors: [0.5, 0.35, 0.2, 0.1, 0.05, 0.04, 0.03]}
