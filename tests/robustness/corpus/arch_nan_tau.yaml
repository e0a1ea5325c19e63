dt: 1 ms
elements:
  u: {kind: field, shape: [10], tau: .nan, resting_level: -5}
