# Habituation (paper, "Perception and habituation" and appendix "Simulation of Habituation"; mid.json
# group `Locus coerulus/Habbit`), after Perone & Spencer (2013): object selection NF selects one object
# colour; WM colours holds it; the visual memory trace builds from WM colours at each end of action and
# inhibits object selection until no peak is left (habituated). The trace is gated by the CoS node (the
# a(t) term), so it survives the object leaving the view; a new goal empties WM colours, and the trace
# then decays at that colour.
description: Object selection over colour with a visual memory trace that habituates it.
parameters:
  tau_build: 4 s              # visual memory tau+ (mid.json 4000 ms; presets: fast 2 s, slow 4 s)
  tau_decay: 800 ms           # visual memory tau- (mid.json)
  inhibition: -0.4            # visual memory -> object selection (mid.json `Static Gain`, see below)
  noise: 0.1
kernels:
  g3: {kind: gauss, sigma: 3}
elements:
  visible_objects: {kind: input_port, shape: [100], description: bumps at the colours of the objects in view (Ros Scene)}
  transient_goal: {kind: input_port, shape: [100, 100], description: the new-goal signal from perception}
  explore: {kind: input_port, description: the LC explore node}
  end_of_action: {kind: input_port, description: 1 for 1 s when the arm is back home (EOA)}
  block: {kind: input_port, description: manual perception block}

  new_goal_colour:
    kind: projection
    description: colours with a new goal (mid.json `Locus coerulus/Projection 13`)
    mapping: [drop, 0]
    compression: max
  object_selection_nf:
    kind: field
    description: object selection NF (mid.json `object selection`)
    shape: [100]
    tau: 100 ms
    resting_level: -0.75
    lateral: {kind: gauss, amplitude: 1.1, sigma: 3}
    global_inhibition: -0.1
    noise: ${noise}
  wm_colours:
    kind: field
    description: WM colours, a self-sustained memory of the selected colour (mid.json `working memory`)
    shape: [100]
    tau: 100 ms
    resting_level: -0.9
    lateral:
      - {kind: gauss, amplitude: 5.5, sigma: 1}
      - {kind: gauss, amplitude: -4.5, sigma: 2}
    global_inhibition: -0.01
    noise: ${noise}
  new_perception_nf:
    kind: field
    description: new perception NF, a new goal's colour during exploration (mid.json `new perception`)
    shape: [100]
    tau: 100 ms
    resting_level: -1.6
    lateral: g3
    noise: ${noise}
  cos_eoa:
    kind: field
    description: condition-of-satisfaction node, on at the end of an action or a new goal (mid.json `cos eoa`)
    tau: 100 ms
    resting_level: -0.8
    lateral: g3
    noise: ${noise}
  visual_memory:
    kind: memory_trace
    description: visual memory trace, the habituation (mid.json `visual memory`, custom Preshape choice 1)
    shape: [100]
    tau_build: ${tau_build}
    tau_decay: ${tau_decay}
    sigmoid: {kind: heaviside, threshold: 0.1}
    gate_threshold: 0.1
  object_selection:
    kind: output_port
    shape: [100]
    description: the selected object colour

couplings:
  - {from: transient_goal, to: new_goal_colour}
  - {from: visible_objects, to: object_selection_nf}
  - {from: block, to: object_selection_nf, gain: -3}                                                     # Static Gain 29
  - {from: visual_memory, to: object_selection_nf, gain: "${inhibition}",
     description: "habituation: mid.json has this gain (-0.4) but no connection; the paper's habituation needs it"}
  - {from: object_selection_nf, to: wm_colours, kernel: {kind: gauss, amplitude: 1.8, sigma: 2}}        # Convolution 3
  - {from: new_perception_nf, to: wm_colours, gain: -2}                                                  # Static Gain 2
  - {from: explore, to: new_perception_nf}
  - {from: new_goal_colour, to: new_perception_nf}
  - {from: end_of_action, to: cos_eoa}
  - {from: new_goal_colour, to: cos_eoa, projection: {mapping: [drop], compression: max}}                # Projection
  - {from: new_perception_nf, to: cos_eoa, projection: {mapping: [drop], compression: max}}              # Projection 5
  - {from: wm_colours, to: visual_memory, kernel: {kind: gauss, amplitude: 2, sigma: 3}}                # Convolution 4
  - {from: cos_eoa, to: visual_memory, slot: gate}
  - {from: object_selection_nf, to: object_selection}
