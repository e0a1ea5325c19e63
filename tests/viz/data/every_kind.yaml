name: every_kind
description: one element of every kind (Cedar's step library's too), 0-D, 1-D and 2-D fields, inhibitory couplings by gain and by kernel
dt: 10 ms
seed: 3
kernels:
  local: {kind: gauss, sigma: 3, amplitude: 2}
  mexican: {kind: dog, excitatory: {amplitude: 3.5, sigma: 2}, inhibitory: {amplitude: -4, sigma: 9}}
elements:
  stimulus: {kind: gauss_input, shape: [60], center: 20, sigma: 3, amplitude: 6}
  scene: {kind: gauss_input, shape: [60, 40], center: [20, 25], sigma: 3, amplitude: 5}
  go: {kind: input_port, default: 1, description: start signal from outside}
  boost: {kind: boost, amplitude: 3.5}
  perception: {kind: field, shape: [60], tau: 50 ms, resting_level: -5, lateral: local, global_inhibition: -0.05, noise: 0.05}
  space: {kind: field, shape: [60, 40], tau: 80 ms, resting_level: -4, lateral: {kind: gauss, sigma: 2, amplitude: 1}}
  intention: {kind: field, tau: 20 ms, resting_level: -3, lateral: {kind: gauss, sigma: 1, amplitude: 4}}
  cos: {kind: field, tau: 20 ms, resting_level: -3}
  memory: {kind: memory_trace, shape: [60], tau_build: 500 ms, tau_decay: 20 s}
  slow: {kind: slow_boost, tau_build: 1 s, tau_decay: 5 s}
  ramp: {kind: iterative_boost, rate: 0.35 /s, limit: 4}
  weights: {kind: hebbian, pre_shape: [5], post_shape: [60], learning_rate: 2 /s}
  pre: {kind: field, shape: [5], tau: 20 ms, resting_level: -2}
  amplify: {kind: gain, factor: 1.5}
  peak: {kind: projection, mapping: [drop], compression: max}
  smooth: {kind: convolution, kernel: mexican}
  total: {kind: sum}
  gated: {kind: product}
  coarse: {kind: resize, shape: [5]}
  action: {kind: output_port, shape: [60]}
  squash: {kind: transfer_function, sigmoid: {kind: exp, beta: 2}}
  mirror: {kind: flip, flipped: true}
  bar: {kind: box_input, shape: [60], widths: 10, left_bounds: 25, amplitude: 0.5}
  window: {kind: matrix_slice, lower: [10], upper: [30]}
  above: {kind: threshold, lower: 0.5}
  unit: {kind: normalization}
  centred: {kind: remove_mean}
  entries: {kind: const_vector, values: [0.2, 0.4, 0.6, 0.8, 1.0]}
  template: {kind: spatial_template, shape: [60, 40], mu_theta: 0.5, sigma_theta: 0.5, mu_r: 2, sigma_r: 2}
  where: {kind: space_to_rate_code, size: 60, tau: 50 ms, lower: 0, upper: 59}
  pair: {kind: scalars_to_vector, size: 2}
  bins: {kind: rate_to_space_code, bins: 4, lower: 0, upper: 1}
  ratio: {kind: scalar_division}
couplings:
  - {from: stimulus, to: perception}
  - {from: perception, to: memory}
  - {from: memory, to: perception, gain: -2}
  - {from: cos, to: memory, slot: gate}
  - {from: boost, to: intention}
  - {from: go, to: intention, gain: 3}
  - {from: intention, to: slow, slot: active}
  - {from: cos, to: slow, slot: threshold}
  - {from: intention, to: ramp, slot: ready}
  - {from: cos, to: ramp, slot: stop}
  - {from: ramp, to: perception}
  - {from: slow, to: space}
  - {from: scene, to: space}
  - {from: space, to: perception, kernel: local, projection: {mapping: [0, drop], compression: max}, gain: 2}
  - {from: perception, to: peak}
  - {from: peak, to: cos, gain: 4}
  - {from: intention, to: cos, output: activation, gain: -0.5}
  - {from: stimulus, to: smooth}
  - {from: perception, to: total, kernel: mexican}
  - {from: smooth, to: total}
  - {from: total, to: gated}
  - {from: intention, to: gated}
  - {from: gated, to: action}
  - {from: perception, to: coarse}
  - {from: coarse, to: amplify}
  - {from: amplify, to: pre}
  - {from: pre, to: weights, slot: pre}
  - {from: perception, to: weights, slot: post}
  - {from: cos, to: weights, slot: gate}
  - {from: weights, to: perception, output: to_post, gain: 0.5}
  - {from: perception, to: squash}
  - {from: squash, to: mirror}
  - {from: mirror, to: perception, gain: 0.1}
  - {from: bar, to: perception}
  - {from: perception, to: window}
  - {from: window, to: above}
  - {from: above, to: unit}
  - {from: unit, to: centred}
  - {from: centred, to: cos, projection: {mapping: [drop], compression: max}}
  - {from: entries, to: pre}
  - {from: template, to: space, gain: 0.5}
  - {from: perception, to: where}
  - {from: where, to: pair}
  - {from: intention, to: pair, slot: scalar_1}
  - {from: pair, to: bins}
  - {from: bins, to: cos, projection: {mapping: [drop, drop], compression: max}, gain: 0.1}
  - {from: perception, to: ratio}
  - {from: boost, to: ratio, slot: divisor}
  - {from: ratio, to: action}
