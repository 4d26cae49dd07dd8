# Randomized worlds around the paper's case study (config/under_ice.yaml):
# every key and distribution is documented in include/floe/world/campaign.hpp
# and config/README.md ("Campaign specs").
#   build/bin/floe campaign run config/campaigns/under_ice.yaml --out runs/campaign-under_ice --jobs 2
#   build/bin/floe campaign report runs/campaign-under_ice
base: ../under_ice.yaml
runs: 200
seed: 1

mission:
  end_time: 1200                 # s, as the paper
  planners: [adaptive, lawnmower]

ice:                             # fractal canopy (the paper: 2, 2, 2); its seed is the mission's seed
  h0: {uniform: [1.0, 3.0]}
  r0: {uniform: [1.0, 3.0]}
  rr: {uniform: [1.0, 3.0]}

ridges:                          # the paper: 2 ridges of 75 x 7.5 x 15 m, yaw 0
  count: {integer: [0, 4]}
  center: [{uniform: [0, 300]}, {uniform: [0, 300]}, 0]    # a ridge may cross the box edge
  yaw_deg: {uniform: [-90, 90]}
  semi_axes: [{uniform: [40, 90]}, {uniform: [5, 10]}, {uniform: [10, 15]}]

chla:                            # the paper: 3 blobs, [75, 75, 4] m, amplitude 1
  count: {integer: [1, 5]}
  center: [{uniform: [50, 280]}, {uniform: [50, 280]}, {uniform: [6, 14]}]
  lengthscales: [{uniform: [50, 100]}, {uniform: [50, 100]}, {uniform: [3, 6]}]
  amplitude: {uniform: [0.6, 1.2]}

start:                           # the paper: [20, 20, 12] m, heading 45 deg
  position: [{uniform: [20, 50]}, {uniform: [20, 50]}, {uniform: [10, 14]}]   # the planners' bounds start 16.4 m inside the box
  heading_deg: {uniform: [0, 90]}

sensors:
  chla_noise_std: {uniform: [0.001, 0.005]}   # mg/m^3 (the paper: 0.001)

near_miss: {ridge_value: 1.2, clearance_m: 5.5}
rules: {max_attempts: 100, grid_spacing: 5, min_reachable_fraction: 0.5}
engine: {timeout_s: 900, retries: 0}
