# Demo of the process runtime with its own test fixtures (until the real
# processes replace them): a lockstep time master and four followers with
# tasks at different rates, some listening to others. Run it with
#   build/bin/floe launch config/demo.yaml
lcm_url: "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
seed: 7
clock:
  mode: lockstep          # or realtime (then time_warp speeds it up)
  tick: 0.01              # s
  end_time: 60            # s of mission time
  time_warp: 10
  master: master

processes:
  master:   {exec: floe-fixture}
  fast:     {exec: floe-fixture, after: [master]}
  medium:   {exec: floe-fixture, after: [master], on_exit: restart}
  slow:     {exec: floe-fixture, after: [master]}
  listener: {exec: floe-fixture, after: [fast, medium, slow]}

master:
  tasks: [{name: clock, rate: 50}]
fast:
  tasks: [{name: fast, rate: 50}, {name: slow, rate: 0.5}]
medium:
  tasks: [{name: medium, rate: 20}]
  listen: [DEMO.fast.fast]
slow:
  tasks: [{name: slow, rate: 5}]
listener:
  tasks: [{name: mix, rate: 10}]
  listen: [DEMO.fast.fast, DEMO.medium.medium, DEMO.slow.slow]
