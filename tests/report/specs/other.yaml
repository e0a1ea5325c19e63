# The report tests' "other" sweep: not one of the paper's experiments (the habituation example, no world).
name: other
architecture: ../../../examples/habituation.yaml
grid:
  trace.tau_build: [1 s, 4 s]
seeds: [1, 2]
duration: 2 s
probes: [u]
metrics:
  u_max: {probe: u, stat: max}
