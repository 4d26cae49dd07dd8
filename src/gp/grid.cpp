#include "floe/gp/grid.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace floe::gp {

namespace {

std::vector<double> axis(double lo, double hi, int count) {
  if (count < 1) throw std::invalid_argument("gp grid: every count must be >= 1");
  std::vector<double> v(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) v[static_cast<std::size_t>(i)] = count == 1 ? lo : lo + (hi - lo) * i / (count - 1);
  return v;
}

GridPrediction evaluate(const GaussianProcess& gp, GridPrediction g) {
  const std::size_t total = g.x.size() * g.y.size() * g.z.size();
  g.mean.resize(total);
  g.variance.resize(total);
  constexpr std::size_t kBlock = 256;
  std::vector<double> xyz(3 * kBlock);
  std::vector<PointPrediction> out(kBlock);
  for (std::size_t start = 0; start < total; start += kBlock) {
    const std::size_t count = std::min(kBlock, total - start);
    for (std::size_t q = 0; q < count; ++q) {
      const std::size_t idx = start + q;
      const std::size_t i = idx % g.x.size(), j = (idx / g.x.size()) % g.y.size(), k = idx / (g.x.size() * g.y.size());
      xyz[3 * q] = g.x[i];
      xyz[3 * q + 1] = g.y[j];
      xyz[3 * q + 2] = g.z[k];
    }
    gp.predict_points(xyz.data(), count, Derivatives::None, out.data());
    for (std::size_t q = 0; q < count; ++q) {
      g.mean[start + q] = out[q].mean;
      g.variance[start + q] = out[q].variance;
    }
  }
  return g;
}

}  // namespace

GridPrediction predict_grid(const GaussianProcess& gp, const Eigen::Vector3d& min, const Eigen::Vector3d& max,
                            const Eigen::Vector3i& counts) {
  GridPrediction g;
  g.x = axis(min[0], max[0], counts[0]);
  g.y = axis(min[1], max[1], counts[1]);
  g.z = axis(min[2], max[2], counts[2]);
  return evaluate(gp, std::move(g));
}

GridPrediction predict_slices(const GaussianProcess& gp, const Eigen::Vector2d& min_xy, const Eigen::Vector2d& max_xy,
                              const Eigen::Vector2i& counts_xy, const std::vector<double>& depths) {
  if (depths.empty()) throw std::invalid_argument("gp slices: no depth given");
  GridPrediction g;
  g.x = axis(min_xy[0], max_xy[0], counts_xy[0]);
  g.y = axis(min_xy[1], max_xy[1], counts_xy[1]);
  g.z = depths;
  return evaluate(gp, std::move(g));
}

}  // namespace floe::gp
