# Habituation: a memory trace of the field's own output builds while a peak persists and inhibits the
# field back, until the peak dies although the stimulus is still there (after Perone & Spencer, 2013).
name: habituation
description: A peak driven by a constant stimulus habituates through a memory trace.
dt: 20 ms
seed: 1
elements:
  stimulus: {kind: gauss_input, shape: [100], center: 50, sigma: 4, amplitude: 7}
  u:
    kind: field
    shape: [100]
    tau: 100 ms
    resting_level: -5
    lateral: {kind: gauss, amplitude: 4, sigma: 3}
    global_inhibition: -0.02
    noise: 0.05
  trace:
    kind: memory_trace
    description: habituation trace, built from the field's output
    shape: [100]
    tau_build: 2 s
    tau_decay: 20 s
    sigmoid: {kind: heaviside, threshold: 0.5}
couplings:
  - {from: stimulus, to: u}
  - {from: u, to: trace}
  - {from: trace, to: u, gain: -5, description: the trace inhibits where it has built}
