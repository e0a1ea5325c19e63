inputs:
  go: 5
