dt: 1 ms
kernels: {k: {kind: gauss, amplitude: .inf, sigma: 2}}
elements:
  u: {kind: field, shape: [10], tau: 10 ms, resting_level: -5, lateral: k}
