dt: 1 ms
elements:
  u: {kind: field, shape: [10], tau: 10 ms, resting_level: -5, initial_file: initial_archive.npy}
