// The ice canopy: ice draft t_ice(x, y) over the mission box.
//
// Frames and units: NED metres. The draft is positive down: the ice underside
// is at depth t_ice(x, y) >= 0 (t_ice = 0 is open water, the sea surface). A
// vehicle at depth z has vertical ice clearance a_ice = z - t_ice(x, y)
// (paper Section 4.2, the quantity an upward-looking DVL measures).
//
// Storage: a regular grid, node (i, j) at (x0 + i dx, y0 + j dy),
// i = 0..nx-1, j = 0..ny-1, value drafts[i + nx j].
// Lookup: bilinear interpolation in the cell containing (x, y):
//   fx = (x - x0)/dx, i = floor(fx), s = fx - i  (likewise j, u in y)
//   t_ice = (1-s)(1-u) T[i,j] + s(1-u) T[i+1,j] + (1-s)u T[i,j+1] + s u T[i+1,j+1]
// exact at the nodes and linear along grid lines. Outside the grid the query is
// clamped to the nearest grid edge (the field is extended constantly).
//
// Drift (optional, default zero): the whole canopy moves rigidly with a
// constant horizontal velocity v = drift (m/s, NED x/y), so
//   draft_at(x, y, t) = draft(x - v_x t, y - v_y t).
//
// CSV format (load_csv / save_csv / to_csv), one node per row:
//   x,y,draft          header (column order free; other columns are ignored)
//   0,0,1.93           x, y (m, NED) and draft (m, >= 0), finite numbers
//   2,0,2.05           ...
// The (x, y) pairs must be exactly the nodes of one regular grid with at least
// 2 distinct x and 2 distinct y values, each node once, rows in any order.
// The spacing in x (and y) is the median gap between consecutive distinct
// values; a value off that lattice (tolerance 1e-6 of the spacing), a repeated
// node, a negative or non-finite draft are InputErrors naming the file, the
// line and the column; a missing node names the file and the node.
//
// The fractal generator (generate_fractal) is documented at FractalIceParams.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "floe/world/box.hpp"

namespace floe::world {

// Parameters of the multi-scale random-displacement terrain of the Automatic
// Terrain Generator toolbox (T. McClure, MathWorks 2012, generate_terrain.m),
// used by the paper (Section 4.3) with h0 = r0 = rr = 2 m.
//
// The toolbox scatters points: n0 seed points with height h0 + r0 N and
// roughness r0 + rr N; at pass k = 1..n every point spawns 3 children at a
// random bearing and lateral distance d = 0.75^k (1 + U) (toolbox length
// units); a child gets roughness r = interp(r) + 0.5^k rr N and height
//   h = interp(h) + (0.5^k / 0.75^k) d r N = interp(h) + (2/3)^k d r N,
// with interp the linear interpolation of the parent points. N ~ N(0, 1),
// U ~ U[0, 1), all independent.
//
// floe keeps these laws and replaces the scattered points by a refinement on
// regular lattices (faithful in distribution of the increments, deterministic
// in layout):
//   level 0: lattice spacing s_0 = lateral_unit_m over the box (node (i, j) at
//            box.min + (i s_0, j s_0), enough nodes to cover the box); every
//            node draws h = h0 + r0 N, r = r0 + rr N.
//   level k = 1..passes: lattice spacing s_k = 0.75^k s_0 over the box; each
//            node takes h, r bilinearly interpolated from level k-1 (clamped
//            at the lattice edge), then, drawing U, N_r, N_h in that order,
//              d = 0.75^k (1 + U)                (distance moved, in units of s_0)
//              r = r + 0.5^k rr N_r
//              h = h + (2/3)^k d r N_h
//   output:  the level-`passes` heights bilinearly interpolated onto the
//            output grid (spacing from config), then clamped: draft >= 0.
// Nodes are visited row by row (j outer, i inner) with one std::mt19937_64
// seeded with `seed` and floe::core::Rng's Box-Muller normals, so a seed
// gives the same field on every platform.
// lateral_unit_m: in the toolbox the seeds are N(0, 1)-scattered and the
// output mesh spans about +-1.6 units, so on the paper's 300 m box one unit
// is about 95 m; floe uses 100 m. passes: the toolbox default n = 7 (finest
// lattice 13 m on the paper's box; later passes add < 1 cm of relief since
// the height noise falls as 0.5^k).
// Differences from the toolbox, on purpose: lattice nodes are not kept from
// one pass to the next (each level is re-drawn around the interpolated
// parent), and the toolbox's four far-away zero-valued anchor points of its
// interpolant are not reproduced (they only taper the field far outside the
// plotted mesh).
struct FractalIceParams {
  double h0 = 2.0;               // initial depth (m): mean seed draft
  double r0 = 2.0;               // initial roughness (m): seed draft spread and mean seed roughness
  double rr = 2.0;               // roughness of roughness (m)
  int passes = 7;                // refinement passes n
  double lateral_unit_m = 100.0; // seed lattice spacing s_0 (m)
};

// The generator's unclamped output: heights (m) and roughness (m) on the
// output grid, in IceCanopy node order. Exposed for the terrain statistics.
struct FractalField {
  double x0 = 0, y0 = 0, dx = 1, dy = 1;
  int nx = 0, ny = 0;
  std::vector<double> height;     // h, may be negative (before the clamp)
  std::vector<double> roughness;  // r, may be negative (its sign is immaterial: N is symmetric)
};
FractalField generate_fractal_field(const FractalIceParams& params, const MissionBox& box, double spacing_m,
                                    std::uint64_t seed);

class IceCanopy {
 public:
  // No ice: a single node with draft 0 (draft() is 0 everywhere).
  IceCanopy();
  // Throws std::invalid_argument on nx, ny < 1, dx, dy <= 0, a size mismatch
  // or a negative / non-finite draft (a programming error; files use load_csv).
  IceCanopy(double x0, double y0, double dx, double dy, int nx, int ny, std::vector<double> drafts);

  // Constant draft over the box (grid at `spacing_m`).
  static IceCanopy flat(const MissionBox& box, double spacing_m, double draft_m);
  // Grid covering the box: nodes at box.min + (i, j) spacing_m, nx = ceil(size_x / spacing) + 1.
  static IceCanopy generate_fractal(const FractalIceParams& params, const MissionBox& box, double spacing_m,
                                    std::uint64_t seed);
  // CSV format in the file comment. Throws floe::core::InputError.
  static IceCanopy load_csv(const std::string& path);
  static IceCanopy parse_csv(const std::string& text, const std::string& name);
  std::string to_csv() const;  // %.17g: parse_csv(to_csv()) reproduces the grid exactly
  void save_csv(const std::string& path) const;  // InputError when the file cannot be written

  // t_ice(x, y) (m, >= 0), bilinear, clamped at the grid edge. x, y NED (m).
  double draft(double x_m, double y_m) const;
  // t_ice at time t_s (s) of a canopy drifting with `drift`.
  double draft_at(double x_m, double y_m, double t_s) const {
    return draft(x_m - drift.x() * t_s, y_m - drift.y() * t_s);
  }

  double x0() const { return x0_; }
  double y0() const { return y0_; }
  double dx() const { return dx_; }
  double dy() const { return dy_; }
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  double node(int i, int j) const { return drafts_[static_cast<std::size_t>(i) + static_cast<std::size_t>(nx_) * j]; }
  const std::vector<double>& drafts() const { return drafts_; }
  double min_draft() const;
  double max_draft() const;
  double mean_draft() const;  // mean over the nodes

  Eigen::Vector2d drift = Eigen::Vector2d::Zero();  // canopy velocity (m/s), NED x, y

 private:
  double x0_ = 0, y0_ = 0, dx_ = 1, dy_ = 1;
  int nx_ = 1, ny_ = 1;
  std::vector<double> drafts_{0.0};
};

}  // namespace floe::world
