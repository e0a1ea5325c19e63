world: ../pointer.py:make_world       # a world file, relative to this bindings file
description: The pointer architecture (../pointer.yaml) in the pointer world (../pointer.py).
options:
  period_ms: 2000                     # the light jumps every 2 s (--world-option period_ms=... overrides)
sensors:                              # world sensor -> architecture input port
  light: light
actuators:                            # world actuator <- architecture output port
  pointer: pointer
