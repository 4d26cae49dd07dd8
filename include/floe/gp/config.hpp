// The `gp` block of a run configuration (defaults = the paper's mission,
// shared/spec/case-study.md "Spatial model"):
//
//   gp:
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
#pragma once

#include "floe/core/config.hpp"
#include "floe/gp/fit.hpp"
#include "floe/gp/gaussian_process.hpp"

namespace floe::gp {

struct GpConfig {
  Hyperparameters hyper;
  PriorMean prior;
  GpOptions options;
  FitOptions fit;
  GpConfig();  // the mission defaults (Gaussian prior, box, value range, budget 2000)
};

// Reads the block through a reader positioned on it (ConfigError naming the key).
void load_gp_config(floe::core::ConfigReader reader, GpConfig& config);

// The (empty) model a configuration describes.
GaussianProcess make_gp(const GpConfig& config);

}  // namespace floe::gp
