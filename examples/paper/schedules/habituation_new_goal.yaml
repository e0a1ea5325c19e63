description: The cube; one action (ending at 30 s) yields a new goal (paper Fig. habituation, middle column).
inputs:
  visible_objects:
    - {at: 0 s, bump: {center: 24, sigma: 3, amplitude: 1}}
  explore:
    - {at: 0 s, value: 1}
  end_of_action:
    - {at: 5 s, for: 1 s, every: 5 s, count: 40, value: 1}
  new_goal:
    - {at: 30 s, for: 1 s, bump: {center: [50, 24], sigma: 3, amplitude: 1.2}}
