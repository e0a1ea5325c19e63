modules:
  x0: {file: m2.yaml}
  x1: {file: m2.yaml}
  x2: {file: m2.yaml}
  x3: {file: m2.yaml}
  x4: {file: m2.yaml}
  x5: {file: m2.yaml}
  x6: {file: m2.yaml}
  x7: {file: m2.yaml}
  x8: {file: m2.yaml}
