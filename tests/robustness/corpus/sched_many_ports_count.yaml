inputs:
  go:
    - {at: 0 s, for: 1 ms, every: 2 ms, count: 900000, value: 1}
  cue:
    - {at: 0 s, for: 1 ms, every: 2 ms, count: 900000, value: 1}
