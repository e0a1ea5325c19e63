inputs:
  cue:
    - {at: 0 s, until: 1 s, value: [[1, 2], [3]]}
