inputs:
  go:
    - {at: 0 s, for: 1 ms, every: 1 ms, count: 1000000000, value: 1}
