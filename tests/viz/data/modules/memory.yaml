description: a self-stabilised field with an inhibitory memory trace
parameters:
  tau: 100 ms
  size: 50
elements:
  stimulus: {kind: input_port, shape: ["${size}"]}
  field: {kind: field, shape: ["${size}"], tau: "${tau}", resting_level: -5, lateral: {kind: gauss, sigma: 3, amplitude: 4}, global_inhibition: -0.1}
  trace: {kind: memory_trace, shape: ["${size}"], tau_build: 1 s, tau_decay: 10 s}
  result: {kind: output_port, shape: ["${size}"]}
couplings:
  - {from: stimulus, to: field}
  - {from: field, to: trace}
  - {from: trace, to: field, gain: -1.5}
  - {from: field, to: result}
