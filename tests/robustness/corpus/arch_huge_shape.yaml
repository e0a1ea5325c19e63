dt: 1 ms
elements:
  u: {kind: field, shape: [100000000000], tau: 10 ms, resting_level: -5}
