inputs:
  cue:
    - {at: 0 s, until: 1 s, bump: {center: 5, sigma: 2, amplitude: -.inf}}
