dt: 1 ms
parameters: {h: .nan}
elements:
  u: {kind: field, shape: [10], tau: 10 ms, resting_level: "${h}"}
