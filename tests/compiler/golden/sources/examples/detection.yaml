# Detection: a localised stimulus lifts a 1-D field through threshold and a self-stabilised peak forms.
# Without the stimulus the peak decays (the field is mono-stable at these settings).
name: detection
description: A 1-D field detects a Gaussian stimulus at cell 50.
dt: 20 ms
seed: 1
parameters:
  stimulus_strength: 7
kernels:
  local_excitation: {kind: gauss, amplitude: 4, sigma: 3}   # sums to 4 (Cedar normalisation)
elements:
  stimulus:
    kind: gauss_input
    shape: [100]
    center: 50
    sigma: 4
    amplitude: ${stimulus_strength}
  u:
    kind: field
    description: the detecting field
    shape: [100]
    tau: 100 ms
    resting_level: -5
    lateral: local_excitation
    global_inhibition: -0.02
    noise: 0.05
couplings:
  - {from: stimulus, to: u}
