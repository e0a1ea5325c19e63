# Error (paper, section "Curiosity / Error module"; mid.json group `IM update 2`). The world delivers the
# forward-model error of the current goal as a bump (height = error) for 1 s, with the time node on.
# The goal error MT takes it, together with every other goal's error from the filter MT (the errors MT
# with the current goal inhibited); at the end of the action the errors MT copies that map. While the time
# node is on, the local goal NF holds the current goal's error before the update and the updated error
# NF the new one, for the learning-progress module. Error fields use ReLU outputs (their value matters).
description: Errors of all goals, the current goal's error before and after an update.
parameters:
  inhibition_sigma: 3     # sigma of the current goal's inhibition in the filter MT (mid.json `Convolution`)
  filter_gain: 1.0        # filter MT -> goal error MT (mid.json 1.06; see docs/architecture.md)
  noise: 0.1
kernels:
  g2_small: {kind: gauss, amplitude: 0.4, sigma: 2}
elements:
  error: {kind: input_port, shape: [100, 100], description: the forward-model error bump of the current goal (Error Subscriber)}
  time_node: {kind: input_port, description: "time node: 1 while a new error is delivered (mid.json `Time_LP`, /intrinsic/updating_lp)"}
  end_of_action: {kind: input_port, description: 1 for 1 s at the end of each action (mid.json `Ros Bool 2`)}
  phasic_goal: {kind: input_port, shape: [100, 100], description: the LC's selected goal}

  current_goal_nf:
    kind: field
    description: current goal NF, the goal being learned (mid.json `fresh goal WM`)
    shape: [100, 100]
    tau: 100 ms
    resting_level: -0.5
    lateral: {kind: gauss, amplitude: 1.1, sigma: 3}
    global_inhibition: -0.01
    noise: ${noise}
  filter_mt:
    kind: memory_trace
    description: filter MT, every goal's error except the current goal's (mid.json `filtered`)
    shape: [100, 100]
    tau_build: 100 ms
    tau_decay: 1000 ms
    sigmoid: {kind: abs, beta: 100}
    gate_threshold: 0.1
  compute_error:
    kind: sum
    description: the new error of the current goal plus the other goals' errors (the paper's compute error)
    shape: [100, 100]
  goal_error_mt:
    kind: memory_trace
    description: goal error MT, updated while the time node is on (mid.json `fresh update`)
    shape: [100, 100]
    tau_build: 800 ms
    tau_decay: 1000 ms
    sigmoid: {kind: heaviside}
    gate_threshold: 0.1
  errors_mt:
    kind: memory_trace
    description: errors MT, every goal's error, updated at the end of an action (mid.json `IMs`)
    shape: [100, 100]
    tau_build: 100 ms
    tau_decay: 200 ms
    sigmoid: {kind: abs, beta: 1000}
  local_error_nf:
    kind: field
    description: local error NF, the current goal's error (mid.json `local ERROR continu`)
    shape: [100, 100]
    tau: 100 ms
    resting_level: -1
    sigmoid: {kind: relu}
    lateral: g2_small
    global_inhibition: -0.01
    noise: ${noise}
  local_goal_nf:
    kind: field
    description: local goal NF, the current goal's error before the update (mid.json `local LP goal`)
    shape: [100, 100]
    tau: 100 ms
    resting_level: -2
    sigmoid: {kind: relu}
    lateral: g2_small
    global_inhibition: -0.01
    noise: ${noise}
  updated_error_nf:
    kind: field
    description: updated error NF, the current goal's new error (mid.json `freshgoalLP`)
    shape: [100, 100]
    tau: 100 ms
    resting_level: -2
    sigmoid: {kind: relu}
    lateral: g2_small
    global_inhibition: -0.01
    noise: ${noise}
  lp_update_node:
    kind: field
    description: on while a goal is current and no error is arriving; gates the LP MT (mid.json `node 6`)
    tau: 100 ms
    resting_level: -0.8
    lateral: {kind: gauss, sigma: 3}
    noise: ${noise}

  errors: {kind: output_port, shape: [100, 100], description: the errors MT}
  local_error: {kind: output_port, shape: [100, 100], description: the local error NF's output}
  current_goal: {kind: output_port, shape: [100, 100], description: the current goal NF's output}
  current_goal_inhibition: {kind: output_port, shape: [100, 100], description: -3.1 x gauss(3) of the current goal (mid.json `Convolution` + `Static Gain 7`)}
  previous_error: {kind: output_port, description: the largest value of the local goal NF (mid.json `Projection 3`)}
  updated_error: {kind: output_port, description: the largest value of the updated error NF (mid.json `Projection 6`)}
  lp_gate: {kind: output_port, description: the LP update node}

couplings:
  - {from: phasic_goal, to: current_goal_nf, gain: 3}                                            # Static Gain 9
  - {from: errors_mt, to: filter_mt}
  - {from: current_goal_nf, to: filter_mt, kernel: {kind: gauss, amplitude: 3.1, sigma: "${inhibition_sigma}"}, gain: -1,
     description: "inhibition of the current goal (mid.json's plugin ignores this input; the paper needs it)"}
  - {from: error, to: compute_error}
  - {from: filter_mt, to: compute_error, gain: "${filter_gain}",
     description: "mid.json Static Gain 18 is 1.06; with this input summed that raises a stored error by ~1.9 points (4.6 % relative to gain 1) per update"}
  - {from: compute_error, to: goal_error_mt}
  - {from: time_node, to: goal_error_mt, slot: gate}
  - {from: goal_error_mt, to: errors_mt}
  - {from: end_of_action, to: errors_mt, slot: gate}
  - {from: errors_mt, to: local_error_nf}
  - {from: current_goal_nf, to: local_error_nf}
  - {from: errors_mt, to: local_goal_nf}
  - {from: time_node, to: local_goal_nf}
  - {from: current_goal_nf, to: local_goal_nf}
  - {from: time_node, to: updated_error_nf}
  - {from: current_goal_nf, to: updated_error_nf}
  - {from: goal_error_mt, to: updated_error_nf}
  - {from: current_goal_nf, to: lp_update_node, projection: {mapping: [drop, drop], compression: max}}  # Projection 19
  - {from: time_node, to: lp_update_node, gain: -2}                                               # Static Gain 17
  - {from: errors_mt, to: errors}
  - {from: local_error_nf, to: local_error}
  - {from: current_goal_nf, to: current_goal}
  - {from: current_goal_nf, to: current_goal_inhibition, kernel: {kind: gauss, amplitude: 3.1, sigma: "${inhibition_sigma}"}, gain: -1}
  - {from: local_goal_nf, to: previous_error, projection: {mapping: [drop, drop], compression: max}}
  - {from: updated_error_nf, to: updated_error, projection: {mapping: [drop, drop], compression: max}}
  - {from: lp_update_node, to: lp_gate}
