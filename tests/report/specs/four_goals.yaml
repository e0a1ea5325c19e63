description: >
  Four known goals of the cube (the report tests' stand-in for the fixed-goal protocol): introduced at
  0.2 s, each trial delivers the current goal's next error sample, every error falls to a low plateau.
action_period: 2 s
action_duration: 1 s
trials_per_sample: 1
objects: [{colour: 24}]
introductions:
  - {at: 0.2 s, colour: 24, goal: 75, error: 0.6}
  - {at: 0.2 s, colour: 24, goal: 50, error: 0.55}
  - {at: 0.2 s, colour: 24, goal: 25, error: 0.5}
  - {at: 0.2 s, colour: 24, goal: 10, error: 0.45}
goals:
  - {colour: 24, goal: 75, errors: [0.6, 0.4, 0.2, 0.06, 0.04]}
  - {colour: 24, goal: 50, errors: [0.55, 0.35, 0.15, 0.05, 0.04]}
  - {colour: 24, goal: 25, errors: [0.5, 0.3, 0.12, 0.05, 0.04]}
  - {colour: 24, goal: 10, errors: [0.45, 0.25, 0.1, 0.05, 0.04]}
