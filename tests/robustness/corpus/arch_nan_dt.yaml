dt: .nan
elements:
  u: {kind: field, shape: [10], tau: 10 ms, resting_level: -5}
