modules:
  x0: {file: m6.yaml}
  x1: {file: m6.yaml}
  x2: {file: m6.yaml}
  x3: {file: m6.yaml}
  x4: {file: m6.yaml}
  x5: {file: m6.yaml}
  x6: {file: m6.yaml}
  x7: {file: m6.yaml}
  x8: {file: m6.yaml}
