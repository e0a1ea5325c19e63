# The architecture of the pointer world (pointer.py): one 1-D field detects the light and holds a single
# peak at it; when the light jumps the old peak decays and a new one forms at the new cell.
#
#   dfc run examples/worlds/pointer.yaml --world examples/worlds/pointer.py:make_world --duration 30s
name: pointer
description: Point at a light that jumps along a line (the example world of docs/adapters.md).
dt: 20 ms
seed: 1
parameters:
  light_gain: 7
elements:
  light: {kind: input_port, shape: [100], description: the light sensor (a bump at the light's cell)}
  u:
    kind: field
    description: the pointing field
    shape: [100]
    tau: 100 ms
    resting_level: -5
    lateral: {kind: gauss, amplitude: 4, sigma: 3}
    global_inhibition: -0.02
    noise: 0.05
  pointer: {kind: output_port, shape: [100], description: where the architecture points (the field's output)}
couplings:
  - {from: light, to: u, gain: "${light_gain}"}
  - {from: u, to: pointer}
