modules:
  x0: {file: m0.yaml}
  x1: {file: m0.yaml}
  x2: {file: m0.yaml}
  x3: {file: m0.yaml}
  x4: {file: m0.yaml}
  x5: {file: m0.yaml}
  x6: {file: m0.yaml}
  x7: {file: m0.yaml}
  x8: {file: m0.yaml}
