# One module file used twice with different parameters: the `strong` memory holds the cue, the `weak`
# one (lower resting level, weaker cue) does not. A readout node compares them.
name: modules_twice
description: The same working-memory module instantiated twice.
dt: 20 ms
seed: 1
elements:
  cue: {kind: input_port, shape: [100], description: shared cue}
  readout:
    kind: field
    description: active while the strong memory holds a peak
    tau: 100 ms
    resting_level: -1
modules:
  strong:
    file: modules/memory_module.yaml
    parameters: {resting_level: -4, cue_gain: 1.0}
  weak:
    file: modules/memory_module.yaml
    parameters: {resting_level: -7, cue_gain: 0.8}
couplings:
  - {from: cue, to: strong.cue}
  - {from: cue, to: weak.cue}
  - {from: strong.remembered, to: readout, projection: {mapping: [drop], compression: max}, gain: 2}
  - {from: weak.remembered, to: readout, projection: {mapping: [drop], compression: max}, gain: -2}
