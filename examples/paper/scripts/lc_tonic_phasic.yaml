description: >
  The paper's tonic/phasic time course (section "Tonic and phasic activation"): the cube in view; two
  goals found while exploring; once habituated the LC exploits them, each trial yielding a sample of a
  quickly falling error; when every goal is learned the LC goes back to tonic.
action_period: 5 s
action_duration: 3 s
trials_per_sample: 1
objects: [{colour: 24}]
discoveries:
  - {exploration: 2, colour: 24, goal: 87, error: 0.6}
  - {exploration: 3, colour: 24, goal: 37, error: 0.45}
goals:
  - {colour: 24, goal: 87, errors: [0.5, 0.3, 0.15, 0.06, 0.03, 0.015, 0.01]}
  - {colour: 24, goal: 37, errors: [0.35, 0.2, 0.08, 0.03, 0.015, 0.01]}
