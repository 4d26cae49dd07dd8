# Lockstep overhead: 5 idle processes (no tasks), every tick stepped
# (event_driven off), 20,000 ticks. scripts/bench-lockstep runs it.
lcm_url: "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
seed: 1
clock: {mode: lockstep, tick: 0.05, end_time: 1000, master: p0, event_driven: false, barrier_timeout: 10}
processes:
  p0: {exec: floe-fixture}
  p1: {exec: floe-fixture, after: [p0]}
  p2: {exec: floe-fixture, after: [p0]}
  p3: {exec: floe-fixture, after: [p0]}
  p4: {exec: floe-fixture, after: [p0]}
