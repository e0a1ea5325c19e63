modules:
  x0: {file: m7.yaml}
  x1: {file: m7.yaml}
  x2: {file: m7.yaml}
  x3: {file: m7.yaml}
  x4: {file: m7.yaml}
  x5: {file: m7.yaml}
  x6: {file: m7.yaml}
  x7: {file: m7.yaml}
  x8: {file: m7.yaml}
