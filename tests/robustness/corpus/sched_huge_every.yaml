inputs:
  go:
    - {at: 0 s, for: 1 s, every: 1e300 s, count: 10, value: 1}
