# Three fixture processes in lockstep for the runtime integration tests.
lcm_url: "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
seed: 11
clock: {mode: lockstep, tick: 0.01, end_time: 20, time_warp: 10, master: master, barrier_timeout: 5}
processes:
  master: {exec: floe-fixture}
  alpha:  {exec: floe-fixture, after: [master]}
  beta:   {exec: floe-fixture, after: [alpha]}
master:
  tasks: [{name: clock, rate: 20}]
alpha:
  tasks: [{name: fast, rate: 50}, {name: slow, rate: 0.5}]
  listen: [DEMO.beta.mix]
beta:
  tasks: [{name: mix, rate: 10}]
  listen: [DEMO.alpha.fast, DEMO.master.clock]
