description: >
  A fixed current goal at (goal 50, colour 24); a new forward-model error every 10 s (1 s pulse with
  the time node), the end of action 0.75 s after it. Successive errors: 0.5, 0.45, 0.44, 0.4, 0.42, 0.47, 0.3.
inputs:
  current_goal:
    - {at: 0 s, bump: {center: [50, 24], sigma: 3, amplitude: 1}}
  error:
    - {at: 5 s, for: 1 s, bump: {center: [50, 24], sigma: 3, amplitude: 0.5}}
    - {at: 15 s, for: 1 s, bump: {center: [50, 24], sigma: 3, amplitude: 0.45}}
    - {at: 25 s, for: 1 s, bump: {center: [50, 24], sigma: 3, amplitude: 0.44}}
    - {at: 35 s, for: 1 s, bump: {center: [50, 24], sigma: 3, amplitude: 0.4}}
    - {at: 45 s, for: 1 s, bump: {center: [50, 24], sigma: 3, amplitude: 0.42}}
    - {at: 55 s, for: 1 s, bump: {center: [50, 24], sigma: 3, amplitude: 0.47}}
    - {at: 65 s, for: 1 s, bump: {center: [50, 24], sigma: 3, amplitude: 0.3}}
  time_node:
    - {at: 5 s, for: 1 s, every: 10 s, count: 7, value: 1}
  end_of_action:
    - {at: 5.75 s, for: 1 s, every: 10 s, count: 7, value: 1}
