# A small valid architecture with a 1-D and a 0-D input port: the schedules of this corpus drive it.
name: ports
dt: 10 ms
elements:
  cue: {kind: input_port, shape: [20]}
  go: {kind: input_port}
  u: {kind: field, shape: [20], tau: 50 ms, resting_level: -5}
  n: {kind: field, tau: 50 ms, resting_level: -5}
couplings:
  - {from: cue, to: u}
  - {from: go, to: n}
