# Harder randomized worlds than under_ice.yaml, for the safety rules: more
# and longer ridges whose centres may lie outside the box (so they cross its
# faces), deeper ice keels (a thicker, rougher canopy leaves less water under
# it), starts anywhere along the south-west faces with any heading (some face
# out of the box: the start_cannot_turn rule), and noisier Chla sensing.
# Keys and distributions: include/floe/world/campaign.hpp, config/README.md.
#   build/bin/floe campaign run config/campaigns/under_ice_hard.yaml --out runs/campaign-hard --jobs 2
#   build/bin/floe campaign report runs/campaign-hard
base: ../under_ice.yaml
runs: 200
seed: 11

mission:
  end_time: 1200
  planners: [adaptive, lawnmower]

ice:                             # the paper: 2, 2, 2 (max draft ~5 m); here up to ~10 m keels
  h0: {uniform: [2.0, 4.0]}
  r0: {uniform: [2.0, 4.0]}
  rr: {uniform: [1.0, 3.0]}

ridges:
  count: {integer: [2, 4]}
  center: [{uniform: [-30, 330]}, {uniform: [-30, 330]}, 0]   # up to 30 m outside the box
  yaw_deg: {uniform: [-90, 90]}
  semi_axes: [{uniform: [50, 110]}, {uniform: [5, 12]}, {uniform: [12, 18]}]

chla:
  count: {integer: [1, 5]}
  center: [{uniform: [30, 270]}, {uniform: [30, 270]}, {uniform: [8, 16]}]
  lengthscales: [{uniform: [40, 100]}, {uniform: [40, 100]}, {uniform: [3, 6]}]
  amplitude: {uniform: [0.6, 1.2]}

start:
  position: [{uniform: [8, 60]}, {uniform: [8, 60]}, {uniform: [8, 16]}]
  heading_deg: {uniform: [0, 360]}

sensors:
  chla_noise_std: {uniform: [0.001, 0.01]}

near_miss: {ridge_value: 1.2, clearance_m: 5.5}
rules: {max_attempts: 100, grid_spacing: 5, min_reachable_fraction: 0.5}
engine: {timeout_s: 900, retries: 0}
