dt: 1 ms
kernels: {k: {kind: gauss, amplitude: 1, sigma: 1e9}}
elements:
  u: {kind: field, shape: [10], tau: 10 ms, resting_level: -5, lateral: k}
