// Private helpers shared by the ice canopy and the terrain generator.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace floe::world::detail {

// Nodes needed to cover [lo, hi] from lo at `spacing` (the last node may lie
// beyond hi). The 1e-9 guard keeps 300/2 at 151 nodes despite rounding.
inline int nodes_to_cover(double lo, double hi, double spacing) {
  return static_cast<int>(std::ceil((hi - lo) / spacing - 1e-9)) + 1;
}

// Bilinear interpolation of v (node (i, j) at (x0 + i dx, y0 + j dy), value
// v[i + nx j]) at (x, y), with the query clamped into the grid. The cell is
// chosen so that the last node is reached with weight 1 (cell n-2, s = 1).
inline double bilinear(const std::vector<double>& v, double x0, double y0, double dx, double dy, int nx, int ny,
                       double x, double y) {
  double fx = nx > 1 ? std::clamp((x - x0) / dx, 0.0, static_cast<double>(nx - 1)) : 0.0;
  double fy = ny > 1 ? std::clamp((y - y0) / dy, 0.0, static_cast<double>(ny - 1)) : 0.0;
  if (std::isnan(fx)) fx = 0.0;  // a NaN query gives the corner value, not UB in the cast
  if (std::isnan(fy)) fy = 0.0;
  const int i = std::min(static_cast<int>(fx), std::max(nx - 2, 0));
  const int j = std::min(static_cast<int>(fy), std::max(ny - 2, 0));
  const double s = fx - i, u = fy - j;
  const int i1 = nx > 1 ? i + 1 : i, j1 = ny > 1 ? j + 1 : j;
  const auto at = [&](int a, int b) { return v[static_cast<std::size_t>(a) + static_cast<std::size_t>(nx) * b]; };
  return (1 - s) * (1 - u) * at(i, j) + s * (1 - u) * at(i1, j) + (1 - s) * u * at(i, j1) + s * u * at(i1, j1);
}

}  // namespace floe::world::detail
