modules:
  x0: {file: m5.yaml}
  x1: {file: m5.yaml}
  x2: {file: m5.yaml}
  x3: {file: m5.yaml}
  x4: {file: m5.yaml}
  x5: {file: m5.yaml}
  x6: {file: m5.yaml}
  x7: {file: m5.yaml}
  x8: {file: m5.yaml}
