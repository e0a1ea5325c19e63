modules:
  x0: {file: m8.yaml}
  x1: {file: m8.yaml}
  x2: {file: m8.yaml}
  x3: {file: m8.yaml}
  x4: {file: m8.yaml}
  x5: {file: m8.yaml}
  x6: {file: m8.yaml}
  x7: {file: m8.yaml}
  x8: {file: m8.yaml}
