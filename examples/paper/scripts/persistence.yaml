description: >
  The paper's persistence simulation (appendix "Persistence in the Locus Coeruleus"): two known goals of
  the cube, push up (87) and pull down (37); every 5th trial on the current goal delivers its next
  replayed error sample (four trials without success before each sample). Push up's error stays high
  for a while; pull down's falls from the start.
action_period: 5 s
action_duration: 3 s
trials_per_sample: 5
objects: [{colour: 24}]
introductions:
  - {at: 0.2 s, colour: 24, goal: 87, error: 0.62}
  - {at: 0.2 s, colour: 24, goal: 37, error: 0.55}
goals:
  - {colour: 24, goal: 87, errors: [0.62, 0.62, 0.6, 0.45, 0.3, 0.15, 0.07, 0.03, 0.02]}
  - {colour: 24, goal: 37, errors: [0.3, 0.15, 0.07, 0.03, 0.02, 0.01]}
