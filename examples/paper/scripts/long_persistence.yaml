description: >
  The paper's long-persistence simulation (Fig. "long persistence"): as persistence.yaml, with the
  transient action MT tau+ 6000 ms; pull down's error rises again at its fourth sample (at ~234 s here with seed 1; the paper's figure shows it near 180 s),
  which lowers the threshold node's activation (the error inhibits it).
action_period: 5 s
action_duration: 3 s
trials_per_sample: 5
objects: [{colour: 24}]
introductions:
  - {at: 0.2 s, colour: 24, goal: 87, error: 0.62}
  - {at: 0.2 s, colour: 24, goal: 37, error: 0.55}
goals:
  - {colour: 24, goal: 87, errors: [0.62, 0.6, 0.5, 0.4, 0.3, 0.2, 0.1, 0.05]}
  - {colour: 24, goal: 37, errors: [0.35, 0.25, 0.15, 0.4, 0.3, 0.2, 0.1, 0.05]}
