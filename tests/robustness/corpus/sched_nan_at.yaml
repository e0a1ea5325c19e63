inputs:
  go:
    - {at: nan s, until: 1 s, value: 1}
