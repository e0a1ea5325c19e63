modules:
  x0: {file: m3.yaml}
  x1: {file: m3.yaml}
  x2: {file: m3.yaml}
  x3: {file: m3.yaml}
  x4: {file: m3.yaml}
  x5: {file: m3.yaml}
  x6: {file: m3.yaml}
  x7: {file: m3.yaml}
  x8: {file: m3.yaml}
