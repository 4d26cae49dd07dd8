#include "floe/planning/problem.hpp"

#include <algorithm>
#include <cmath>

#include "floe/planning/shooting_nlp.hpp"

namespace floe::planning {

double Ridge::level(const Eigen::Vector3d& p) const {
  return ((p - center).array() / semi_axes.array()).square().sum();
}

double Constraints::z_min() const { return std::max(bounds.z.lo, ice_draft + min_clearance); }

bool Constraints::bounds_empty() const {
  const Bounds& b = bounds;
  return b.x.lo > b.x.hi || b.y.lo > b.y.hi || z_min() > b.z.hi || b.theta.lo > b.theta.hi || b.u.lo > b.u.hi ||
         b.q.lo > b.q.hi || b.r.lo > b.r.hi;
}

double Constraints::max_state_violation(const State& eta) const {
  double v = 0.0;
  v = std::max(v, bounds.x.violation(eta[0]));
  v = std::max(v, bounds.y.violation(eta[1]));
  v = std::max(v, bounds.z.violation(eta[2]));
  v = std::max(v, ice_draft + min_clearance - eta[2]);
  v = std::max(v, bounds.theta.violation(eta[3]));
  for (const Ridge& ridge : ridges) v = std::max(v, 1.0 - ridge.level(eta.head<3>()));
  return v;
}

double Constraints::max_violation(const InputMatrix& inputs, const StateMatrix& states) const {
  double v = 0.0;
  for (Eigen::Index k = 0; k < inputs.cols(); ++k) {
    v = std::max(v, bounds.u.violation(inputs(0, k)));
    v = std::max(v, bounds.q.violation(inputs(1, k)));
    v = std::max(v, bounds.r.violation(inputs(2, k)));
  }
  for (Eigen::Index k = 0; k < states.cols(); ++k) v = std::max(v, max_state_violation(states.col(k)));
  // NaN anywhere is the worst violation there is.
  if (!inputs.allFinite() || !states.allFinite()) return INFINITY;
  return v;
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
