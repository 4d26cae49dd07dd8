// The true chlorophyll-a field (paper Section 4.4), mg/m^3, NED metres:
//   Chla(p) = sum_b A_b exp( -sum_i (p_i - c_b,i)^2 / l_b,i^2 )      (no factor 2)
// The paper's field: A = 1, l = [75, 75, 4] m, centres [250, 150, 12],
// [150, 250, 8], [250, 250, 10] m. It peaks at about 1.34 mg/m^3 near
// [234, 234, 10]; floe uses 1.0 mg/m^3 as the hotspot level (case-study.md).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "floe/world/box.hpp"

namespace floe::world {

struct ChlaBlob {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();              // c_b (m), NED
  Eigen::Vector3d lengthscales{75.0, 75.0, 4.0};                 // l_b (m), > 0
  double amplitude = 1.0;                                        // A_b (mg/m^3)
};

class ChlaField {
 public:
  ChlaField() = default;
  explicit ChlaField(std::vector<ChlaBlob> blobs) : blobs_(std::move(blobs)) {}
  static ChlaField paper();

  double value(const Eigen::Vector3d& p) const;  // mg/m^3
  // d Chla / d p (mg/m^3 per m): sum_b -2 A_b e_b (p - c_b) / l_b^2 componentwise.
  Eigen::Vector3d gradient(const Eigen::Vector3d& p) const;
  const std::vector<ChlaBlob>& blobs() const { return blobs_; }

 private:
  std::vector<ChlaBlob> blobs_;
};

// Fraction of the box volume where Chla >= level, estimated on the
// cell-centred grid of the box at `spacing` (m) (each cell counts its centre);
// the metrics' truth for "hotspot volume".
double fraction_above(const ChlaField& field, const MissionBox& box, double level, double spacing_m);

struct FieldMaximum {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // (m), NED
  double value = 0.0;                                  // mg/m^3
};
// Maximum of the field in the box: the best node of a grid at `spacing` (m)
// (nodes at box.min + k spacing, box faces included), then projected gradient
// ascent from it with a backtracking step, stopping when the step is < 1e-9 m.
// Finds the global maximum when the grid resolves the blobs (spacing well
// below the smallest lengthscale).
FieldMaximum locate_maximum(const ChlaField& field, const MissionBox& box, double spacing_m);

}  // namespace floe::world
