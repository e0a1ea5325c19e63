elements:
  u: {kind: field, tau: 10 ms, resting_level: -5}
