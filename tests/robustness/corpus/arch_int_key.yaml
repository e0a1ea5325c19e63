elements:
  1: {kind: field, shape: [10], tau: 10 ms, resting_level: -5}
dt: 1 ms
