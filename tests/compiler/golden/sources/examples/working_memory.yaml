# Self-sustained working memory: a brief cue (the `cue` port, driven by working_memory.schedule.yaml)
# creates a peak that the lateral Mexican hat sustains after the cue is gone.
#   dfc run examples/working_memory.yaml --duration 4s --inputs examples/schedules/working_memory.yaml
name: working_memory
description: A 1-D field holds a peak after its cue ends.
dt: 20 ms
seed: 1
kernels:
  mexican_hat:
    kind: dog
    excitatory: {amplitude: 14, sigma: 3}
    inhibitory: {amplitude: -10, sigma: 8}
elements:
  cue: {kind: input_port, shape: [100], description: a transient Gaussian cue}
  memory:
    kind: field
    shape: [100]
    tau: 100 ms
    resting_level: -4
    lateral: mexican_hat
    noise: 0.05
couplings:
  - {from: cue, to: memory}
