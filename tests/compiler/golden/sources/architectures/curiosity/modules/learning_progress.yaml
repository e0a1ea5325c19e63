# Learning progress (paper, section "Curiosity / Learning progress component"; mid.json group `LP`).
# While the time node is on, the rise node fires if the updated error exceeds the previous one by more
# than 0.025 and the low node if it is lower by more than 0.025 (resting level -1.025 + time node 1).
# The low node lets the variation NF form a peak at the current goal, which builds the compute LP MT;
# the rise node suppresses it, and the LP of the current goal decays. The LP MT holds every goal's LP.
description: Learning progress of every goal, from the change of the current goal's error.
parameters:
  lp_tau_build: 2000 ms     # compute LP MT tau+ (baseline)
  lp_tau_decay: 2000 ms     # compute LP MT tau-
  filter_gain: 1.0          # filter NF -> compute LP MT (mid.json 1.007)
  noise: 0.1
kernels:
  g3: {kind: gauss, sigma: 3}
elements:
  updated_error: {kind: input_port, description: the current goal's new error}
  previous_error: {kind: input_port, description: the current goal's error before the update}
  time_node: {kind: input_port, description: 1 while a new error is delivered}
  current_goal: {kind: input_port, shape: [100, 100], description: the current goal NF's output}
  current_goal_inhibition: {kind: input_port, shape: [100, 100], description: inhibition at the current goal}
  lp_gate: {kind: input_port, description: gate of the LP MT}

  rise_node:
    kind: field
    description: rise node, the error went up by more than 0.025 (mid.json `rise`)
    tau: 100 ms
    resting_level: -1.025
    sigmoid: {kind: heaviside}
    lateral: g3
    noise: ${noise}
  low_node:
    kind: field
    description: low node, the error went down by more than 0.025 (mid.json `low`)
    tau: 100 ms
    resting_level: -1.025
    sigmoid: {kind: heaviside}
    lateral: g3
    noise: ${noise}
  variation_nf:
    kind: field
    description: variation NF, a peak at the current goal when its error fell (mid.json `Neural Field 10`)
    shape: [100, 100]
    tau: 100 ms
    resting_level: -1.8
    lateral: g3
    global_inhibition: -0.01
    noise: ${noise}
  filter_nf:
    kind: memory_trace
    description: filter NF, every goal's LP except the current goal's (mid.json `filtered LP`)
    shape: [100, 100]
    tau_build: 100 ms
    tau_decay: 1000 ms
    sigmoid: {kind: abs, beta: 100}
    gate_threshold: 0.1
  compute_lp_mt:
    kind: memory_trace
    description: compute LP MT, where the current goal's LP is computed (mid.json `freshLP`)
    shape: [100, 100]
    tau_build: ${lp_tau_build}
    tau_decay: ${lp_tau_decay}
    sigmoid: {kind: heaviside}
    gate_threshold: 0.1
  lp_mt:
    kind: memory_trace
    description: LP MT, the learning progress of every goal (mid.json `LearningP`)
    shape: [100, 100]
    tau_build: 100 ms
    tau_decay: 200 ms
    sigmoid: {kind: abs, beta: 1000}

  learning_progress: {kind: output_port, shape: [100, 100], description: the LP MT}

couplings:
  - {from: updated_error, to: rise_node}
  - {from: time_node, to: rise_node}
  - {from: previous_error, to: rise_node, gain: -1}            # Static Gain 16
  - {from: previous_error, to: low_node}
  - {from: updated_error, to: low_node, gain: -1}              # Static Gain 15
  - {from: time_node, to: low_node}
  - {from: current_goal, to: variation_nf, gain: 1.3}          # IM update 2/Static Gain 19
  - {from: rise_node, to: variation_nf, gain: -2}              # Static Gain 20
  - {from: low_node, to: variation_nf}
  - {from: current_goal_inhibition, to: filter_nf}
  - {from: lp_mt, to: filter_nf, description: "summed as the paper's filter needs (the plugin ignores this input)"}
  - {from: variation_nf, to: compute_lp_mt, kernel: {kind: gauss, amplitude: 1.4, sigma: 1.5}}   # Convolution 2
  - {from: filter_nf, to: compute_lp_mt, gain: "${filter_gain}"}   # mid.json Static Gain 28 is 1.007 (see error.yaml)
  - {from: time_node, to: compute_lp_mt, slot: gate}
  - {from: compute_lp_mt, to: lp_mt}
  - {from: lp_gate, to: lp_mt, slot: gate}
  - {from: lp_mt, to: learning_progress}
