elements:
  ~: {kind: field}
