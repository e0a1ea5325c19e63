description: A 1 s cue at cell 40, then nothing.
inputs:
  cue:
    - {at: 0.2 s, until: 1.2 s, bump: {center: 40, sigma: 4, amplitude: 6}}
