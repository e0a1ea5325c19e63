dt: 1 ms
seed: -1
elements:
  u: {kind: field, shape: [10], tau: 10 ms, resting_level: -5}
