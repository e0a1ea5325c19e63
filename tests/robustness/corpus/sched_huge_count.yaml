inputs:
  go:
    - {at: 0 s, every: 0 s, count: 1000000000, value: 1}
