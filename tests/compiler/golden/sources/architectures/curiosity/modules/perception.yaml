# Perception (paper, section "Perception and habituation"; mid.json group `perceptions`).
# Goals are 2-D: rows = goal (the push direction, angle scaled to 0..100), columns = object colour
# (0..100) — the orientation of the paper's Cedar plugins (cedar-semantics.md §5.0).
# A goal seen at the end of an action enters the goal perceived NF; unless it is already known (held in
# WM goals and NF goals, which inhibit it: the inhibition of return on goals), it reaches the transient
# goal memory trace, whose output is the "new goal" signal for the rest of the architecture.
description: Goal perception with inhibition of return on known goals, and the transient new-goal signal.
parameters:
  noise: 0.1                  # `input noise gain` of every mid.json field
kernels:
  g2: {kind: gauss, sigma: 2}                 # mid.json: Gauss A=1 sigma 2 limit 5 (11 cells)
  g3: {kind: gauss, sigma: 3}                 # Gauss A=1 sigma 3 (15 cells)
elements:
  goal_perceived:
    kind: input_port
    shape: [100, 100]
    description: bumps at (goal, colour) of the goals seen at the end of the last action (Ros Goal Subscriber)
  exploit:
    kind: input_port
    description: the LC exploit node; goal perception is switched off while exploiting
  block:
    kind: input_port
    description: manual switch that blocks perception (mid.json `block`, /architecture/perception)
  reset:
    kind: input_port
    description: the reset node's output; clears the goal working memory

  goal_perceived_nf:
    kind: field
    description: goal perceived NF (mid.json `new goal perceived`)
    shape: [100, 100]
    tau: 100 ms
    resting_level: -0.8
    lateral: g2
    global_inhibition: -0.01
    noise: ${noise}
  new_goal_nf:
    kind: field
    description: carries a perceived goal into WM goals, silent while exploiting (mid.json `Neural Field 2`)
    shape: [100, 100]
    tau: 100 ms
    resting_level: -0.7
    lateral: g3
    global_inhibition: -0.01
    noise: ${noise}
  wm_goals:
    kind: field
    description: WM goals, a self-sustained memory of every discovered goal (mid.json `WM goals`)
    shape: [100, 100]
    tau: 100 ms
    resting_level: -0.8
    lateral:
      - {kind: gauss, amplitude: 6.5, sigma: 1}      # mid.json lateral kernel 1
      - {kind: gauss, amplitude: -5.2, sigma: 2}     # mid.json lateral kernel 2 (Mexican hat)
    noise: ${noise}
  nf_goals:
    kind: field
    description: NF goals, the known goals that inhibit the goal perceived NF (mid.json `Neural Field`)
    shape: [100, 100]
    tau: 100 ms
    resting_level: -0.8
    sigmoid: {kind: heaviside}
    lateral: g3
    noise: ${noise}
  transient_goal_mt:
    kind: memory_trace
    description: transient goal memory trace, builds in 210 ms and decays in 100 ms (mid.json `Preshape 3`)
    shape: [100, 100]
    tau_build: 210 ms
    tau_decay: 100 ms
    sigmoid: {kind: abs, beta: 100, threshold: 0.8}
  transient_goal:
    kind: output_port
    shape: [100, 100]
    description: the new-goal signal, 1.2 x the transient goal trace (mid.json `Static Gain 26`)

couplings:
  - {from: goal_perceived, to: goal_perceived_nf, kernel: {kind: gauss, amplitude: 3, sigma: 2}}        # Convolution 4
  - {from: nf_goals, to: goal_perceived_nf, kernel: {kind: gauss, amplitude: 1.5, sigma: 3}, gain: -1.8,  # Convolution 16, Static Gain 12
     description: inhibition of return - a known goal is not perceived as new}
  - {from: block, to: goal_perceived_nf, gain: -3}                                                      # Static Gain 29
  - {from: goal_perceived_nf, to: new_goal_nf, gain: 1.4}                                               # Static Gain 6
  - {from: exploit, to: new_goal_nf, gain: -1.5}                                                        # Static Gain 33
  - {from: new_goal_nf, to: wm_goals, kernel: {kind: gauss, amplitude: 1.8, sigma: 2}}                  # Convolution 3
  - {from: reset, to: wm_goals, gain: -4}                                                               # Static Gain 23
  - {from: wm_goals, to: nf_goals}
  - {from: exploit, to: nf_goals, gain: -1.5}                                                           # Static Gain 33
  - {from: goal_perceived_nf, to: transient_goal_mt}
  - {from: transient_goal_mt, to: transient_goal, gain: 1.2}                                            # Static Gain 26
