# 9 levels of module files, each including 9 instances of the level below: 9^9 elements if nothing stopped it
dt: 1 ms
modules:
  root: {file: modules_laughs/m9.yaml}
