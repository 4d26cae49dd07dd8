// The `gp` block of a run configuration (defaults = the paper's mission,
// shared/spec/case-study.md "Spatial model"):
//
//   gp:
//     rate: 5                 # Hz: floe-gp takes in new samples, publishes a delta
//     snapshot_period: 30     # s between GP_MODEL snapshots (a replica is in sync within this)
//     map_period: 60          # s between GP_MAP products (0: none)
//     map_grid: [16, 16, 7]   # GP_MAP points along x, y, z over the filter box
//     fit_apply_delay: 5      # s: a hyperparameter fit started at t is applied at t + this
//     hyperparameters: {signal_std: 0.175, lengthscales: [125, 125, 6.3], noise_std: 0.001}
//     prior_mean: {type: gaussian, amplitude: 1.0, center: [150, 150, 10], lengthscales: [125, 125, 6.3]}
//                 # or {type: constant, value: 0}
//     numerics: {jitter_ratio: 1.0e-8, min_pivot_ratio: 0.5, duplicate_policy: merge,   # merge|skip|refactor
//                jitter_growth: 10, max_jitter_ratio: 1.0e-3}
//     budget: {max_samples: 2000, removal: oldest}                                        # oldest|least_informative
//     filter: {box: {x: [0, 300], y: [0, 300], z: [0, 30]}, value_range: [-0.1, 100]}
//     fit: {enabled: false, period_s: 60, starts: 4, seed: 1, learn_noise: false, max_evaluations: 200,
//           bounds: {signal_std: [0.01, 10], lengthscale: [1, 1000], noise_std: [1.0e-4, 1]}}
//
// Every key is optional; unknown keys are errors. Units: m, mg/m^3, s.
// The first five keys schedule floe-gp (the model does not use them); the
// planners read the same block for their replicas, so that a replica's
// options are the master's.
#pragma once

#include <array>

#include "floe/core/config.hpp"
#include "floe/gp/fit.hpp"
#include "floe/gp/gaussian_process.hpp"

namespace floe::gp {

// The whole `gp:` block, read by load_gp_config alone. Each YAML key is the
// field's name (the model's sub-blocks: hyperparameters, prior_mean,
// numerics, budget, filter -> options, fit).
struct GpConfig {
  double rate = 5.0;                       // Hz, [1e-3, 1000]: floe-gp's update task (samples in, a delta out)
  double snapshot_period = 30.0;           // s, [0.01, 1e6]: between GP_MODEL snapshots
  double map_period = 60.0;                // s, [0, 1e6]: between GP_MAP products; 0: none
  std::array<double, 3> map_grid{16, 16, 7};  // points along x, y, z of GP_MAP, whole numbers in [1, 200]
  double fit_apply_delay = 5.0;            // s, [0, 1e6]: a fit started at t takes effect at t + this
  Hyperparameters hyper;                   // hyperparameters: {signal_std, lengthscales, noise_std}
  PriorMean prior;                         // prior_mean: {type: gaussian | constant, ...}
  GpOptions options;                       // numerics, budget, filter
  FitOptions fit;                          // fit: {enabled, period_s, ...}
  GpConfig();  // the mission defaults (Gaussian prior, box, value range, budget 2000)
};

// Reads every key of the block through a reader positioned on it and
// finishes it (ConfigError naming the key).
void load_gp_config(floe::core::ConfigReader reader, GpConfig& config);

// The (empty) model a configuration describes.
GaussianProcess make_gp(const GpConfig& config);

}  // namespace floe::gp
