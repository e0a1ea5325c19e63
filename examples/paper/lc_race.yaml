# The LC race after habituation (docs/architecture.md §4 item 1): the locus_coeruleus module alone, no object
# in view, one goal with a stored error (the `errors` port, a bump at goal 38, colour 24); the `force` port
# (the persistence module's force MT) cuts the active node, which resets the slow boost. From 0 the boost
# raises both NFs until one ignites: a tonic peak (explore) or a phasic peak (exploit).
#   python examples/paper/lc_race.py -1.035 0.1,0.125,0.15      # share of races the phasic NF wins
name: lc_race
description: The locus_coeruleus module alone, no object, one goal with a stored error; the force resets the boost.
dt: 20 ms
seed: 1
elements:
  errors: {kind: input_port, shape: [100, 100], description: "the errors MT (one goal's stored error)"}
  learning_progress: {kind: input_port, shape: [100, 100], description: "the LP MT (zero here)"}
  attempts: {kind: input_port, shape: [100, 100], description: "the attempts MT (zero here)"}
  object_selection: {kind: input_port, shape: [100], description: "object selection (zero: habituated)"}
  force: {kind: input_port, description: "the force MT (1 for 3 s before each race)"}
  unstuck: {kind: input_port}
modules:
  lc: {file: ../../architectures/curiosity/modules/locus_coeruleus.yaml}
couplings:
  - {from: errors, to: lc.errors}
  - {from: learning_progress, to: lc.learning_progress}
  - {from: attempts, to: lc.attempts}
  - {from: object_selection, to: lc.object_selection}
  - {from: force, to: lc.force}
  - {from: unstuck, to: lc.unstuck}
