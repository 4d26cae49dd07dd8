// Planner problems: the data of one LTP or STP solve (paper Sections 3.2,
// 3.3, 4.2, 4.5; file format in shared/spec/planning-problem.md).
//
// Common to both planners, over the horizon k = 1..N (eta_0 = `state` fixed):
//   eta_{k} = f(eta_{k-1}, nu_{k-1}, dt)                     (model.hpp, RK4)
//   x_lo <= x_k <= x_hi, y, z, theta likewise; psi free       (state bounds)
//   u_lo <= u_k <= u_hi, q, r likewise                        (input bounds, k = 0..N-1)
//   z_k >= t_ice + a_ice,max  (ice draft + minimum clearance; paper 4.2 (1))
//   (p_k - c_i)^T P_i (p_k - c_i) >= 1, P_i = R_i diag(1/a^2, 1/b^2, 1/c^2) R_i^T
//                                  for every ridge i        (paper 4.2 (2))
// R_i turns by the ridge's yaw about the vertical (the paper's ridges have
// yaw 0: P_i diagonal; those are evaluated exactly as the axis-aligned form).
//
// LTP objective (paper (5), Q = diag(w_var, w_mean), R = diag(w_input)):
//   sum_{k=1..N} -(w_var V(p_k)^2 + w_mean m(p_k)^2) + sum_{k=0..N-1} nu_k^T R nu_k
// with m, V the GP posterior mean and latent variance at p_k = eta_k[0:3];
// the Bloom objective adds -w_level L(p_k) to each step (LtpObjective).
// STP objective (paper (6), Gamma = diag(w_tracking)):
//   sum_{j=0..N-1} (nu_j - nu_ref_j)^T Gamma (nu_j - nu_ref_j),
//   nu_ref_j = reference.inputs[min(floor((offset + j dt) / reference.dt), len - 1)].
// Both planners may add an input-rate penalty (not in the paper; off by
// default, S = 0):
//   sum_{k=0..N-1} (nu_k - nu_{k-1})^T S (nu_k - nu_{k-1}),  S = diag(input_rate),
// with nu_{-1} = previous_input, the input in force when the plan starts (no
// k = 0 term without it). It keeps the planned rates from switching between
// their bounds from one step to the next, which the vehicle cannot follow.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "floe/gp/gaussian_process.hpp"
#include "floe/planning/model.hpp"

namespace floe::planning {

struct Interval {
  double lo = 0.0;
  double hi = 0.0;
  double clamp(double v) const { return v < lo ? lo : (v > hi ? hi : v); }
  double violation(double v) const { return v < lo ? lo - v : (v > hi ? v - hi : 0.0); }
};

// Defaults: the paper's Table 1.
struct Bounds {
  Interval x{0.0, 300.0};           // north (m)
  Interval y{0.0, 300.0};           // east (m)
  Interval z{0.0, 30.0};            // depth (m)
  Interval theta{-0.261799, 0.261799};  // pitch (rad), |theta| < pi/2 required
  Interval u{2.0, 2.0};             // surge speed (m/s)
  Interval q{-0.150098, 0.150098};  // pitch rate (rad/s)
  Interval r{-0.150098, 0.150098};  // yaw rate (rad/s)
};

struct Ridge {
  Eigen::Vector3d center{100.0, 100.0, 0.0};    // NED (m)
  Eigen::Vector3d semi_axes{75.0, 7.5, 15.0};   // a, b, c along x, y, z (m) turned by yaw
  double yaw = 0.0;                              // rad about the vertical (NED: x toward y)
  // (p - c)^T P (p - c): >= 1 outside the ellipsoid.
  double level(const Eigen::Vector3d& p) const;
  // d level / d p and d2 level / d p2 (= 2 P, constant).
  Eigen::Vector3d gradient(const Eigen::Vector3d& p) const;
  Eigen::Matrix3d curvature() const;
};

struct Constraints {
  Bounds bounds;
  double ice_draft = 2.0;        // t_ice: ice thickness below the surface (m, depth)
  double min_clearance = 5.0;    // a_ice,max: required distance below the ice (m)
  std::vector<Ridge> ridges;

  // Ice recovery (StpPlannerSettings::ice_recovery): the ice bound at eta_k is
  // recovery_z_min[k-1] (m, <= z_min()) instead of z_min(); beyond its end,
  // and when empty (always, unless ice_recovery_bounds set it), z_min().
  std::vector<double> recovery_z_min;

  // Smallest admissible depth: max(z_lo, t_ice + a_ice,max) (m).
  double z_min() const;
  // The same at eta_k (k >= 1), after ice recovery; k = 0: z_min().
  double z_min_at(int k) const;
  // True when the box is empty (e.g. the ice margin lies below z_hi).
  bool bounds_empty() const;

  // Largest violation, in each constraint's own unit (m, rad, m/s, rad/s;
  // 1 - level for a ridge), over inputs nu_0..nu_{N-1} and states eta_1..eta_N.
  double max_violation(const InputMatrix& inputs, const StateMatrix& states) const;
  double max_state_violation(const State& eta) const;
  // The same maximum, with which constraint it is and where, for logs.
  struct Violation {
    double amount = 0.0;       // as max_violation (0: none)
    const char* what = "";     // "x", "y", "depth", "ice clearance", "pitch", "ridge", "u", "q", "r", "not finite"
    int ridge = -1;            // index into `ridges` for "ridge"
    int step = -1;             // k of nu_k for an input, of eta_k (1-based, as the rows above) for a state
    bool input = false;        // an input bound (u, q, r)
    // e.g. "ridge 1 by 0.11 at eta_3"; "none" when amount is 0.
    std::string describe() const;
  };
  Violation worst_violation(const InputMatrix& inputs, const StateMatrix& states) const;
  // Of eta_k (the ice bound z_min_at(k); k = 0: no recovery).
  Violation worst_state_violation(const State& eta, int k = 0) const;
  Input clamp_input(const Input& nu) const;
  InputMatrix clamp_inputs(const InputMatrix& inputs) const;  // every column by clamp_input
  State clamp_state(const State& eta) const;  // x, y, z, theta to the bounds (z to z_min() too)
};

struct Horizon {
  int steps = 20;    // N
  double dt = 2.0;   // s
};

// Ice recovery. When the planner state starts above the ice margin - a new
// DVL reading raised it - no plan meets z >= z_min() in the first steps and
// the STP is infeasible, however fast it could dive. Recovery bounds each
// eta_k by the steepest dive from eta_0 instead (u at its upper bound, pitch
// rate toward the lowest pitch, no yaw; depth d_k), less a quarter of that
// dive's descent so a plan has room:
//   z_k >= min(z_min(), d_k - 0.25 max(0, d_k - z_0) - 1 mm).
// Such a plan descends at least 3/4 as far as the steepest dive, never rises
// above min(z_0, d_k) - 1 mm, and tracks the LTP otherwise (d_k is the deepest
// any plan can be at step k). Returns the bounds for eta_1..eta_N, or an
// empty vector when the steepest dive meets z_min() at every step (then
// nothing is relaxed and the problem is the unrecovered one, bit for bit).
std::vector<double> ice_recovery_bounds(const State& initial, const Constraints& constraints, const Horizon& horizon);

// Which reward the LTP maximises (ltp_objective.hpp):
//   Paper: w_var V^2 + w_mean m^2                                  (paper eq. 5)
//   Bloom: w_var V^2 + w_level s 4 Phi(z) Phi(-z) + w_mean m^2,
//          s = sqrt(V + sigma_n^2), z = (m - level) / s           (level-set term)
enum class LtpObjective { Paper, Bloom };

struct LtpWeights {
  LtpObjective objective = LtpObjective::Paper;
  double level_set = 0.0;             // w_level (Bloom only)
  double level = 1.0;                 // the hotspot level (mg/m^3) whose crossing the Bloom term maps
  double variance = 1000.0;           // w_var
  double mean = 0.0;                  // w_mean (the paper's mission: 5 n^0.7)
  Eigen::Vector3d input{1.0, 1.0, 1.0};  // diag R
  Eigen::Vector3d input_rate = Eigen::Vector3d::Zero();  // diag S (per step; 0: no rate penalty)
};

struct LtpProblem {
  floe::gp::GaussianProcess gp;
  State state = State::Zero();        // eta_0
  Constraints constraints;
  Horizon horizon;
  LtpWeights weights;
  std::optional<InputMatrix> initial_inputs;  // 3 x N warm start
  std::optional<Input> previous_input;        // nu_{-1} of the rate penalty
};

struct StpReference {
  InputMatrix inputs;   // 3 x len, the LTP plan's inputs
  double dt = 2.0;      // s between reference inputs
  double offset = 0.0;  // s from the reference's first input to this STP's step 0
  // Column used at STP step j (the spec's rule).
  Eigen::Index index(int j, double stp_dt) const;
};

struct StpProblem {
  State state = State::Zero();
  Constraints constraints;
  Horizon horizon{10, 0.2};
  StpReference reference;
  Eigen::Vector3d tracking{1.0, 1.0, 1.0};  // diag Gamma
  Eigen::Vector3d input_rate = Eigen::Vector3d::Zero();  // diag S (per step; 0: no rate penalty)
  std::optional<Input> previous_input;      // nu_{-1} of the rate penalty (the input in force)
  std::optional<InputMatrix> initial_inputs;
};

// The spec's default initial guess: constant [u_lo, 0, 0] (0 clamped to the
// bounds), N columns.
InputMatrix default_initial_inputs(const Constraints& constraints, int steps);

// The STP's per-step reference inputs nu_ref_0 .. nu_ref_{N-1}.
InputMatrix stp_reference_inputs(const StpProblem& problem);

// Objectives on given inputs and their states eta_1..eta_N (the answer's
// `objective`, including the fixed u^2 input term).
double ltp_objective(const LtpProblem& problem, const InputMatrix& inputs, const StateMatrix& states);
double stp_objective(const StpProblem& problem, const InputMatrix& inputs);

}  // namespace floe::planning
