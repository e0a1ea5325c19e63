dt: nan ms
elements:
  u: {kind: field, shape: [10], tau: inf ms, resting_level: -5}
