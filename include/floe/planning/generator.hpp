// Random planning problems for tests and for measuring the multistart, in
// the setting of the paper's case study (Section 4):
//   - a vehicle path from the planner model: 2 m/s, random piecewise yaw
//     rates and depth targets, turning back from the x/y bounds and away
//     from the ridges (the look-ahead of fallback.hpp), within
//     [z_min + 1, z_hi - 1] m;
//   - n GP samples taken every 5 s (10 m) along it from the paper's Chla
//     field (sum of three Gaussians, Section 4.4) plus N(0, 0.001^2) noise;
//   - the problem's state: the path's end (pitch, heading as flown);
//   - ice draft uniform in [1, 3] m, clearance 5 m, the paper's two ridges,
//     Table 1 bounds, the paper's weights (w_mean = 5 n^0.7), N = 20, dt = 2 s.
// An STP problem has the same world, N = 10, dt = 0.2 s, a reference of 20
// inputs 2 s apart (smooth random yaw/pitch rates within the bounds) and an
// offset uniform in [0, 2) s.
// Deterministic for a seed (std::mt19937_64, own uniform/normal transforms).
#pragma once

#include <cstdint>

#include "floe/planning/problem.hpp"
#include "floe/planning/problem_file.hpp"

namespace floe::planning {

struct GeneratedLtp {
  LtpProblem problem;
  GpData gp;
};

struct GeneratedStp {
  StpProblem problem;
  GpData gp;
};

// The paper's Chla field (mg/m^3) at p (NED m).
double paper_chla(const Eigen::Vector3d& p);

GeneratedLtp generate_ltp(int samples, std::uint64_t seed);
GeneratedStp generate_stp(int samples, std::uint64_t seed);

}  // namespace floe::planning
