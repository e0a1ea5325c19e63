elements: &a
  u: *a
