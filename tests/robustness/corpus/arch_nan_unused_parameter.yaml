dt: 1 ms
parameters: {h: .nan, g: -.inf}
elements:
  u: {kind: field, shape: [10], tau: 10 ms, resting_level: -5}
