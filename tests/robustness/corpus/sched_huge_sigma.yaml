inputs:
  cue:
    - {at: 0 s, until: 1 s, bump: {center: 5, sigma: 1e300, amplitude: 1}}
