dt: 1 ms
modules:
  m: {file: arch_binary.yaml}
