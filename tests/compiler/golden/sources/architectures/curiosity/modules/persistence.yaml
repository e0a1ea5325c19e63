# Persistence (paper, section "Action and Persistence" and appendix "Persistence in the Locus
# Coeruleus"; mid.json group `Locus coerulus/persistence`). Each trial on the current goal builds the
# transient action MT (slow build-up, fast decay); when it overcomes the inhibition by the current goal's
# error, the threshold node fires, the force MT (fast build-up, long decay) cuts the LC's active node and
# the inhibition of return, and the attempts MT records the goal's error as inhibition of the phasic NF.
description: Trials on the current goal, the persistence threshold and the error inhibition.
parameters:
  transient_tau_build: 4500 ms   # transient action MT tau+ (baseline; persistence preset 6000 ms)
  transient_tau_decay: 100 ms    # transient action MT tau-
  attempts_tau_build: 100 ms     # attempts MT tau+ (baseline; error_inhibition preset 2000 ms)
  attempts_tau_decay: 100 ms     # attempts MT tau- (baseline; error_inhibition preset 1500 ms)
  noise: 0.1
kernels:
  g3: {kind: gauss, sigma: 3}
elements:
  phasic_goal: {kind: input_port, shape: [100, 100], description: the LC's selected goal}
  local_error: {kind: input_port, shape: [100, 100], description: the current goal's error (error module's local error NF)}
  end_of_action: {kind: input_port, description: 1 for 1 s at the end of each action}

  decision_nf:
    kind: field
    description: the goal being pursued, silenced by the force (mid.json `decis`)
    shape: [100, 100]
    tau: 100 ms
    resting_level: -0.5
    sigmoid: {kind: heaviside}
    lateral: g3
    global_inhibition: -0.01
    noise: ${noise}
  trial_node:
    kind: field
    description: "on at each end of action (and with the force): counts a trial (mid.json `node 2`)"
    tau: 100 ms
    resting_level: -0.8
    lateral: g3
    noise: ${noise}
  transient_action_mt:
    kind: memory_trace
    description: transient action MT, builds a little per trial (mid.json `transcient action`)
    tau_build: ${transient_tau_build}
    tau_decay: ${transient_tau_decay}
    sigmoid: {kind: heaviside}
    gate_threshold: 0.1
  local_error_mt:
    kind: memory_trace
    description: the current goal's error, held (mid.json `stable local error`)
    shape: [100, 100]
    tau_build: 100 ms
    tau_decay: 200 ms
    sigmoid: {kind: heaviside}
  threshold_node:
    kind: field
    description: threshold node, fires when the trials outweigh the error (mid.json `threshold`)
    tau: 100 ms
    resting_level: -1
    sigmoid: {kind: heaviside}
    lateral: g3
    global_inhibition: -0.01
    noise: ${noise}
  force_mt:
    kind: memory_trace
    description: force MT, quick build-up and long decay (mid.json `transcient force`)
    tau_build: 100 ms
    tau_decay: 2500 ms
    sigmoid: {kind: heaviside, threshold: 0.1}
  force_gate_node:
    kind: field
    description: opens the attempts MT while the force is on (mid.json `node 4`)
    tau: 100 ms
    resting_level: -0.8
    lateral: g3
    noise: ${noise}
  attempts_mt:
    kind: memory_trace
    description: attempts MT, the error of goals given up on (mid.json `local        attempts`)
    shape: [100, 100]
    tau_build: ${attempts_tau_build}
    tau_decay: ${attempts_tau_decay}
    sigmoid: {kind: heaviside}
    gate_threshold: 0.1

  attempts: {kind: output_port, shape: [100, 100], description: the attempts MT (inhibits the LC phasic NF)}
  force: {kind: output_port, description: the force MT}

couplings:
  - {from: phasic_goal, to: decision_nf}
  - {from: force_mt, to: decision_nf, gain: -2}                                                 # Static Gain 16
  - {from: end_of_action, to: trial_node}
  - {from: force_mt, to: trial_node, gain: 4}                                                   # Static Gain 14
  - {from: decision_nf, to: transient_action_mt, projection: {mapping: [drop, drop], compression: max}}  # Projection 2
  - {from: trial_node, to: transient_action_mt, slot: gate}
  - {from: local_error, to: local_error_mt}
  - {from: local_error, to: local_error_mt, slot: gate, projection: {mapping: [drop, drop], compression: max}}  # Projection 10
  - {from: local_error_mt, to: threshold_node, projection: {mapping: [drop, drop], compression: max}, gain: -1}  # Projection, Static Gain
  - {from: transient_action_mt, to: threshold_node, gain: 2.1}                                  # Static Gain 15
  - {from: threshold_node, to: force_mt}
  - {from: force_mt, to: force_gate_node}
  - {from: local_error_mt, to: attempts_mt}
  - {from: force_gate_node, to: attempts_mt, slot: gate}
  - {from: attempts_mt, to: attempts}
  - {from: force_mt, to: force}
