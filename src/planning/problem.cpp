#include "floe/planning/problem.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "floe/planning/shooting_nlp.hpp"

namespace floe::planning {

namespace {
// p - c in the ridge's own axes (turned back by its yaw).
Eigen::Vector3d ridge_frame(const Ridge& r, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = p - r.center;
  const double c = std::cos(r.yaw), s = std::sin(r.yaw);
  return Eigen::Vector3d(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
}
}  // namespace

double Ridge::level(const Eigen::Vector3d& p) const {
  if (yaw == 0.0) return ((p - center).array() / semi_axes.array()).square().sum();
  return (ridge_frame(*this, p).array() / semi_axes.array()).square().sum();
}

Eigen::Vector3d Ridge::gradient(const Eigen::Vector3d& p) const {
  if (yaw == 0.0) return 2.0 * ((p - center).array() / semi_axes.array().square()).matrix();
  const Eigen::Vector3d g = 2.0 * (ridge_frame(*this, p).array() / semi_axes.array().square()).matrix();
  const double c = std::cos(yaw), s = std::sin(yaw);
  return Eigen::Vector3d(c * g.x() - s * g.y(), s * g.x() + c * g.y(), g.z());
}

Eigen::Matrix3d Ridge::curvature() const {
  const double c = std::cos(yaw), s = std::sin(yaw);
  Eigen::Matrix3d rot;
  rot << c, -s, 0, s, c, 0, 0, 0, 1;
  const Eigen::Vector3d inv = (2.0 / semi_axes.array().square()).matrix();
  return rot * inv.asDiagonal() * rot.transpose();
}

double Constraints::z_min() const { return std::max(bounds.z.lo, ice_draft + min_clearance); }

namespace {
// The ice level (t_ice + a_ice,max, recovery applied) at eta_k.
double ice_level_at(const Constraints& c, int k) {
  const double level = c.ice_draft + c.min_clearance;
  if (k < 1 || k > static_cast<int>(c.recovery_z_min.size())) return level;
  return std::min(level, c.recovery_z_min[static_cast<std::size_t>(k - 1)]);
}
}  // namespace

double Constraints::z_min_at(int k) const { return std::max(bounds.z.lo, ice_level_at(*this, k)); }

std::vector<double> ice_recovery_bounds(const State& initial, const Constraints& c, const Horizon& horizon) {
  const Bounds& b = c.bounds;
  const double z_min = c.z_min();
  std::vector<double> bounds(static_cast<std::size_t>(std::max(0, horizon.steps)));
  State dive = initial;
  bool needed = false;
  for (int k = 1; k <= horizon.steps; ++k) {
    const Input nu(b.u.hi, b.q.clamp((b.theta.lo - dive[3]) / horizon.dt), b.r.clamp(0.0));
    dive = rk4_step(dive, nu, horizon.dt);
    needed = needed || dive[2] < z_min;
    const double room = 0.25 * std::max(0.0, dive[2] - initial[2]) + 1e-3;
    bounds[static_cast<std::size_t>(k - 1)] = std::min(z_min, dive[2] - room);
  }
  if (!needed) bounds.clear();
  return bounds;
}

bool Constraints::bounds_empty() const {
  const Bounds& b = bounds;
  return b.x.lo > b.x.hi || b.y.lo > b.y.hi || z_min() > b.z.hi || b.theta.lo > b.theta.hi || b.u.lo > b.u.hi ||
         b.q.lo > b.q.hi || b.r.lo > b.r.hi;
}

Constraints::Violation Constraints::worst_state_violation(const State& eta, int k) const {
  Violation w;
  const auto consider = [&w](double amount, const char* what, int ridge = -1) {
    if (amount > w.amount) w = Violation{amount, what, ridge, -1};
  };
  consider(bounds.x.violation(eta[0]), "x");
  consider(bounds.y.violation(eta[1]), "y");
  consider(bounds.z.violation(eta[2]), "depth");
  consider(ice_level_at(*this, k) - eta[2], "ice clearance");
  consider(bounds.theta.violation(eta[3]), "pitch");
  for (std::size_t i = 0; i < ridges.size(); ++i)
    consider(1.0 - ridges[i].level(eta.head<3>()), "ridge", static_cast<int>(i));
  return w;
}

double Constraints::max_state_violation(const State& eta) const { return worst_state_violation(eta).amount; }

Constraints::Violation Constraints::worst_violation(const InputMatrix& inputs, const StateMatrix& states) const {
  // NaN anywhere is the worst violation there is.
  if (!inputs.allFinite() || !states.allFinite()) return Violation{INFINITY, "not finite", -1, -1};
  Violation w;
  const auto consider = [&w](double amount, const char* what, int step) {
    if (amount > w.amount) w = Violation{amount, what, -1, step, true};
  };
  for (Eigen::Index k = 0; k < inputs.cols(); ++k) {
    consider(bounds.u.violation(inputs(0, k)), "u", static_cast<int>(k));
    consider(bounds.q.violation(inputs(1, k)), "q", static_cast<int>(k));
    consider(bounds.r.violation(inputs(2, k)), "r", static_cast<int>(k));
  }
  for (Eigen::Index k = 0; k < states.cols(); ++k) {
    Violation v = worst_state_violation(states.col(k), static_cast<int>(k) + 1);
    if (v.amount > w.amount) {
      v.step = static_cast<int>(k) + 1;
      w = v;
    }
  }
  return w;
}

double Constraints::max_violation(const InputMatrix& inputs, const StateMatrix& states) const {
  return worst_violation(inputs, states).amount;
}

std::string Constraints::Violation::describe() const {
  if (!(amount > 0.0)) return "none";
  std::ostringstream s;
  s << what;
  if (ridge >= 0) s << ' ' << ridge + 1;
  s << " by " << std::setprecision(3) << amount;
  if (step >= 0) {
    s << " at " << (input ? "nu_" : "eta_") << step;
  }
  return s.str();
}

Input Constraints::clamp_input(const Input& nu) const {
  return Input(bounds.u.clamp(nu[0]), bounds.q.clamp(nu[1]), bounds.r.clamp(nu[2]));
}

InputMatrix Constraints::clamp_inputs(const InputMatrix& inputs) const {
  InputMatrix out(3, inputs.cols());
  for (Eigen::Index k = 0; k < inputs.cols(); ++k) out.col(k) = clamp_input(inputs.col(k));
  return out;
}

State Constraints::clamp_state(const State& eta) const {
  State s = eta;
  s[0] = bounds.x.clamp(s[0]);
  s[1] = bounds.y.clamp(s[1]);
  s[2] = Interval{z_min(), std::max(z_min(), bounds.z.hi)}.clamp(s[2]);
  s[3] = bounds.theta.clamp(s[3]);
  return s;
}

Eigen::Index StpReference::index(int j, double stp_dt) const {
  const double t = (offset + j * stp_dt) / dt;
  const Eigen::Index last = inputs.cols() - 1;
  const double i = std::floor(t);
  if (!(i >= 0.0)) return 0;
  return i >= static_cast<double>(last) ? last : static_cast<Eigen::Index>(i);
}

InputMatrix default_initial_inputs(const Constraints& constraints, int steps) {
  InputMatrix inputs(3, steps);
  const Input nu = constraints.clamp_input(Input(constraints.bounds.u.lo, 0.0, 0.0));
  for (int k = 0; k < steps; ++k) inputs.col(k) = nu;
  return inputs;
}

InputMatrix stp_reference_inputs(const StpProblem& problem) {
  InputMatrix ref(3, problem.horizon.steps);
  for (int j = 0; j < problem.horizon.steps; ++j)
    ref.col(j) = problem.reference.inputs.col(problem.reference.index(j, problem.horizon.dt));
  return ref;
}

double ltp_objective(const LtpProblem& problem, const InputMatrix& inputs, const StateMatrix& states) {
  return shooting_objective(make_shooting_problem(problem), inputs, states);
}

double stp_objective(const StpProblem& problem, const InputMatrix& inputs) {
  const ShootingProblem s = make_shooting_problem(problem);
  return shooting_objective(s, inputs, StateMatrix(5, problem.horizon.steps));
}

}  // namespace floe::planning
