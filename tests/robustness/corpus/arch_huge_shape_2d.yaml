dt: 1 ms
elements:
  u: {kind: field, shape: [1000000, 1000000], tau: 10 ms, resting_level: -5}
