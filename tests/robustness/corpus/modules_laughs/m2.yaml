modules:
  x0: {file: m1.yaml}
  x1: {file: m1.yaml}
  x2: {file: m1.yaml}
  x3: {file: m1.yaml}
  x4: {file: m1.yaml}
  x5: {file: m1.yaml}
  x6: {file: m1.yaml}
  x7: {file: m1.yaml}
  x8: {file: m1.yaml}
