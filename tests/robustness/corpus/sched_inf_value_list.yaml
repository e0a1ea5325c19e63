inputs:
  cue:
    - {at: 0 s, until: 1 s, value: [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, .inf]}
