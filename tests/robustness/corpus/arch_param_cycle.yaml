dt: 1 ms
parameters: {a: "${b}", b: "${a}"}
elements:
  u: {kind: field, shape: [10], tau: 10 ms, resting_level: "${a}"}
