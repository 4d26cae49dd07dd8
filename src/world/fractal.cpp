// Multi-scale random displacement on regular lattices (see FractalIceParams
// in ice.hpp for the laws and what differs from the toolbox).
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "floe/core/random.hpp"
#include "floe/world/ice.hpp"
#include "grid_detail.hpp"

namespace floe::world {

namespace {

struct Lattice {
  double x0 = 0, y0 = 0, dx = 1, dy = 1;
  int nx = 1, ny = 1;
  std::vector<double> h, r;

  std::size_t index(int i, int j) const { return static_cast<std::size_t>(i) + static_cast<std::size_t>(nx) * j; }

  // Bilinear value of `v` (h or r) at (x, y), clamped at the lattice edge.
  double sample(const std::vector<double>& v, double x, double y) const {
    return detail::bilinear(v, x0, y0, dx, dy, nx, ny, x, y);
  }
};

Lattice covering_lattice(const MissionBox& box, double spacing) {
  Lattice l;
  l.x0 = box.min.x();
  l.y0 = box.min.y();
  l.dx = l.dy = spacing;
  l.nx = detail::nodes_to_cover(box.min.x(), box.max.x(), spacing);
  l.ny = detail::nodes_to_cover(box.min.y(), box.max.y(), spacing);
  l.h.assign(static_cast<std::size_t>(l.nx) * l.ny, 0.0);
  l.r.assign(l.h.size(), 0.0);
  return l;
}

}  // namespace

FractalField generate_fractal_field(const FractalIceParams& p, const MissionBox& box, double spacing_m,
                                    std::uint64_t seed) {
  if (!(spacing_m > 0) || !(p.lateral_unit_m > 0) || p.passes < 0 || !(box.max.x() > box.min.x()) ||
      !(box.max.y() > box.min.y()))
    throw std::invalid_argument("generate_fractal_field: need spacing > 0, lateral_unit > 0, passes >= 0, a non-empty box");
  core::Rng rng(seed);

  Lattice level = covering_lattice(box, p.lateral_unit_m);
  for (int j = 0; j < level.ny; ++j)
    for (int i = 0; i < level.nx; ++i) {
      const std::size_t k = level.index(i, j);
      level.h[k] = p.h0 + p.r0 * rng.normal();
      level.r[k] = p.r0 + p.rr * rng.normal();
    }

  for (int pass = 1; pass <= p.passes; ++pass) {
    const double shrink = std::pow(0.75, pass);  // lateral distance factor 0.75^k
    const double dh = std::pow(0.5, pass);       // noise factor 0.5^k
    Lattice next = covering_lattice(box, p.lateral_unit_m * shrink);
    for (int j = 0; j < next.ny; ++j)
      for (int i = 0; i < next.nx; ++i) {
        const double x = next.x0 + i * next.dx, y = next.y0 + j * next.dy;
        const std::size_t k = next.index(i, j);
        const double moved = shrink * (1.0 + rng.uniform());  // toolbox radius, units of s_0
        const double r = level.sample(level.r, x, y) + dh * p.rr * rng.normal();
        next.r[k] = r;
        next.h[k] = level.sample(level.h, x, y) + (dh / shrink) * moved * r * rng.normal();
      }
    level = std::move(next);
  }

  const Lattice grid = covering_lattice(box, spacing_m);
  FractalField out;
  out.x0 = grid.x0;
  out.y0 = grid.y0;
  out.dx = grid.dx;
  out.dy = grid.dy;
  out.nx = grid.nx;
  out.ny = grid.ny;
  out.height.resize(grid.h.size());
  out.roughness.resize(grid.h.size());
  for (int j = 0; j < grid.ny; ++j)
    for (int i = 0; i < grid.nx; ++i) {
      const double x = grid.x0 + i * grid.dx, y = grid.y0 + j * grid.dy;
      out.height[grid.index(i, j)] = level.sample(level.h, x, y);
      out.roughness[grid.index(i, j)] = level.sample(level.r, x, y);
    }
  return out;
}

}  // namespace floe::world
