// Map products: posterior mean and latent variance on a regular grid or on
// horizontal slices at given depths (NED metres, mg/m^3 and (mg/m^3)^2).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "floe/gp/gaussian_process.hpp"

namespace floe::gp {

struct GridPrediction {
  std::vector<double> x, y, z;   // axis coordinates (m)
  std::vector<double> mean;      // m(p), index(i, j, k)
  std::vector<double> variance;  // V(p)
  std::size_t index(std::size_t i, std::size_t j, std::size_t k) const { return i + x.size() * (j + y.size() * k); }
  Eigen::Vector3d point(std::size_t i, std::size_t j, std::size_t k) const { return {x[i], y[j], z[k]}; }
};

// counts[a] >= 1 points per axis, evenly spaced from min[a] to max[a] (a single
// point sits at min[a]). std::invalid_argument on counts < 1.
GridPrediction predict_grid(const GaussianProcess& gp, const Eigen::Vector3d& min, const Eigen::Vector3d& max,
                            const Eigen::Vector3i& counts);
// The same with explicit depths (z-slices).
GridPrediction predict_slices(const GaussianProcess& gp, const Eigen::Vector2d& min_xy, const Eigen::Vector2d& max_xy,
                              const Eigen::Vector2i& counts_xy, const std::vector<double>& depths);

}  // namespace floe::gp
