# floe's bloom-mapping mission on the paper's case study (Section 4): the same
# world, vehicle, safety rules and duration as config/paper.yaml (the paper
# exactly), with the map's hyperparameters learned online, a prior that says
# nothing about where the bloom is, and the LTP's bloom objective (maps where
# Chla crosses the hotspot level while seeking the peak). Five cooperating
# processes; every key is documented in config/README.md.
#   build/bin/floe launch config/under_ice.yaml
#   build/bin/floe launch config/under_ice.yaml --set clock.mode=realtime
#   build/bin/floe launch config/under_ice.yaml --set planner.kind=lawnmower
lcm_url: "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
seed: 6                  # draws the ice canopy (mean draft 2.1 m, max 5.0 m) and the sensor noise
clock:
  mode: lockstep
  tick: 0.05             # s; the simulator and controller run every tick
  end_time: 1200         # s, mission length (decided in case-study.md)
  time_warp: 1           # realtime mode only
  master: sim
  barrier_timeout: 20

processes:
  sim:     {exec: floe-sim}
  gp:      {exec: floe-gp,      after: [sim]}
  ltp:     {exec: floe-ltp,     after: [gp]}
  stp:     {exec: floe-stp,     after: [ltp]}
  control: {exec: floe-control, after: [stp]}

world:
  box: {x: [0, 300], y: [0, 300], z: [0, 30]}
  ice: {source: fractal, h0: 2.0, r0: 2.0, rr: 2.0, spacing: 2.0}
  ridges:
    - {center: [100, 100, 0], semi_axes: [75, 7.5, 15]}
    - {center: [150, 200, 0], semi_axes: [75, 7.5, 15]}
  chla:
    blobs:
      - {center: [250, 150, 12], lengthscales: [75, 75, 4], amplitude: 1.0}
      - {center: [150, 250, 8], lengthscales: [75, 75, 4], amplitude: 1.0}
      - {center: [250, 250, 10], lengthscales: [75, 75, 4], amplitude: 1.0}

vehicle:
  initial:                # case-study start: [20, 20, 12] m, heading 45 deg, at 2 m/s surge
    position: [20, 20, 12]
    attitude_deg: [0, 0, 45]
    velocity: [2, 0, 0, 0, 0, 0]
    actuators: {rpm: 1200}
  integrator: {method: adams, rtol: 1.0e-6, atol: 1.0e-6}   # ~2000x real time, 0.2 mm error over 60 s (vehicle_bench)

sim:
  rate: 20
  sensors:
    chla: {rate: 0.2, noise_std: 0.001}          # a sample every 5 s, sigma_y = 0.001 mg/m^3
    dvl: {rate: 1.0, max_range: 100}
    ridges: {rate: 1.0, all_known: true}          # ridge positions and shapes fully observable
    navigation: {rate: 20}                        # true state, no noise
  safety: {min_clearance: 5.0}                    # a_ice,max

planner:
  kind: adaptive
  # The paper's Table 1. The REMUS-100 turns at most 5.79 deg/s (floe vehicle envelope);
  # its bounds (r_deg [-4.74, 4.74], guidance delta 2, approach_speed_max 1.5, x, y [3, 297])
  # track to 0.9 m but sample less Chla here: README "Tracking, actuators and the planners' bounds".
  bounds: {x: [0, 300], y: [0, 300], z: [0, 30], theta_deg: [-15, 15], u: [2, 2], q_deg: [-8.6, 8.6], r_deg: [-8.6, 8.6]}
  min_clearance: 5.0
  clearance_margin: 1.0  # m: the vehicle stays within 0.60 m above the reference (summary tracking.max_shallower_m)
  ridge_margin: 12.0     # m on every semi-axis: >= 7.7 m from the paper's ridges; covers the vehicle running wide in turns
  box_margin: 1          # m: the planners keep 1 m inside every face (with 0 the vehicle touches the box floor, 0.00 m out); floe campaign flies auto (16.4 m, 4.4 m)
  lawnmower: {box_min: [30, 30], box_max: [270, 270], spacing: 50, depths: [10], along: north}

gp:
  rate: 5
  snapshot_period: 30
  map_period: 60
  # The paper's values until the first fit; from then on maximum likelihood on
  # the samples so far, every 60 s (non-blocking, applied 5 s after it starts).
  hyperparameters: {signal_std: 0.175, lengthscales: [125, 125, 6.3], noise_std: 0.001}
  # A constant prior mean carries no location (the paper's Gaussian bump at the
  # box centre says where the bloom is). 0: no chlorophyll where nothing was
  # measured, so unvisited water adds no bloom volume or inventory of its own,
  # only uncertainty (the science block's intervals).
  prior_mean: {type: constant, value: 0.0}
  # The lower bound on sigma keeps the first fits, on samples from water without
  # bloom (all near 0), from declaring the field flat (sigma 0.01, l 1000 m):
  # a floor on how much Chla varies, not on where.
  fit: {enabled: true, period_s: 60, starts: 4, bounds: {signal_std: [0.1, 10]}}

ltp:
  objective: bloom       # w_var V^2 + w_level L + w_mean(n) m^2 (planning/ltp_objective.hpp)
  level: 1.0             # the hotspot level L maps (report.hotspot_level)
  rate: 0.5              # T_ltp = 2 s
  steps: 20              # N_ltp
  weights: {variance: 1000, level_set: 100, mean_gain: 0.5, mean_exponent: 0.7, input: [1, 1, 1],
            input_rate: [0, 100, 100]}   # S: without it the plan switches q between +-8.6 deg/s every step (stern chatter)
  guesses: 8                 # alternative initial guesses (turn left/right, dive, climb, ...) besides the warm start
  alternatives_per_call: 1   # one of them per alternatives round, round-robin
  alternatives_every: 2      # a round every 2nd cycle (4 s): all 8 guesses every 32 s
  threads: 2                 # warm start and the alternative in parallel (the other processes wait at the barrier)
  solver: {max_iter: 500, tol: 1.0e-6, max_wall_time_s: 1.5}   # the wall bound applies in realtime only

stp:
  rate: 5                # T_stp = 0.2 s
  steps: 10              # N_stp
  tracking: [1, 1, 1]    # Gamma = I
  input_rate: [0, 5, 5]  # S: smooths the LTP's steps in q, r over ~1 s (S/Gamma T_stp)
  max_lead: 4            # m: the vehicle stays within ~4.4 m of the planner state
  certify_reference: true    # a feasible LTP reference is the STP optimum: no Ipopt call then
  solver: {max_iter: 200, tol: 1.0e-6, max_wall_time_s: 0.15}  # realtime only

control:
  rate: 20
  guidance: {approach_speed_max: 1.0, delta: 5.0, kappa_i: 0.003}
  reference: {source: planner}

report:
  settle_time: 30
  hotspot_level: 1.0
