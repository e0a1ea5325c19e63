modules:
  x0: {file: m4.yaml}
  x1: {file: m4.yaml}
  x2: {file: m4.yaml}
  x3: {file: m4.yaml}
  x4: {file: m4.yaml}
  x5: {file: m4.yaml}
  x6: {file: m4.yaml}
  x7: {file: m4.yaml}
  x8: {file: m4.yaml}
