#include "floe/planning/shooting_nlp.hpp"

#include "floe/planning/ltp_objective.hpp"

#include <IpIpoptData.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace floe::planning {

namespace {

constexpr double kInf = 2e19;  // above Ipopt's nlp_upper_bound_inf (1e19): no bound

// Structurally nonzero d f_i / d w_j (see the header).
const std::vector<int>& jacobian_pattern(int row) {
  static const std::vector<int> kPattern[5] = {
      {kWTheta, kWPsi, kWU, kWQ, kWR},
      {kWTheta, kWPsi, kWU, kWQ, kWR},
      {kWTheta, kWU, kWQ},
      {kWTheta, kWQ},
      {kWTheta, kWPsi, kWQ, kWR},
  };
  return kPattern[row];
}

}  // namespace

// ---- problem construction ---------------------------------------------------

namespace {

ShootingProblem common_part(const State& state, const Horizon& horizon, const Constraints& constraints) {
  ShootingProblem s;
  s.initial_state = state;
  s.steps = horizon.steps;
  s.dt = horizon.dt;
  s.constraints = constraints;
  return s;
}

}  // namespace

ShootingProblem make_shooting_problem(const LtpProblem& problem, int gp_threads) {
  ShootingProblem s = common_part(problem.state, problem.horizon, problem.constraints);
  s.input_weights = problem.weights.input;
  s.input_rate_weights = problem.weights.input_rate;
  s.previous_input = problem.previous_input;
  s.input_reference = InputMatrix::Zero(3, problem.horizon.steps);
  s.position_cost = std::make_shared<GpRewardCost>(problem.gp, problem.weights, gp_threads);
  return s;
}

ShootingProblem make_shooting_problem(const StpProblem& problem) {
  ShootingProblem s = common_part(problem.state, problem.horizon, problem.constraints);
  s.input_weights = problem.tracking;
  s.input_rate_weights = problem.input_rate;
  s.previous_input = problem.previous_input;
  s.input_reference = stp_reference_inputs(problem);
  return s;
}

double input_objective(const ShootingProblem& problem, const InputMatrix& inputs) {
  double f = 0.0;
  for (int k = 0; k < problem.steps; ++k) {
    const Input d = inputs.col(k) - problem.input_reference.col(k);
    f += d.dot(problem.input_weights.cwiseProduct(d));
  }
  if (problem.has_input_rate()) f += input_rate_objective(problem, inputs);
  return f;
}

double shooting_objective(const ShootingProblem& problem, const InputMatrix& inputs, const StateMatrix& states) {
  double f = input_objective(problem, inputs);
  if (problem.position_cost) {
    Eigen::VectorXd values;
    Eigen::Matrix3Xd gradients;
    std::vector<Eigen::Matrix3d> hessians;
    problem.position_cost->evaluate(states.topRows<3>(), 0, values, gradients, hessians);
    f += values.sum();
  }
  return f;
}

// ---- input-rate term ---------------------------------------------------------
// sum_{k=k0..N-1} d_k^T S d_k, d_k = nu_k - nu_{k-1}, nu_{-1} = previous_input
// (k0 = 0) or no k = 0 term (k0 = 1). Gradient: +2 S d_k on nu_k, -2 S d_k on
// nu_{k-1}. Hessian: 2 S on nu_k's diagonal once per difference nu_k is in,
// -2 S at (nu_k, nu_{k-1}).

namespace {

int rate_first_step(const ShootingProblem& problem) { return problem.previous_input ? 0 : 1; }

}  // namespace

double input_rate_objective(const ShootingProblem& problem, const InputMatrix& inputs) {
  double f = 0.0;
  if (!problem.has_input_rate()) return f;
  for (int k = rate_first_step(problem); k < problem.steps; ++k) {
    const Input d = inputs.col(k) - (k == 0 ? *problem.previous_input : Input(inputs.col(k - 1)));
    f += d.dot(problem.input_rate_weights.cwiseProduct(d));
  }
  return f;
}

double ShootingNlp::input_rate_value(const Number* x) const {
  double f = 0.0;
  for (int k = rate_first_step(problem_); k < problem_.steps; ++k) {
    const Input d = input_at(x, k) - (k == 0 ? *problem_.previous_input : input_at(x, k - 1));
    f += d.dot(problem_.input_rate_weights.cwiseProduct(d));
  }
  return f;
}

void ShootingNlp::add_input_rate_gradient(const Number* x, Number* grad_f) const {
  for (int k = rate_first_step(problem_); k < problem_.steps; ++k) {
    const Input d = input_at(x, k) - (k == 0 ? *problem_.previous_input : input_at(x, k - 1));
    const Input g = 2.0 * problem_.input_rate_weights.cwiseProduct(d);
    Eigen::Map<Input>(grad_f + input_index(k)) += g;
    if (k >= 1) Eigen::Map<Input>(grad_f + input_index(k - 1)) -= g;
  }
}

void ShootingNlp::add_input_rate_hessian_diagonal(int k, double obj_factor, Eigen::Matrix<double, 5, 5>& h) const {
  const int differences = (k >= rate_first_step(problem_) ? 1 : 0) + (k + 1 < problem_.steps ? 1 : 0);
  for (int j = 0; j < 3; ++j) h(kWU + j, kWU + j) += obj_factor * 2.0 * differences * problem_.input_rate_weights[j];
}

void ShootingNlp::write_input_rate_hessian_offdiagonal(double obj_factor, Number* values) const {
  Index e = hess_rate_offset_;
  for (int k = 1; k < problem_.steps; ++k)
    for (int j = 0; j < 3; ++j) values[e++] = -obj_factor * 2.0 * problem_.input_rate_weights[j];
}

// ---- TNLP -------------------------------------------------------------------

ShootingNlp::ShootingNlp(ShootingProblem problem, InputMatrix initial_inputs, StateMatrix initial_states)
    : problem_(std::move(problem)), init_inputs_(std::move(initial_inputs)), init_states_(std::move(initial_states)) {
  const int n = problem_.steps;
  if (n < 1 || init_inputs_.cols() != n || init_states_.cols() != n || problem_.input_reference.cols() != n)
    throw std::invalid_argument("ShootingNlp: inconsistent horizon sizes");
  dyn_.resize(static_cast<std::size_t>(n));
  positions_.resize(3, n);
  build_structure();
}

ShootingNlp::Index ShootingNlp::num_constraints() const {
  return static_cast<Index>(5 * problem_.steps + problem_.steps * static_cast<int>(problem_.constraints.ridges.size()));
}

void ShootingNlp::build_structure() {
  const int n = problem_.steps;
  const int nr = static_cast<int>(problem_.constraints.ridges.size());
  auto w_column = [](int k, int j) -> Index {
    return j <= kWPsi ? state_index(k) + 3 + j : input_index(k) + (j - kWU);
  };

  jac_rows_.clear();
  jac_cols_.clear();
  jac_step_offset_.assign(static_cast<std::size_t>(n), 0);
  for (int k = 0; k < n; ++k) {
    jac_step_offset_[static_cast<std::size_t>(k)] = static_cast<Index>(jac_rows_.size());
    for (int i = 0; i < 5; ++i) {
      const Index row = 5 * k + i;
      jac_rows_.push_back(row);
      jac_cols_.push_back(state_index(k + 1) + i);
      if (k >= 1 && i < 3) {
        jac_rows_.push_back(row);
        jac_cols_.push_back(state_index(k) + i);
      }
      for (const int j : jacobian_pattern(i)) {
        if (k == 0 && j <= kWPsi) continue;  // theta_0, psi_0 are data
        jac_rows_.push_back(row);
        jac_cols_.push_back(w_column(k, j));
      }
    }
  }
  for (int k = 1; k <= n; ++k)
    for (int r = 0; r < nr; ++r)
      for (int c = 0; c < 3; ++c) {
        jac_rows_.push_back(5 * n + (k - 1) * nr + r);
        jac_cols_.push_back(state_index(k) + c);
      }

  // A yawed ridge couples x and y in the curvature: the full 3x3 block then.
  bool yawed = false;
  for (const Ridge& r : problem_.constraints.ridges) yawed = yawed || r.yaw != 0.0;
  position_hessian_full_ = static_cast<bool>(problem_.position_cost) || yawed;
  position_hessian_diag_ = !position_hessian_full_ && nr > 0;
  hess_rows_.clear();
  hess_cols_.clear();
  hess_step_offset_.assign(static_cast<std::size_t>(n), 0);
  for (int k = 0; k < n; ++k) {
    hess_step_offset_[static_cast<std::size_t>(k)] = static_cast<Index>(hess_rows_.size());
    const int first = k == 0 ? kWU : kWTheta;
    // w's variables have increasing indices, so a >= b is the lower triangle.
    for (int a = first; a < 5; ++a)
      for (int b = first; b <= a; ++b) {
        hess_rows_.push_back(w_column(k, a));
        hess_cols_.push_back(w_column(k, b));
      }
  }
  hess_pos_offset_.assign(static_cast<std::size_t>(n), 0);
  for (int k = 1; k <= n; ++k) {
    hess_pos_offset_[static_cast<std::size_t>(k - 1)] = static_cast<Index>(hess_rows_.size());
    const Index base = state_index(k);
    if (position_hessian_full_) {
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b <= a; ++b) {
          hess_rows_.push_back(base + a);
          hess_cols_.push_back(base + b);
        }
    } else if (position_hessian_diag_) {
      for (int a = 0; a < 3; ++a) {
        hess_rows_.push_back(base + a);
        hess_cols_.push_back(base + a);
      }
    }
  }
  // The rate term couples nu_k and nu_{k-1} (declared only when it is on, so
  // a problem without it has the structure it always had).
  hess_rate_offset_ = static_cast<Index>(hess_rows_.size());
  if (problem_.has_input_rate())
    for (int k = 1; k < n; ++k)
      for (int j = 0; j < 3; ++j) {
        hess_rows_.push_back(input_index(k) + j);
        hess_cols_.push_back(input_index(k - 1) + j);
      }
}

Eigen::VectorXd ShootingNlp::pack(const InputMatrix& inputs, const StateMatrix& states) const {
  Eigen::VectorXd x(num_variables());
  for (int k = 0; k < problem_.steps; ++k) {
    x.segment<3>(input_index(k)) = inputs.col(k);
    x.segment<5>(state_index(k + 1)) = states.col(k);
  }
  return x;
}

void ShootingNlp::unpack(const Number* x, InputMatrix& inputs, StateMatrix& states) const {
  inputs.resize(3, problem_.steps);
  states.resize(5, problem_.steps);
  for (int k = 0; k < problem_.steps; ++k) {
    inputs.col(k) = input_at(x, k);
    states.col(k) = state_at(x, k + 1);
  }
}

State ShootingNlp::state_at(const Number* x, int k) const {
  if (k == 0) return problem_.initial_state;
  return Eigen::Map<const State>(x + state_index(k));
}

Input ShootingNlp::input_at(const Number* x, int k) const { return Eigen::Map<const Input>(x + input_index(k)); }

bool ShootingNlp::get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& index_style) {
  n = num_variables();
  m = num_constraints();
  nnz_jac_g = jacobian_nonzeros();
  nnz_h_lag = hessian_nonzeros();
  index_style = C_STYLE;
  return true;
}

bool ShootingNlp::get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) {
  if (n != num_variables() || m != num_constraints()) return false;
  const Constraints& c = problem_.constraints;
  const Bounds& b = c.bounds;
  for (int k = 0; k < problem_.steps; ++k) {
    const Index iu = input_index(k);
    x_l[iu] = b.u.lo, x_u[iu] = b.u.hi;
    x_l[iu + 1] = b.q.lo, x_u[iu + 1] = b.q.hi;
    x_l[iu + 2] = b.r.lo, x_u[iu + 2] = b.r.hi;
    const Index is = state_index(k + 1);
    x_l[is] = b.x.lo, x_u[is] = b.x.hi;
    x_l[is + 1] = b.y.lo, x_u[is + 1] = b.y.hi;
    x_l[is + 2] = c.z_min_at(k + 1), x_u[is + 2] = b.z.hi;
    x_l[is + 3] = b.theta.lo, x_u[is + 3] = b.theta.hi;
    x_l[is + 4] = -kInf, x_u[is + 4] = kInf;
  }
  for (Index i = 0; i < 5 * problem_.steps; ++i) g_l[i] = g_u[i] = 0.0;
  for (Index i = 5 * problem_.steps; i < m; ++i) g_l[i] = 1.0, g_u[i] = kInf;
  return true;
}

bool ShootingNlp::get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U, Index m,
                                     bool init_lambda, Number* lambda) {
  if ((init_z || init_lambda) && !write_warm_start(n, init_z, z_L, z_U, m, init_lambda, lambda)) return false;
  if (init_x) {
    const Eigen::VectorXd x0 = pack(init_inputs_, init_states_);
    for (Index i = 0; i < n; ++i) x[i] = x0[i];
  }
  return true;
}

void ShootingNlp::invalidate(bool new_x) {
  if (!new_x) return;
  cost_order_ = -1;
  dynamics_current_ = false;
}

void ShootingNlp::update_cost(const Number* x, int order) {
  if (!problem_.position_cost || cost_order_ >= order) return;
  for (int k = 1; k <= problem_.steps; ++k) positions_.col(k - 1) = Eigen::Map<const Eigen::Vector3d>(x + state_index(k));
  problem_.position_cost->evaluate(positions_, order, cost_values_, cost_gradients_, cost_hessians_);
  cost_order_ = order;
}

void ShootingNlp::update_dynamics(const Number* x) {
  if (dynamics_current_) return;
  for (int k = 0; k < problem_.steps; ++k)
    rk4_step_derivatives(state_at(x, k), input_at(x, k), problem_.dt, false, dyn_[static_cast<std::size_t>(k)]);
  dynamics_current_ = true;
}

bool ShootingNlp::eval_f(Index, const Number* x, bool new_x, Number& obj_value) {
  invalidate(new_x);
  update_cost(x, 0);
  double f = 0.0;
  for (int k = 0; k < problem_.steps; ++k) {
    const Input d = input_at(x, k) - problem_.input_reference.col(k);
    f += d.dot(problem_.input_weights.cwiseProduct(d));
  }
  if (problem_.position_cost) f += cost_values_.sum();
  if (problem_.has_input_rate()) f += input_rate_value(x);
  obj_value = f;
  return std::isfinite(f);
}

bool ShootingNlp::eval_grad_f(Index n, const Number* x, bool new_x, Number* grad_f) {
  // Ipopt asks for the Hessian at every point it asks a gradient for.
  invalidate(new_x);
  update_cost(x, exact_hessian_ ? 2 : 1);
  for (Index i = 0; i < n; ++i) grad_f[i] = 0.0;
  for (int k = 0; k < problem_.steps; ++k) {
    const Input d = input_at(x, k) - problem_.input_reference.col(k);
    Eigen::Map<Input>(grad_f + input_index(k)) = 2.0 * problem_.input_weights.cwiseProduct(d);
    if (problem_.position_cost)
      Eigen::Map<Eigen::Vector3d>(grad_f + state_index(k + 1)) = cost_gradients_.col(k);
  }
  if (problem_.has_input_rate()) add_input_rate_gradient(x, grad_f);
  return true;
}

bool ShootingNlp::eval_g(Index, const Number* x, bool new_x, Index, Number* g) {
  invalidate(new_x);
  const int n = problem_.steps;
  for (int k = 0; k < n; ++k) {
    const State defect = state_at(x, k + 1) - rk4_step(state_at(x, k), input_at(x, k), problem_.dt);
    Eigen::Map<State>(g + 5 * k) = defect;
  }
  const auto& ridges = problem_.constraints.ridges;
  const int nr = static_cast<int>(ridges.size());
  for (int k = 1; k <= n; ++k) {
    const Eigen::Vector3d p = Eigen::Map<const Eigen::Vector3d>(x + state_index(k));
    for (int r = 0; r < nr; ++r) g[5 * n + (k - 1) * nr + r] = ridges[static_cast<std::size_t>(r)].level(p);
  }
  return true;
}

bool ShootingNlp::eval_jac_g(Index, const Number* x, bool new_x, Index, Index nele_jac, Index* iRow, Index* jCol,
                             Number* values) {
  if (values == nullptr) {
    for (Index i = 0; i < nele_jac; ++i) iRow[i] = jac_rows_[static_cast<std::size_t>(i)], jCol[i] = jac_cols_[static_cast<std::size_t>(i)];
    return true;
  }
  // The Lagrangian's Hessian follows at this point in exact mode.
  invalidate(new_x);
  update_dynamics(x);
  const int n = problem_.steps;
  Index e = 0;
  for (int k = 0; k < n; ++k) {
    const Rk4Derivatives& d = dyn_[static_cast<std::size_t>(k)];
    for (int i = 0; i < 5; ++i) {
      values[e++] = 1.0;
      if (k >= 1 && i < 3) values[e++] = -1.0;
      for (const int j : jacobian_pattern(i)) {
        if (k == 0 && j <= kWPsi) continue;
        values[e++] = -d.jacobian_w(i, j);
      }
    }
  }
  const auto& ridges = problem_.constraints.ridges;
  for (int k = 1; k <= n; ++k) {
    const Eigen::Vector3d p = Eigen::Map<const Eigen::Vector3d>(x + state_index(k));
    for (const Ridge& ridge : ridges) {
      const Eigen::Vector3d grad = ridge.gradient(p);
      for (int c = 0; c < 3; ++c) values[e++] = grad[c];
    }
  }
  return true;
}

bool ShootingNlp::eval_h(Index, const Number* x, bool new_x, Number obj_factor, Index, const Number* lambda, bool,
                         Index nele_hess, Index* iRow, Index* jCol, Number* values) {
  if (values == nullptr) {
    for (Index i = 0; i < nele_hess; ++i) iRow[i] = hess_rows_[static_cast<std::size_t>(i)], jCol[i] = hess_cols_[static_cast<std::size_t>(i)];
    return true;
  }
  invalidate(new_x);
  update_dynamics(x);  // the stages the curvature is computed from
  if (obj_factor != 0.0) update_cost(x, 2);
  const int n = problem_.steps;
  Index e = 0;
  for (int k = 0; k < n; ++k) {
    Eigen::Matrix<double, 5, 5> h;
    // Defect c = eta_{k+1} - f: curvature -sum_i lambda_i d2 f_i.
    rk4_weighted_hessian(dyn_[static_cast<std::size_t>(k)], problem_.dt, -Eigen::Map<const State>(lambda + 5 * k), h);
    for (int j = 0; j < 3; ++j) h(kWU + j, kWU + j) += obj_factor * 2.0 * problem_.input_weights[j];
    if (problem_.has_input_rate()) add_input_rate_hessian_diagonal(k, obj_factor, h);
    const int first = k == 0 ? kWU : kWTheta;
    for (int a = first; a < 5; ++a)
      for (int b = first; b <= a; ++b) values[e++] = h(a, b);
  }
  const auto& ridges = problem_.constraints.ridges;
  const int nr = static_cast<int>(ridges.size());
  for (int k = 1; k <= n; ++k) {
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    if (problem_.position_cost && obj_factor != 0.0) h = obj_factor * cost_hessians_[static_cast<std::size_t>(k - 1)];
    for (int r = 0; r < nr; ++r) {
      const double l = lambda[5 * n + (k - 1) * nr + r];
      const Ridge& ridge = ridges[static_cast<std::size_t>(r)];
      if (ridge.yaw == 0.0)
        h.diagonal() += (2.0 * l / ridge.semi_axes.array().square()).matrix();
      else
        h += l * ridge.curvature();
    }
    if (position_hessian_full_) {
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b <= a; ++b) values[e++] = h(a, b);
    } else if (position_hessian_diag_) {
      for (int a = 0; a < 3; ++a) values[e++] = h(a, a);
    }
  }
  if (problem_.has_input_rate()) write_input_rate_hessian_offdiagonal(obj_factor, values);
  return true;
}

void ShootingNlp::finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number* z_L,
                                    const Number* z_U, Index m, const Number*, const Number* lambda, Number,
                                    const Ipopt::IpoptData* ip_data, Ipopt::IpoptCalculatedQuantities*) {
  status_ = status;
  keep_multipliers(n, z_L, z_U, m, lambda);
  if (ip_data != nullptr) iterations_ = ip_data->iter_count();
  if (x != nullptr) unpack(x, sol_inputs_, sol_states_);
}

// ---- primal-dual warm start --------------------------------------------------

bool ShootingNlp::write_warm_start(Index n, bool init_z, Number* z_L, Number* z_U, Index m, bool init_lambda,
                                   Number* lambda) const {
  const int ridges = static_cast<int>(problem_.constraints.ridges.size());
  if (!warm_duals_.fits(problem_.steps, ridges) || n != num_variables() || m != num_constraints()) return false;
  if (init_z)
    for (Index i = 0; i < n; ++i) z_L[i] = warm_duals_.z_lower[i], z_U[i] = warm_duals_.z_upper[i];
  if (init_lambda)
    for (Index i = 0; i < m; ++i) lambda[i] = warm_duals_.lambda[i];
  return true;
}

void ShootingNlp::keep_multipliers(Index n, const Number* z_L, const Number* z_U, Index m, const Number* lambda) {
  sol_duals_ = Multipliers{};
  if (z_L == nullptr || z_U == nullptr || lambda == nullptr) return;
  sol_duals_.z_lower = Eigen::Map<const Eigen::VectorXd>(z_L, n);
  sol_duals_.z_upper = Eigen::Map<const Eigen::VectorXd>(z_U, n);
  sol_duals_.lambda = Eigen::Map<const Eigen::VectorXd>(lambda, m);
}

bool ShootingNlp::intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number, Number, Number, Number, Number,
                                        Number, Number, Number, Index, const Ipopt::IpoptData*,
                                        Ipopt::IpoptCalculatedQuantities*) {
  iterations_ = iter;
  return !callback_ || callback_(iter);
}

}  // namespace floe::planning
