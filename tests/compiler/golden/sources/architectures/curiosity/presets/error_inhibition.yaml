name: error_inhibition
description: >
  The paper's error-inhibition setting (section "Influence of inhibition and persistence"): the attempts
  MT builds and fades slowly (tau+ 2000 ms, tau- 1500 ms), so a goal whose error does not fall is
  inhibited for a while after it is given up. Otherwise as baseline.
parameters:
  persistence:
    transient_tau_build: 4500 ms
    transient_tau_decay: 100 ms
    attempts_tau_build: 2000 ms
    attempts_tau_decay: 1500 ms
  learning_progress:
    lp_tau_build: 2000 ms
    lp_tau_decay: 2000 ms
