# The curiosity architecture of Houbre & Pieters, "Dynamic Neural Curiosity Enhances Learning
# Flexibility for Autonomous Goal Discovery" (../shared/paper/curiosity-paper.tex), as dfc modules.
# Numbers the paper leaves out come from its Cedar file mid.json (cedar-semantics.md §4); every departure
# from the paper or from mid.json is listed, with its reason, in docs/architecture.md.
#
#   dfc run architectures/curiosity/curiosity.yaml --world panda --object cube \
#       --preset architectures/curiosity/presets/baseline.yaml --duration 600s --record run.h5
name: curiosity
description: Curiosity, habituation and persistence around a Locus Coeruleus model (Houbre & Pieters).
dt: 20 ms                   # the fixed step of mid.json's triggers (its `real deltaT` mode was wall-clock)
seed: 1
elements:
  # ---- what the robot adapter provides
  visible_objects: {kind: input_port, shape: [100], description: "object colours in view: bumps at 24 (cube), 55 (cylinder), 80 (ball)"}
  object_position: {kind: input_port, shape: [100, 100], description: "the selected object's position in the workspace (rows y, columns x)"}
  goal_perceived: {kind: input_port, shape: [100, 100], description: "goals seen at the end of an action (rows goal angle, columns colour)"}
  end_of_action: {kind: input_port, description: 1 for 1 s when an action is over}
  ee_moving: {kind: input_port, description: 1 while the arm executes an action}
  error: {kind: input_port, shape: [100, 100], description: "the new forward-model error of the current goal, as a bump"}
  error_time: {kind: input_port, description: "the time trigger, 1 while a new error is delivered"}
  dmp_created: {kind: input_port, shape: [20], description: one-hot pulse when the controller creates a DMP for a new goal}
  # ---- manual controls of mid.json (ROS topics there), 0 unless a schedule sets them
  reset: {kind: input_port, description: "clears the working memories (/architecture/reset_sim)"}
  unstuck: {kind: input_port, description: "resets the LC selection (/architecture/unstuck)"}
  block_perception: {kind: input_port, description: "blocks object and goal perception (/architecture/perception)"}
  inhibit_action: {kind: input_port, description: "inhibits pose generation (/architecture/action)"}

  reset_node:
    kind: field
    description: reset node (mid.json root `reset`)
    tau: 100 ms
    resting_level: -0.8
    lateral: {kind: gauss, sigma: 3}
    noise: 0.1

  # ---- what the robot adapter reads
  motor_command: {kind: output_port, shape: [100, 100], description: the pose from action formation (the motor NF)}
  explore: {kind: output_port, description: the LC explore node}
  exploit: {kind: output_port, description: the LC exploit node}
  object_decision: {kind: output_port, shape: [100], description: the colour to act on (selects the object position)}
  current_goal: {kind: output_port, shape: [100, 100], description: the goal being learned}
  selected_dmp: {kind: output_port, shape: [20], description: the DMP neurons}
  lc_boost: {kind: output_port, description: the LC slow boost}
  action_boost: {kind: output_port, description: the action slow boost}

modules:
  perception: {file: modules/perception.yaml}
  habituation: {file: modules/habituation.yaml}
  locus_coeruleus: {file: modules/locus_coeruleus.yaml}
  action: {file: modules/action.yaml}
  persistence: {file: modules/persistence.yaml}
  error: {file: modules/error.yaml}
  learning_progress: {file: modules/learning_progress.yaml}
  goals: {file: modules/goals.yaml}

couplings:
  - {from: reset, to: reset_node}
  # perception
  - {from: goal_perceived, to: perception.goal_perceived}
  - {from: locus_coeruleus.exploit, to: perception.exploit}
  - {from: block_perception, to: perception.block}
  - {from: reset_node, to: perception.reset}
  # habituation
  - {from: visible_objects, to: habituation.visible_objects}
  - {from: perception.transient_goal, to: habituation.transient_goal}
  - {from: locus_coeruleus.explore, to: habituation.explore}
  - {from: end_of_action, to: habituation.end_of_action}
  - {from: block_perception, to: habituation.block}
  # locus coeruleus
  - {from: habituation.object_selection, to: locus_coeruleus.object_selection}
  - {from: error.errors, to: locus_coeruleus.errors}
  - {from: learning_progress.learning_progress, to: locus_coeruleus.learning_progress}
  - {from: persistence.attempts, to: locus_coeruleus.attempts}
  - {from: persistence.force, to: locus_coeruleus.force}
  - {from: unstuck, to: locus_coeruleus.unstuck}
  # persistence
  - {from: locus_coeruleus.phasic_goal, to: persistence.phasic_goal}
  - {from: error.local_error, to: persistence.local_error}
  - {from: end_of_action, to: persistence.end_of_action}
  # error
  - {from: error, to: error.error}
  - {from: error_time, to: error.time_node}
  - {from: end_of_action, to: error.end_of_action}
  - {from: locus_coeruleus.phasic_goal, to: error.phasic_goal}
  # learning progress
  - {from: error.updated_error, to: learning_progress.updated_error}
  - {from: error.previous_error, to: learning_progress.previous_error}
  - {from: error_time, to: learning_progress.time_node}
  - {from: error.current_goal, to: learning_progress.current_goal}
  - {from: error.current_goal_inhibition, to: learning_progress.current_goal_inhibition}
  - {from: error.lp_gate, to: learning_progress.lp_gate}
  # goals
  - {from: perception.transient_goal, to: goals.transient_goal}
  - {from: locus_coeruleus.tonic_column, to: goals.tonic_column}
  - {from: locus_coeruleus.phasic_goal, to: goals.phasic_goal}
  - {from: locus_coeruleus.explore, to: goals.explore}
  - {from: dmp_created, to: goals.dmp_created}
  # action
  - {from: object_position, to: action.object_position}
  - {from: locus_coeruleus.explore, to: action.explore}
  - {from: goals.goal_focus, to: action.goal_focus}
  - {from: perception.transient_goal, to: action.transient_goal}
  - {from: persistence.force, to: action.force}
  - {from: ee_moving, to: action.ee_moving}
  - {from: reset_node, to: action.reset}
  - {from: inhibit_action, to: action.inhibit}
  # to the adapter
  - {from: action.motor_command, to: motor_command}
  - {from: locus_coeruleus.explore, to: explore}
  - {from: locus_coeruleus.exploit, to: exploit}
  - {from: locus_coeruleus.object_decision, to: object_decision}
  - {from: error.current_goal, to: current_goal}
  - {from: goals.dmp, to: selected_dmp}
  - {from: locus_coeruleus.boost, to: lc_boost}
  - {from: action.boost, to: action_boost}
