# Selection: two stimuli, one peak. Strong global inhibition lets only one peak survive; the slightly
# stronger stimulus (at cell 30) usually wins.
name: selection
description: A 1-D field selects one of two Gaussian stimuli.
dt: 20 ms
seed: 1
kernels:
  excitation: {kind: gauss, amplitude: 8, sigma: 3}
elements:
  left_stimulus: {kind: gauss_input, shape: [100], center: 30, sigma: 4, amplitude: 6.0}
  right_stimulus: {kind: gauss_input, shape: [100], center: 70, sigma: 4, amplitude: 5.6}
  u:
    kind: field
    shape: [100]
    tau: 100 ms
    resting_level: -5
    lateral: excitation
    global_inhibition: -0.6      # times the summed output over all cells: one peak inhibits every cell
    noise: 0.05
couplings:
  - {from: left_stimulus, to: u}
  - {from: right_stimulus, to: u}
