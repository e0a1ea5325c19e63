# A reusable working-memory module: a cue in, a sustained peak out.
description: One working-memory field with its cue input and its output.
parameters:
  resting_level: -4
  cue_gain: 1.0
elements:
  cue: {kind: input_port, shape: [100], description: the cue to remember}
  memory:
    kind: field
    shape: [100]
    tau: 100 ms
    resting_level: ${resting_level}
    lateral: {kind: dog, excitatory: {amplitude: 14, sigma: 3}, inhibitory: {amplitude: -10, sigma: 8}}
    noise: 0.05
  remembered: {kind: output_port, shape: [100], description: the memory's output}
couplings:
  - {from: cue, to: memory, gain: "${cue_gain}"}
  - {from: memory, to: remembered}
