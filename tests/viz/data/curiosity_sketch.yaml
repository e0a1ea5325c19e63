name: curiosity_sketch
description: >-
  A reduced sketch of the curiosity architecture's layout (habituation, locus coeruleus, action,
  persistence, error) for diagram tests: 0-D nodes, 1-D colour fields, 2-D goal fields, Hebbian skills.
dt: 20 ms
kernels:
  bump: {kind: gauss, sigma: 3, amplitude: 4}
elements:
  colour_input: {kind: input_port, shape: [100], description: colours seen by the camera}
  object_input: {kind: input_port, shape: [100, 100], description: the selected object in robot space}
  end_of_action: {kind: input_port, description: the controller finished a movement}
  error_input: {kind: input_port, shape: [100, 100], description: "forward-model error at (goal, colour)"}
  dmp_input: {kind: input_port, shape: [20], description: the active movement primitive}
  motor: {kind: output_port, shape: [100, 100], description: the goal pose}
  skills: {kind: hebbian, pre_shape: [20], post_shape: [100, 100], learning_rate: 2 /s}
  goal_focus: {kind: field, shape: [100, 100], tau: 100 ms, resting_level: -5, lateral: bump, global_inhibition: -0.01}
modules:
  habituation:
    description: selects an object to explore and habituates to it
    elements:
      colours: {kind: input_port, shape: [100]}
      end_of_action: {kind: input_port}
      explore: {kind: input_port}
      object_selection: {kind: field, shape: [100], tau: 100 ms, resting_level: -5, lateral: {kind: gauss, sigma: 3, amplitude: 4}, global_inhibition: -0.3}
      wm_colours: {kind: field, shape: [100], tau: 100 ms, resting_level: -4, lateral: {kind: gauss, sigma: 3, amplitude: 6}}
      visual_memory: {kind: memory_trace, shape: [100], tau_build: 2 s, tau_decay: 60 s}
      new_perception: {kind: field, shape: [100], tau: 80 ms, resting_level: -4}
      cos: {kind: field, tau: 50 ms, resting_level: -3}
      selected: {kind: output_port, shape: [100]}
      novelty: {kind: output_port}
    couplings:
      - {from: colours, to: object_selection, gain: 5}
      - {from: colours, to: wm_colours, gain: 3}
      - {from: colours, to: new_perception}
      - {from: explore, to: new_perception, gain: 2}
      - {from: wm_colours, to: visual_memory}
      - {from: cos, to: visual_memory, slot: gate}
      - {from: visual_memory, to: object_selection, gain: -3}
      - {from: end_of_action, to: cos, gain: 4}
      - {from: object_selection, to: selected}
      - {from: object_selection, to: novelty, projection: {mapping: [drop], compression: max}}
  lc:
    description: locus coeruleus, tonic exploration versus phasic exploitation
    elements:
      novelty: {kind: input_port}
      selected: {kind: input_port, shape: [100]}
      progress: {kind: input_port}
      force: {kind: input_port}
      active: {kind: field, tau: 50 ms, resting_level: 1}
      stop: {kind: field, tau: 50 ms, resting_level: -2}
      slow: {kind: slow_boost, tau_build: 5 s, tau_decay: 1 s}
      tonic: {kind: field, shape: [100], tau: 100 ms, resting_level: -2, lateral: {kind: gauss, sigma: 3, amplitude: 3}}
      phasic: {kind: field, shape: [100], tau: 100 ms, resting_level: -1.05, lateral: {kind: gauss, sigma: 3, amplitude: 3}}
      explore: {kind: output_port}
      exploit: {kind: output_port}
    couplings:
      - {from: active, to: slow, slot: active}
      - {from: stop, to: slow, slot: threshold}
      - {from: slow, to: tonic}
      - {from: slow, to: phasic}
      - {from: selected, to: tonic, gain: 2}
      - {from: novelty, to: tonic}
      - {from: progress, to: phasic, gain: 2}
      - {from: force, to: active, gain: -2}
      - {from: tonic, to: stop, projection: {mapping: [drop], compression: max}, gain: 3}
      - {from: phasic, to: stop, projection: {mapping: [drop], compression: max}, gain: 3}
      - {from: phasic, to: tonic, gain: -3}
      - {from: tonic, to: explore, projection: {mapping: [drop], compression: max}}
      - {from: phasic, to: exploit, projection: {mapping: [drop], compression: max}}
  action:
    description: action babbling around the object with inhibition of return
    kernels:
      bump: {kind: gauss, sigma: 3, amplitude: 4}
      reversed_hat: {kind: dog, excitatory: {amplitude: -3.5, sigma: 2}, inhibitory: {amplitude: 1.5, sigma: 9}}
    elements:
      object_position: {kind: input_port, shape: [100, 100]}
      go: {kind: input_port}
      end_of_action: {kind: input_port}
      reset: {kind: input_port}
      position: {kind: field, shape: [100, 100], tau: 80 ms, resting_level: -5}
      formation: {kind: field, shape: [100, 100], tau: 80 ms, resting_level: -5, lateral: bump, global_inhibition: -0.005}
      memory: {kind: field, shape: [100, 100], tau: 100 ms, resting_level: -4, lateral: bump, global_inhibition: -0.002}
      signal: {kind: field, tau: 50 ms, resting_level: -2}
      ramp: {kind: iterative_boost, rate: 0.35 /s, limit: 4}
      pose: {kind: output_port, shape: [100, 100]}
      moving: {kind: output_port}
    couplings:
      - {from: object_position, to: position, gain: 6}
      - {from: position, to: formation, kernel: reversed_hat}
      - {from: ramp, to: formation}
      - {from: formation, to: memory, gain: 2}
      - {from: memory, to: formation, gain: -2}
      - {from: go, to: signal, gain: 3}
      - {from: formation, to: signal, projection: {mapping: [drop, drop], compression: max}, gain: -4}
      - {from: signal, to: ramp, slot: ready}
      - {from: end_of_action, to: ramp, slot: stop}
      - {from: reset, to: memory, gain: -5}
      - {from: formation, to: pose}
      - {from: signal, to: moving}
  persistence:
    description: gives up on a goal whose error does not fall
    elements:
      moving: {kind: input_port}
      local_error: {kind: input_port}
      threshold: {kind: field, tau: 50 ms, resting_level: -1}
      transient_action: {kind: memory_trace, tau_build: 4500 ms, tau_decay: 100 ms}
      force: {kind: memory_trace, tau_build: 100 ms, tau_decay: 5 s}
      attempts: {kind: memory_trace, tau_build: 100 ms, tau_decay: 100 ms}
      reset: {kind: output_port}
      inhibition: {kind: output_port}
    couplings:
      - {from: moving, to: transient_action}
      - {from: transient_action, to: threshold, gain: 2}
      - {from: local_error, to: threshold, gain: -2}
      - {from: threshold, to: force}
      - {from: threshold, to: attempts, slot: gate}
      - {from: local_error, to: attempts}
      - {from: force, to: reset}
      - {from: attempts, to: inhibition, gain: -1}
  error:
    description: forward-model errors and learning progress per goal
    elements:
      errors: {kind: input_port, shape: [100, 100]}
      current: {kind: input_port, shape: [100]}
      filter: {kind: memory_trace, shape: [100, 100], tau_build: 200 ms, tau_decay: 20 s}
      current_goal: {kind: field, shape: [100], tau: 100 ms, resting_level: -3}
      progress: {kind: memory_trace, shape: [100, 100], tau_build: 2 s, tau_decay: 2 s}
      local: {kind: output_port}
      total: {kind: output_port}
    couplings:
      - {from: errors, to: filter}
      - {from: current, to: current_goal}
      - {from: current_goal, to: filter, projection: {mapping: [1], shape: [100, 100]}, gain: -1}
      - {from: filter, to: progress}
      - {from: progress, to: total, projection: {mapping: [drop, drop], compression: sum}, gain: 0.05}
      - {from: filter, to: local, projection: {mapping: [drop, drop], compression: max}}
couplings:
  - {from: colour_input, to: habituation.colours}
  - {from: end_of_action, to: habituation.end_of_action}
  - {from: lc.explore, to: habituation.explore}
  - {from: habituation.novelty, to: lc.novelty}
  - {from: habituation.selected, to: lc.selected}
  - {from: error.total, to: lc.progress}
  - {from: persistence.reset, to: lc.force}
  - {from: object_input, to: action.object_position}
  - {from: lc.explore, to: action.go}
  - {from: lc.exploit, to: action.go}
  - {from: end_of_action, to: action.end_of_action}
  - {from: persistence.reset, to: action.reset}
  - {from: action.moving, to: persistence.moving}
  - {from: error.local, to: persistence.local_error}
  - {from: error_input, to: error.errors}
  - {from: habituation.selected, to: error.current}
  - {from: persistence.inhibition, to: lc.progress}
  - {from: action.pose, to: motor}
  - {from: dmp_input, to: skills, slot: pre}
  - {from: action.pose, to: skills, slot: post}
  - {from: skills, to: goal_focus, output: to_post}
  - {from: goal_focus, to: action.object_position, gain: 0.5}
