inputs:
  go:
    - {at: 0 s, until: 1 s, value: "1; import os"}
