name: persistence
description: >
  The paper's persistence setting (section "Influence of inhibition and persistence"): transient action MT
  tau+ 6000 ms, tau- 100 ms, so more trials are made before the LC gives up a goal. Otherwise as baseline.
parameters:
  persistence:
    transient_tau_build: 6000 ms
    transient_tau_decay: 100 ms
    attempts_tau_build: 100 ms
    attempts_tau_decay: 100 ms
  learning_progress:
    lp_tau_build: 2000 ms
    lp_tau_decay: 2000 ms
