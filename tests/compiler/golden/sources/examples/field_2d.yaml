# A 2-D field (100 x 100) with a 31 x 31 Gaussian lateral kernel (sigma 6, limit 5 -> 31 cells), global
# inhibition and noise, detecting a 2-D stimulus. This is the "one 100x100 field" of the benchmark.
name: field_2d
description: A 2-D field detects a 2-D Gaussian stimulus.
dt: 20 ms
seed: 1
elements:
  stimulus: {kind: gauss_input, shape: [100, 100], center: [40, 60], sigma: [5, 5], amplitude: 7}
  u:
    kind: field
    shape: [100, 100]
    tau: 100 ms
    resting_level: -5
    lateral: {kind: gauss, amplitude: 6, sigma: 6}
    global_inhibition: -0.001
    noise: 0.1
couplings:
  - {from: stimulus, to: u}
