# Locus coeruleus (paper, sections "Locus Coeruleus" and "Tonic and phasic activation"; mid.json group
# `Core`). A slow boost raises the resting level of the tonic NF (object colours, fed by object
# selection) and the phasic NF (goals, fed by errors and learning progress) until one of them forms a
# peak (the stop node then holds the boost). A tonic peak means explore (the explore node), a phasic peak
# exploit the selected goal (the exploit node). The active node keeps the boost going; the persistence
# module's force cuts it, which resets the boost and lets the LC select again.
description: Tonic/phasic LC with the slow boost that selects between exploring and exploiting.
parameters:
  tonic_resting_level: -1.0     # from the paper's 0.05 criterion (it states -2; mid.json -1.1); -1.035 is where the measured LC race puts 0.05 (a proposal): docs/architecture.md §4 item 1
  phasic_resting_level: -1.05   # paper: "phasic NF -1.05" (mid.json: -1)
  error_gain: 0.4               # errors MT -> phasic NF, "about 30 percent of the errors" (mid.json Static Gain 31)
  lp_gain: 1.8                  # learning progress -> phasic NF (mid.json Static Gain 21)
  attempts_gain: -0.4           # attempts MT -> phasic NF, the error inhibition (mid.json persistence/Static Gain 4)
  boost_rate: 0.35 /s           # IterativeBoost Boost Step 0.007 per 20 ms tick (mid.json `Iterative Boost`)
  boost_limit: 3                # IterativeBoost Boost Limit
  noise: 0.1
kernels:
  g3: {kind: gauss, sigma: 3}
elements:
  object_selection: {kind: input_port, shape: [100], description: the habituation module's selected colour}
  errors: {kind: input_port, shape: [100, 100], description: the errors MT (error of every discovered goal)}
  learning_progress: {kind: input_port, shape: [100, 100], description: the LP MT (learning progress of every goal)}
  attempts: {kind: input_port, shape: [100, 100], description: the attempts MT of the persistence module}
  force: {kind: input_port, description: the force MT of the persistence module}
  unstuck: {kind: input_port, description: "manual reset of the selection (mid.json `Ros Float 3`, /architecture/unstuck)"}

  tonic_nf:
    kind: field
    description: tonic NF over object colour (mid.json `decision   tonic`)
    shape: [100]
    tau: 100 ms
    resting_level: ${tonic_resting_level}
    sigmoid: {kind: heaviside}
    lateral: g3
    global_inhibition: -0.01
    noise: ${noise}
  phasic_nf:
    kind: field
    description: phasic NF over goals (mid.json `decision  phasic`)
    shape: [100, 100]
    tau: 100 ms
    resting_level: ${phasic_resting_level}
    sigmoid: {kind: heaviside}
    lateral: g3
    global_inhibition: -0.01
    noise: ${noise}
  core_nf:
    kind: field
    description: cumulative error and learning progress, keeps the active node on (mid.json `core`)
    shape: [100, 100]
    tau: 100 ms
    resting_level: -1
    sigmoid: {kind: exp, beta: 1}
    lateral: g3
    global_inhibition: -0.001
  active_node:
    kind: field
    description: active node, feeds the slow boost (mid.json `activation`)
    tau: 100 ms
    resting_level: -0.3
    lateral: g3
    noise: ${noise}
  stop_node: {kind: field, description: "a peak in the tonic or phasic NF: holds the boost (mid.json `stop`)", tau: 100 ms, resting_level: -0.8, lateral: g3, noise: "${noise}"}
  explore_node: {kind: field, description: "explore: a tonic peak (mid.json `explore`)", tau: 100 ms, resting_level: -0.8, lateral: g3, noise: "${noise}"}
  exploit_node: {kind: field, description: "exploit: a phasic peak (mid.json `exploit`)", tau: 100 ms, resting_level: -0.8, lateral: g3, noise: "${noise}"}
  object_decision_nf:
    kind: field
    description: object decision NF, the colour to explore or learn on (mid.json `object     decision`)
    shape: [100]
    tau: 100 ms
    resting_level: -0.8
    sigmoid: {kind: heaviside}
    lateral: g3
    global_inhibition: -0.01
    noise: ${noise}
  slow_boost:
    kind: iterative_boost
    description: the slow boost of the tonic and phasic NFs (mid.json `Iterative Boost`; see docs/architecture.md)
    rate: ${boost_rate}
    limit: ${boost_limit}

  explore: {kind: output_port, description: the explore node's output}
  exploit: {kind: output_port, description: the exploit node's output}
  phasic_goal: {kind: output_port, shape: [100, 100], description: "the selected goal, 3 x gauss(2) of the phasic NF (mid.json `Convolution 2`)"}
  tonic_column: {kind: output_port, shape: [100, 100], description: the tonic colour along every goal row (mid.json `Convolution 14` + `Projection 16`)}
  object_decision: {kind: output_port, shape: [100], description: "3.5 x gauss(4) of the object decision NF (mid.json `Convolution 22`), read by the world"}
  boost: {kind: output_port, description: the slow boost's value}

couplings:
  - {from: slow_boost, to: tonic_nf}
  - {from: slow_boost, to: phasic_nf}
  - {from: exploit_node, to: tonic_nf, gain: -1}                                            # Static Gain 34
  - {from: object_selection, to: tonic_nf, kernel: {kind: gauss, amplitude: 1.5, sigma: 2}}  # Habbit/Convolution 7
  - {from: errors, to: phasic_nf, gain: "${error_gain}"}
  - {from: learning_progress, to: phasic_nf, gain: "${lp_gain}"}
  - {from: attempts, to: phasic_nf, gain: "${attempts_gain}", description: error inhibition}
  - {from: explore_node, to: phasic_nf, gain: -1}                                           # Static Gain 11
  - {from: unstuck, to: phasic_nf, gain: -5}                                                # Static Gain 24
  - {from: errors, to: core_nf}
  - {from: learning_progress, to: core_nf}
  - {from: core_nf, to: active_node, projection: {mapping: [drop, drop], compression: max}, gain: 4}   # Projection 15, Static Gain 30
  - {from: object_selection, to: active_node, projection: {mapping: [drop], compression: max}}         # Habbit/Projection 3
  - {from: force, to: active_node, gain: -2}                                                # persistence/Static Gain 16
  - {from: unstuck, to: active_node, gain: -5}                                              # Static Gain 24
  - {from: phasic_nf, to: stop_node, projection: {mapping: [drop, drop], compression: max}}  # Projection
  - {from: tonic_nf, to: stop_node, projection: {mapping: [drop], compression: max}}         # Projection 17
  - {from: tonic_nf, to: explore_node, projection: {mapping: [drop], compression: max}}      # Projection 14
  - {from: phasic_nf, to: exploit_node, projection: {mapping: [drop, drop], compression: max}}  # Projection 11
  - {from: tonic_nf, to: object_decision_nf}
  - {from: phasic_nf, to: object_decision_nf, projection: {mapping: [drop, 0], compression: max}}  # Projection 18
  - {from: active_node, to: slow_boost, slot: ready}
  - {from: stop_node, to: slow_boost, slot: stop}
  - {from: explore_node, to: explore}
  - {from: exploit_node, to: exploit}
  - {from: phasic_nf, to: phasic_goal, kernel: {kind: gauss, amplitude: 3, sigma: 2}}
  - {from: tonic_nf, to: tonic_column, kernel: g3, projection: {mapping: [1]}}
  - {from: object_decision_nf, to: object_decision, kernel: {kind: gauss, amplitude: 3.5, sigma: 4}}
  - {from: slow_boost, to: boost}
