name: slow_habituation
description: "The paper's slow habituation (Fig. goals discovered): visual memory tau+ 4 s."
parameters:
  habituation.tau_build: 4 s
