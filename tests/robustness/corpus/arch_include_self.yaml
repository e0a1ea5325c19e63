dt: 1 ms
modules:
  m: {file: arch_include_self.yaml}
