# The vehicle loop alone: floe-sim (REMUS-100 on CVODE under the paper's ice
# canopy and ridges) and floe-control (constant-bearing guidance + PID)
# following a scripted reference, in lockstep.
#   build/bin/floe launch config/vehicle_loop.yaml
#   build/bin/floe launch config/vehicle_loop.yaml --set control.reference.scripted.kind=turn ...
lcm_url: "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
seed: 6               # a canopy with mean draft 2.1 m, max 5 m (see config/README.md)
clock: {mode: lockstep, tick: 0.05, end_time: 300, master: sim}

processes:
  sim:     {exec: floe-sim}
  control: {exec: floe-control, after: [sim]}

world: {}            # the paper's world: fractal ice h0 = r0 = rr = 2 m, two ridges, three Chla blobs

vehicle:
  initial: {position: [79.3, 79.3, 20], attitude_deg: [0, 0, -45], velocity: [2, 0, 0, 0, 0, 0],
            actuators: {rpm: 1200}}
  integrator: {method: adams, rtol: 1.0e-6, atol: 1.0e-6}   # ~2000x real time, 0.2 mm error over 60 s (vehicle_bench)

sim:
  rate: 20
  safety: {min_clearance: 5.0}

control:
  rate: 20
  guidance: {approach_speed_max: 1.0, delta: 5.0, kappa_i: 0.003}
  reference:
    source: scripted
    # A 100 m circle round the box centre at 20 m depth: below the ridges (15 m deep), clear of the ice.
    scripted: {kind: turn, centre: [150, 150], radius: 100, depth: 20, start_bearing_deg: 225,
               direction: starboard, speed: 2.0}
