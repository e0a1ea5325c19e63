# Goals (paper, section "Perception and habituation": the reward-gated Hebbian rule after Tekuelve &
# Schoener 2020). The goal focus NF holds the goal in view: the new goal during exploration (transient
# goal + the explored colour) or the LC's selected goal during exploitation. When the world creates a DMP
# for a new goal it activates that DMP neuron one-to-one; while exploring, the weights from that neuron
# learn the goal focus pattern:
#     dW[i, g]/dt = -eta sigma(explore) sigma(dmp_i) (W[i, g] - sigma(goal_focus[g])).
# While exploiting, the goal focus spreads through the weights and activates the goal's DMP neuron.
# mid.json did this outside the fields, in a one-shot Python server (hebb_server.py, cedar-semantics §5.3).
description: Goal focus, DMP neurons and the reward-gated Hebbian weights linking them.
parameters:
  learning_rate: 10 /s      # eta: the weights reach the goal pattern in a few 100 ms (the server was one-shot)
  recall_gain: 0.1          # W . goal focus for a learned goal is ~20-30 (the server's recall threshold was 25)
  noise: 0.1
elements:
  transient_goal: {kind: input_port, shape: [100, 100], description: the new-goal signal from perception}
  tonic_column: {kind: input_port, shape: [100, 100], description: "the explored colour, along every goal row"}
  phasic_goal: {kind: input_port, shape: [100, 100], description: the LC's selected goal}
  explore: {kind: input_port, description: the LC explore node (the reward of the Hebbian rule)}
  # 20 DMP slots throughout (the server's W had 20; the world's DMP channels have 20)
  dmp_created: {kind: input_port, shape: [20], description: one-hot pulse on the DMP just created for a new goal}

  goal_focus_nf:
    kind: field
    description: goal focus NF (mid.json `Neural Field 3`)
    shape: [100, 100]
    tau: 100 ms
    resting_level: -0.6
    lateral: {kind: gauss, amplitude: 1.5, sigma: 2.5}
    global_inhibition: -0.01
    noise: ${noise}
  dmp_neurons:
    kind: field
    description: one neuron per DMP (one per discovered goal)
    shape: [20]
    tau: 100 ms
    resting_level: -2
    sigmoid: {kind: heaviside}
    # self-excitation 2 > |global inhibition| 1.5: the winner stays on (net +0.5) while it suppresses the
    # others; without it a winner's own inhibition switched it off every other step (chosen here)
    lateral: {kind: box, amplitude: 2, width: 1}
    global_inhibition: -1.5
    noise: ${noise}
  goal_dmp_weights:
    kind: hebbian
    description: reward-gated Hebbian weights DMP neuron x goal
    pre_shape: [20]
    post_shape: [100, 100]
    learning_rate: ${learning_rate}

  goal_focus: {kind: output_port, shape: [100, 100], description: the goal focus NF's output}
  dmp: {kind: output_port, shape: [20], description: the DMP neurons' output (the selected DMP)}

couplings:
  - {from: transient_goal, to: goal_focus_nf}
  - {from: tonic_column, to: goal_focus_nf}                    # Core/Projection 16
  - {from: phasic_goal, to: goal_focus_nf, gain: 2}            # Static Gain 25
  - {from: dmp_created, to: dmp_neurons, gain: 3}
  - {from: goal_dmp_weights, to: dmp_neurons, gain: "${recall_gain}", description: recall - the goal focus through the weights}
  - {from: dmp_neurons, to: goal_dmp_weights, slot: pre}
  - {from: goal_focus_nf, to: goal_dmp_weights, slot: post}
  - {from: explore, to: goal_dmp_weights, slot: gate}
  - {from: goal_focus_nf, to: goal_focus}
  - {from: dmp_neurons, to: dmp}
