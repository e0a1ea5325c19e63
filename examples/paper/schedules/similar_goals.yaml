description: >
  Two similar goals of the cube, A at (goal 50, colour 24) and B at (goal 60): A's error 0.5 is stored,
  then B's 0.45; then A is the current goal and its error is updated (0.5) every 10 s. A's inhibition in
  the filter MT also reaches B, whose stored error falls although B is never updated again.
inputs:
  current_goal:
    - {at: 0 s, until: 12 s, bump: {center: [50, 24], sigma: 3, amplitude: 1}}
    - {at: 12 s, until: 22 s, bump: {center: [60, 24], sigma: 3, amplitude: 1}}
    - {at: 22 s, bump: {center: [50, 24], sigma: 3, amplitude: 1}}
  error:
    - {at: 5 s, for: 1 s, bump: {center: [50, 24], sigma: 3, amplitude: 0.5}}
    - {at: 15 s, for: 1 s, bump: {center: [60, 24], sigma: 3, amplitude: 0.45}}
    - {at: 25 s, for: 1 s, bump: {center: [50, 24], sigma: 3, amplitude: 0.5}}
    - {at: 35 s, for: 1 s, bump: {center: [50, 24], sigma: 3, amplitude: 0.5}}
    - {at: 45 s, for: 1 s, bump: {center: [50, 24], sigma: 3, amplitude: 0.5}}
    - {at: 55 s, for: 1 s, bump: {center: [50, 24], sigma: 3, amplitude: 0.5}}
    - {at: 65 s, for: 1 s, bump: {center: [50, 24], sigma: 3, amplitude: 0.5}}
    - {at: 75 s, for: 1 s, bump: {center: [50, 24], sigma: 3, amplitude: 0.5}}
  time_node:
    - {at: 5 s, for: 1 s, every: 10 s, count: 8, value: 1}
  end_of_action:
    - {at: 5.75 s, for: 1 s, every: 10 s, count: 8, value: 1}
