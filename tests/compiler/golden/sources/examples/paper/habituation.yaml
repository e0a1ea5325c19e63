# Reproduction of the paper's Fig. "Simulation of the habituation module" (appendix "Simulation of
# Habituation"): the habituation module alone, driven by a schedule (objects in view, the explore node,
# end-of-action pulses, new goals). Three conditions, one schedule each:
#   dfc run examples/paper/habituation.yaml --inputs examples/paper/schedules/habituation_cube.yaml --duration 90s --record cube.h5
#   ... habituation_new_goal.yaml, habituation_cube_ball.yaml;  figure: python examples/paper/figures.py habituation
name: habituation_harness
description: The curiosity architecture's habituation module, driven by a schedule.
dt: 20 ms
seed: 2
elements:
  visible_objects: {kind: input_port, shape: [100], description: bumps at the colours in view}
  new_goal: {kind: input_port, shape: [100, 100], description: the new-goal signal (goal x colour)}
  explore: {kind: input_port, description: the LC explore node}
  end_of_action: {kind: input_port, description: end-of-action pulses}
  block: {kind: input_port}
modules:
  habituation: {file: ../../architectures/curiosity/modules/habituation.yaml}
couplings:
  - {from: visible_objects, to: habituation.visible_objects}
  - {from: new_goal, to: habituation.transient_goal}
  - {from: explore, to: habituation.explore}
  - {from: end_of_action, to: habituation.end_of_action}
  - {from: block, to: habituation.block}
