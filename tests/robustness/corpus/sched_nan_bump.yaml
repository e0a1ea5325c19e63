inputs:
  cue:
    - {at: 0 s, until: 1 s, bump: {center: .nan, sigma: 2, amplitude: 1}}
