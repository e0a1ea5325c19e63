description: >
  The cube and the ball together (paper Fig. habituation, right column). The ball is shown 0.5 s before
  the cube so that the first selection (the ball, as in the paper) does not depend on the noise.
inputs:
  visible_objects:
    - {at: 0 s, until: 0.5 s, bump: {center: 80, sigma: 3, amplitude: 1}}
    - {at: 0.5 s, bumps: [{center: 80, sigma: 3, amplitude: 1}, {center: 24, sigma: 3, amplitude: 1}]}
  explore:
    - {at: 0 s, value: 1}
  end_of_action:
    - {at: 5 s, for: 1 s, every: 5 s, count: 60, value: 1}
