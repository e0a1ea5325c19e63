dt: 1 ms
modules:
  m: {file: /nonexistent/x.yaml}
