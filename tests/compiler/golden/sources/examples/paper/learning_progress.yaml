# Reproduction of the learning-progress component (paper, "Learning progress component"): the error and
# learning-progress modules with a fixed current goal, driven by a schedule of error updates. The rise
# and low nodes fire only when the updated error differs from the previous one by more than 0.025.
#   dfc run examples/paper/learning_progress.yaml --inputs examples/paper/schedules/learning_progress.yaml --duration 80s --record lp.h5
name: learning_progress_harness
description: Error and learning-progress modules with a scheduled current goal and scheduled errors.
dt: 20 ms
seed: 3
parameters:
  inhibition_sigma: 3
elements:
  error: {kind: input_port, shape: [100, 100], description: error bumps}
  time_node: {kind: input_port, description: 1 while an error is delivered}
  end_of_action: {kind: input_port}
  current_goal: {kind: input_port, shape: [100, 100], description: the goal being learned (stands for the LC's selection)}
modules:
  error_module: {file: ../../architectures/curiosity/modules/error.yaml, parameters: {inhibition_sigma: "${inhibition_sigma}"}}
  lp: {file: ../../architectures/curiosity/modules/learning_progress.yaml}
couplings:
  - {from: error, to: error_module.error}
  - {from: time_node, to: error_module.time_node}
  - {from: end_of_action, to: error_module.end_of_action}
  - {from: current_goal, to: error_module.phasic_goal}
  - {from: error_module.updated_error, to: lp.updated_error}
  - {from: error_module.previous_error, to: lp.previous_error}
  - {from: time_node, to: lp.time_node}
  - {from: error_module.current_goal, to: lp.current_goal}
  - {from: error_module.current_goal_inhibition, to: lp.current_goal_inhibition}
  - {from: error_module.lp_gate, to: lp.lp_gate}
