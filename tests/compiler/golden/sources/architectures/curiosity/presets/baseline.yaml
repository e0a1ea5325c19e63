name: baseline
description: >
  The paper's baseline (section "Goal learning progress"): transient action MT tau+ 4500 ms, tau- 100 ms;
  attempts MT 100/100 ms (no error inhibition kept between selections); LP MT 2000/2000 ms.
parameters:
  persistence:
    transient_tau_build: 4500 ms
    transient_tau_decay: 100 ms
    attempts_tau_build: 100 ms
    attempts_tau_decay: 100 ms
  learning_progress:
    lp_tau_build: 2000 ms
    lp_tau_decay: 2000 ms
