# Action (paper, section "Action and Persistence" and appendix "Dynamic Field Theory"; mid.json group
# `action`). The selected object's position (2-D workspace, rows = y, columns = x) is convolved with a
# Mexican hat (c_exc 3.5, sigma 2; c_inh -4, sigma 9) and used as inhibition of the action formation NF,
# which therefore favours poses around the object. A slow boost raises action formation until a pose
# peak forms; the motor NF carries it to the world. The IOR working memory keeps the poses generated and,
# through its memory trace, inhibits them: no pose is chosen twice (inhibition of return). The robot
# controller turns two poses into a push while exploring and one into a DMP movement while exploiting.
description: Pose generation around the object with a slow boost and inhibition of return.
parameters:
  object_gain: 3.4          # object position -> position object NF (mid.json Static Gain 5)
  hat_gain: -1.3            # Mexican hat of the object -> action formation (mid.json Static Gain 8)
  boost_rate: 0.25 /s       # IterativeBoost 2: Boost Step 0.005 per 20 ms tick
  boost_limit: 5
  noise: 0.1
kernels:
  g3: {kind: gauss, sigma: 3}
  mexican_hat:
    kind: dog
    excitatory: {amplitude: 3.5, sigma: 2}   # c_exc, sigma_exc (paper, appendix)
    inhibitory: {amplitude: -4, sigma: 9}    # c_inh, sigma_inh
elements:
  object_position: {kind: input_port, shape: [100, 100], description: bump at the selected object's workspace position (Pos To Field)}
  explore: {kind: input_port, description: the LC explore node}
  goal_focus: {kind: input_port, shape: [100, 100], description: the goal focus NF (a goal to act on)}
  transient_goal: {kind: input_port, shape: [100, 100], description: the new-goal signal}
  force: {kind: input_port, description: the persistence force MT}
  ee_moving: {kind: input_port, description: 1 while the arm executes an action}
  reset: {kind: input_port, description: the reset node}
  inhibit: {kind: input_port, description: "manual action inhibition (mid.json `Ros Float 4`, /architecture/action)"}

  position_object_nf:
    kind: field
    description: position object NF (mid.json `Neural Field 4`)
    shape: [100, 100]
    tau: 100 ms
    resting_level: -0.7
    lateral: {kind: gauss, amplitude: 1.9, sigma: 5}
    global_inhibition: -0.01
    noise: ${noise}
  action_formation_nf:
    kind: field
    description: action formation NF (mid.json `action formation`)
    shape: [100, 100]
    tau: 100 ms
    resting_level: -0.7
    lateral: {kind: gauss, sigma: 2.5}
    global_inhibition: -0.01
    noise: ${noise}
  motor_nf:
    kind: field
    description: the pose sent to the robot (mid.json `Neural Field 5`)
    shape: [100, 100]
    tau: 100 ms
    resting_level: -0.7
    lateral: g3
    global_inhibition: -0.01    # Neural Field 5
    noise: ${noise}
  ior_wm_nf:
    kind: field
    description: IOR working memory of the poses generated (mid.json `Neural Field 6`)
    shape: [100, 100]
    tau: 100 ms
    resting_level: -0.8
    lateral:
      - {kind: gauss, amplitude: 6.5, sigma: 1}
      - {kind: gauss, amplitude: -5.2, sigma: 2}
    global_inhibition: -0.01
    noise: ${noise}
  ior_mt:
    kind: memory_trace
    description: memory trace of the IOR working memory, inhibits used poses (mid.json `Preshape 2`)
    shape: [100, 100]
    tau_build: 2000 ms
    tau_decay: 200 ms
    sigmoid: {kind: abs, beta: 1000, threshold: 0.5}
  ior_gate_node:
    kind: field
    description: opens the IOR memory trace (mid.json `node 3`)
    tau: 100 ms
    resting_level: -0.8
    lateral: g3
    noise: ${noise}
  peak_node:
    kind: field
    description: "a pose peak exists: holds the action boost (mid.json `node`)"
    tau: 100 ms
    resting_level: -0.8
    lateral: g3
    noise: ${noise}
  signal_action_node:
    kind: field
    description: signal action node, asks for a new pose (mid.json `signal action`)
    tau: 100 ms
    resting_level: -1
    lateral: {kind: box, width: 1}         # self-excitation 1 (cedar-semantics.md §2.1)
    global_inhibition: -0.01
    noise: ${noise}
  motion_mt:
    kind: memory_trace
    description: a pose was sent; inhibits the signal action node for a while (mid.json `transcient`)
    tau_build: 150 ms
    tau_decay: 2000 ms
    sigmoid: {kind: abs, beta: 1000, threshold: 0.5}
  new_goal_mt:
    kind: memory_trace
    description: a new goal was seen; clears the IOR memory (mid.json `transcient IOR explor`)
    tau_build: 100 ms
    tau_decay: 4000 ms
    sigmoid: {kind: heaviside, threshold: 0.5}
  action_boost:
    kind: iterative_boost
    description: slow boost of action formation (mid.json `Iterative Boost 2`)
    rate: ${boost_rate}
    limit: ${boost_limit}

  motor_command: {kind: output_port, shape: [100, 100], description: "1.9 x gauss(2) of the motor NF (mid.json `Convolution 9`), read by the world"}
  boost: {kind: output_port, description: the action boost's value}

couplings:
  - {from: object_position, to: position_object_nf, gain: "${object_gain}"}
  - {from: position_object_nf, to: action_formation_nf, kernel: mexican_hat, gain: "${hat_gain}", description: "s(x, y) = -a_s k(x, y): poses around the object"}
  - {from: action_boost, to: action_formation_nf}
  - {from: ior_mt, to: action_formation_nf, kernel: {kind: gauss, amplitude: 2, sigma: 4}, gain: -1}   # Static Gain 3, Convolution 10
  - {from: action_formation_nf, to: motor_nf, kernel: {kind: gauss, amplitude: 1.7, sigma: 2.5}}       # Convolution 8
  - {from: action_formation_nf, to: ior_wm_nf, kernel: {kind: gauss, amplitude: 3, sigma: 3}}          # Convolution 11
  - {from: force, to: ior_wm_nf, gain: -2}                                                              # persistence/Static Gain 16
  - {from: new_goal_mt, to: ior_wm_nf, gain: -1}                                                        # Static Gain 22
  - {from: reset, to: ior_wm_nf, gain: -4}                                                              # Static Gain 23
  - {from: ior_wm_nf, to: ior_mt, kernel: {kind: gauss, amplitude: 2, sigma: 2}}                        # Convolution 15
  - {from: ior_gate_node, to: ior_mt, slot: gate}
  - {from: force, to: ior_gate_node, gain: -2}
  - {from: action_formation_nf, to: ior_gate_node, projection: {mapping: [drop, drop], compression: max}}  # Projection 9
  - {from: new_goal_mt, to: ior_gate_node, gain: 3.5}                                                   # Static Gain 10
  - {from: action_formation_nf, to: peak_node, projection: {mapping: [drop, drop], compression: max}}   # Projection 8
  - {from: explore, to: signal_action_node}
  - {from: motion_mt, to: signal_action_node, gain: -1}                                                 # Static Gain 2
  - {from: ee_moving, to: signal_action_node, gain: -2}                                                 # Static Gain 27
  - {from: inhibit, to: signal_action_node, gain: -3}                                                   # Static Gain 32
  - {from: goal_focus, to: signal_action_node, projection: {mapping: [drop, drop], compression: max}}   # perceptions/Projection 2
  - {from: motor_nf, to: motion_mt, projection: {mapping: [drop, drop], compression: max}}              # Projection 7
  - {from: transient_goal, to: new_goal_mt, projection: {mapping: [drop, drop], compression: max}}      # perceptions/Projection 4
  - {from: signal_action_node, to: action_boost, slot: ready}
  - {from: peak_node, to: action_boost, slot: stop}
  - {from: motor_nf, to: motor_command, kernel: {kind: gauss, amplitude: 1.9, sigma: 2}}
  - {from: action_boost, to: boost}
