dt: 1 ms
parameters: {a: 10}
elements:
  u: {kind: field, shape: [10], tau: 10 ms, resting_level: "${a ** a ** a ** a}"}
