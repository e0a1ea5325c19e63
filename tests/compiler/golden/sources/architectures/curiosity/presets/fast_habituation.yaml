name: fast_habituation
description: "The paper's fast habituation (Fig. goals discovered): visual memory tau+ 2 s."
parameters:
  habituation.tau_build: 2 s
