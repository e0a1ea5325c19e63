name: nested_modules
description: a module file used twice, an inline module holding a template instance, ports crossing borders
dt: 20 ms
elements:
  cue: {kind: gauss_input, shape: [50], center: 25, sigma: 3, amplitude: 6}
  choice: {kind: field, tau: 50 ms, resting_level: -5}
  report: {kind: output_port, shape: [50]}
modules:
  left: {file: modules/memory.yaml, parameters: {tau: 100 ms}}
  right: {file: modules/memory.yaml, parameters: {tau: 200 ms}}
  decision:
    description: selects one location and signals a decision
    templates:
      detector:
        elements:
          signal: {kind: input_port, shape: [50]}
          node: {kind: field, tau: 50 ms, resting_level: -2}
          history: {kind: memory_trace, tau_build: 1 s, tau_decay: 5 s, description: habituation to detections}
          tiredness: {kind: gain, factor: -1}
          found: {kind: output_port}
        couplings:
          - {from: signal, to: node, projection: {mapping: [drop], compression: max}, gain: 3}
          - {from: node, to: found}
          - {from: node, to: history}
          - {from: history, to: tiredness}
          - {from: tiredness, to: node}
    elements:
      evidence: {kind: input_port, shape: [50]}
      select: {kind: field, shape: [50], tau: 50 ms, resting_level: -3, lateral: {kind: gauss, sigma: 2, amplitude: 3}, global_inhibition: -0.5}
      decided: {kind: output_port}
    modules:
      detect: {template: detector}
    couplings:
      - {from: evidence, to: select}
      - {from: select, to: detect.signal}
      - {from: detect.found, to: decided}
couplings:
  - {from: cue, to: left.stimulus}
  - {from: cue, to: right.stimulus}
  - {from: left.result, to: decision.evidence}
  - {from: right.result, to: decision.evidence, gain: -1}
  - {from: decision.decided, to: choice, gain: 4}
  - {from: left.result, to: report}
