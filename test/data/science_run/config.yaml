# A small synthetic run folder's config (floe science / floe netcdf tests):
# a 60 x 40 x 10 m box with one Chla bump and a GP with fixed hyperparameters.
seed: 3
world:
  box: {x: [0, 60], y: [0, 40], z: [0, 10]}
  chla:
    blobs:
      - {center: [30, 20, 5], lengthscales: [15, 15, 3], amplitude: 1.5}
gp:
  hyperparameters: {signal_std: 0.5, lengthscales: [12, 12, 2.5], noise_std: 0.01}
  prior_mean: {type: constant, value: 0}
  filter: {box: {x: [0, 60], y: [0, 40], z: [0, 10]}, value_range: [-1, 100]}
report:
  hotspot_level: 0.8
