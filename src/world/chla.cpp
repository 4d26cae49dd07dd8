#include "floe/world/chla.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace floe::world {

ChlaField ChlaField::paper() {
  std::vector<ChlaBlob> b(3);
  b[0].center = {250.0, 150.0, 12.0};
  b[1].center = {150.0, 250.0, 8.0};
  b[2].center = {250.0, 250.0, 10.0};
  return ChlaField(std::move(b));
}

double ChlaField::value(const Eigen::Vector3d& p) const {
  double sum = 0.0;
  for (const auto& b : blobs_) sum += b.amplitude * std::exp(-(p - b.center).cwiseQuotient(b.lengthscales).squaredNorm());
  return sum;
}

Eigen::Vector3d ChlaField::gradient(const Eigen::Vector3d& p) const {
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  for (const auto& b : blobs_) {
    const Eigen::Vector3d d = p - b.center;
    const double e = b.amplitude * std::exp(-d.cwiseQuotient(b.lengthscales).squaredNorm());
    g += -2.0 * e * d.cwiseQuotient(b.lengthscales.cwiseProduct(b.lengthscales));
  }
  return g;
}

double fraction_above(const ChlaField& field, const MissionBox& box, double level, double spacing_m) {
  if (!(spacing_m > 0)) throw std::invalid_argument("fraction_above: spacing must be > 0");
  const Eigen::Vector3d size = box.size();
  long n[3];
  Eigen::Vector3d h;
  for (int i = 0; i < 3; ++i) {
    n[i] = std::max(1L, std::lround(size[i] / spacing_m));
    h[i] = size[i] / static_cast<double>(n[i]);  // cells tile the box exactly
  }
  long above = 0;
  for (long i = 0; i < n[0]; ++i)
    for (long j = 0; j < n[1]; ++j)
      for (long k = 0; k < n[2]; ++k) {
        const Eigen::Vector3d p = box.min + Eigen::Vector3d((i + 0.5) * h[0], (j + 0.5) * h[1], (k + 0.5) * h[2]);
        if (field.value(p) >= level) ++above;
      }
  return static_cast<double>(above) / static_cast<double>(n[0] * n[1] * n[2]);
}

FieldMaximum locate_maximum(const ChlaField& field, const MissionBox& box, double spacing_m) {
  if (!(spacing_m > 0)) throw std::invalid_argument("locate_maximum: spacing must be > 0");
  FieldMaximum best;
  best.value = -HUGE_VAL;
  const Eigen::Vector3d size = box.size();
  long n[3];
  for (int i = 0; i < 3; ++i) n[i] = static_cast<long>(std::floor(size[i] / spacing_m + 1e-9)) + 1;
  for (long i = 0; i < n[0]; ++i)
    for (long j = 0; j < n[1]; ++j)
      for (long k = 0; k < n[2]; ++k) {
        const Eigen::Vector3d p = (box.min + spacing_m * Eigen::Vector3d(i, j, k)).cwiseMin(box.max);
        const double v = field.value(p);
        if (v > best.value) best = {p, v};
      }
  // Projected gradient ascent; the step adapts (grow on success, halve on
  // failure) so the anisotropic blobs (75 m vs 4 m) do not need tuning.
  double step = spacing_m;
  for (int it = 0; it < 100000 && step > 1e-9; ++it) {
    const Eigen::Vector3d g = field.gradient(best.position);
    if (g.norm() == 0.0) break;
    const Eigen::Vector3d trial = (best.position + step * g.normalized()).cwiseMax(box.min).cwiseMin(box.max);
    const double v = field.value(trial);
    if (v > best.value) {
      best = {trial, v};
      step *= 1.5;
    } else {
      step *= 0.5;
    }
  }
  return best;
}

}  // namespace floe::world
