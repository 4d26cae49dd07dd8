// The planners' NLP in multiple-shooting form, as an Ipopt TNLP with
// hand-coded first and second derivatives (one class serves the LTP and the
// STP; they differ only in the objective's terms).
//
// Variables (n = 8N), interleaved per step so the KKT matrix is banded:
//   X = [nu_0, eta_1, nu_1, eta_2, ..., nu_{N-1}, eta_N]
//   nu_k  at 8k + (0, 1, 2)          = [u, q, r]
//   eta_k at 8(k-1) + 3 + (0 .. 4)   = [x, y, z, theta, psi],  k = 1..N
// Variable bounds: the input bounds; x, y, theta bounds; z in
//   [max(z_lo, t_ice + a_ice,max), z_hi]   (the ice constraint is a bound);
// psi free.
//
// Constraints (m = 5N + N R, R ridges):
//   rows 5k .. 5k+4 (k = 0..N-1):  eta_{k+1} - f(eta_k, nu_k, dt) = 0   (eta_0 fixed)
//   row 5N + (k-1) R + i:         (p_k - c_i)^T P_i (p_k - c_i) in [1, inf)
//
// Objective:
//   sum_{k=1..N} c(p_k) + sum_{k=0..N-1} (nu_k - nu_ref_k)^T W (nu_k - nu_ref_k)
//   + sum_{k=k0..N-1} (nu_k - nu_{k-1})^T S (nu_k - nu_{k-1})
// with c a PositionCost (LTP: -(w_var V^2 + w_mean m^2); STP: none),
// nu_ref = 0 for the LTP, and the input-rate term (S = 0 by default) from
// k0 = 0 with nu_{-1} = previous_input when given, else from k0 = 1.
//
// Jacobian sparsity (declared once): for defect row i of step k the identity
// entry of eta_{k+1}[i]; for k >= 1 the entry -1 of eta_k[i] (i < 3); and the
// entries of -d f_i / d w, w = [theta_k, psi_k, u_k, q_k, r_k]:
//   x, y: all five;  z: theta, u, q;  theta: theta, q;  psi: theta, psi, q, r
// (theta_0, psi_0 are data for k = 0). Ridge rows: x_k, y_k, z_k.
// Hessian of the Lagrangian (lower triangle, declared once): per step k the
// 5x5 block over w (3x3 over u, q, r for k = 0) from the defects'
// curvature -sum_i lambda_i d2 f_i / dw2 and the input weights; per state
// eta_k the 3x3 position block from c(p) and the ridges (only its diagonal
// when there is no PositionCost); with S != 0, the entries (nu_k[j], nu_{k-1}[j])
// of the rate term, k = 1..N-1, j = 0..2 (its diagonal sits in the step blocks).
#pragma once

#include <IpTNLP.hpp>

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "floe/planning/model.hpp"
#include "floe/planning/problem.hpp"

namespace floe::planning {

// A smooth cost c(p) at each planned position (NED m), evaluated for all
// positions at once so an implementation can batch its work.
class PositionCost {
 public:
  virtual ~PositionCost() = default;
  // order 0: values; 1: + gradients; 2: + Hessians (columns/entries k).
  virtual void evaluate(const Eigen::Matrix3Xd& positions, int order, Eigen::VectorXd& values,
                        Eigen::Matrix3Xd& gradients, std::vector<Eigen::Matrix3d>& hessians) const = 0;
};

// Everything the NLP needs, independent of the file format.
struct ShootingProblem {
  State initial_state = State::Zero();
  int steps = 20;
  double dt = 2.0;
  Constraints constraints;
  Eigen::Vector3d input_weights{1.0, 1.0, 1.0};  // diag W
  InputMatrix input_reference;                   // 3 x N (zeros for the LTP)
  std::shared_ptr<const PositionCost> position_cost;  // null: none (STP)
  Eigen::Vector3d input_rate_weights = Eigen::Vector3d::Zero();  // diag S >= 0 (0: no rate term)
  std::optional<Input> previous_input;           // nu_{-1}: the input in force before nu_0
  bool has_input_rate() const { return (input_rate_weights.array() != 0.0).any(); }
};

// Ipopt's multipliers at the end of a solve, in the NLP's layout
// (shooting_nlp.hpp): z_lower, z_upper per variable (8 N, 8 per step:
// nu_k, eta_{k+1}), lambda per constraint (5 N defect rows, 5 per step, then
// N R ridge rows, R per step). Empty: none (no solve, or Ipopt never finished).
struct Multipliers {
  Eigen::VectorXd z_lower, z_upper, lambda;
  bool empty() const { return lambda.size() == 0 && z_lower.size() == 0; }
  // The right sizes for a problem of `steps` steps and `ridges` ridges.
  bool fits(int steps, int ridges) const;
};

// gp_threads: GpRewardCost's threads (SolverOptions::gp_threads; ltp_objective.hpp).
ShootingProblem make_shooting_problem(const LtpProblem& problem, int gp_threads = 1);
ShootingProblem make_shooting_problem(const StpProblem& problem);

// Objective on given inputs and states (the same function the NLP minimises).
double shooting_objective(const ShootingProblem& problem, const InputMatrix& inputs, const StateMatrix& states);
// Its input terms alone: sum_k (nu_k - nu_ref_k)^T W (nu_k - nu_ref_k) plus the
// input-rate term.
double input_objective(const ShootingProblem& problem, const InputMatrix& inputs);
// The input-rate term alone: sum_{k>=k0} (nu_k - nu_{k-1})^T S (nu_k - nu_{k-1}).
double input_rate_objective(const ShootingProblem& problem, const InputMatrix& inputs);

class ShootingNlp : public Ipopt::TNLP {
 public:
  using Index = Ipopt::Index;
  using Number = Ipopt::Number;

  // `initial_inputs`/`initial_states` (3 x N, 5 x N) are the starting point.
  ShootingNlp(ShootingProblem problem, InputMatrix initial_inputs, StateMatrix initial_states);

  static Index input_index(int k) { return 8 * k; }            // u_k; q_k, r_k follow
  static Index state_index(int k) { return 8 * (k - 1) + 3; }  // x_k, k >= 1
  Index num_variables() const { return 8 * problem_.steps; }
  Index num_constraints() const;
  Index jacobian_nonzeros() const { return static_cast<Index>(jac_rows_.size()); }
  Index hessian_nonzeros() const { return static_cast<Index>(hess_rows_.size()); }
  const std::vector<Index>& jacobian_rows() const { return jac_rows_; }
  const std::vector<Index>& jacobian_cols() const { return jac_cols_; }
  const std::vector<Index>& hessian_rows() const { return hess_rows_; }
  const std::vector<Index>& hessian_cols() const { return hess_cols_; }
  const ShootingProblem& problem() const { return problem_; }

  // Packs inputs/states into X and back.
  Eigen::VectorXd pack(const InputMatrix& inputs, const StateMatrix& states) const;
  void unpack(const Number* x, InputMatrix& inputs, StateMatrix& states) const;

  // Called once per Ipopt iteration; returning false stops the solve
  // (USER_REQUESTED_STOP). Used for the wall-time limit.
  void set_iteration_callback(std::function<bool(int iteration)> callback) { callback_ = std::move(callback); }
  // Exact-Hessian mode evaluates the PositionCost's Hessian together with its
  // gradient (Ipopt asks for both at every accepted point); otherwise only
  // the gradient.
  void set_exact_hessian(bool exact) { exact_hessian_ = exact; }

  // A primal-dual warm start: Ipopt asks for these multipliers (with
  // warm_start_init_point yes) together with the starting point.
  void set_warm_start_multipliers(Multipliers duals) { warm_duals_ = std::move(duals); }

  // Result of the last solve.
  Ipopt::SolverReturn solver_return() const { return status_; }
  const InputMatrix& solution_inputs() const { return sol_inputs_; }
  const StateMatrix& solution_states() const { return sol_states_; }
  int iterations() const { return iterations_; }
  const Multipliers& solution_multipliers() const { return sol_duals_; }

  // Ipopt::TNLP
  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& index_style) override;
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override;
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U, Index m,
                          bool init_lambda, Number* lambda) override;
  bool eval_f(Index n, const Number* x, bool new_x, Number& obj_value) override;
  bool eval_grad_f(Index n, const Number* x, bool new_x, Number* grad_f) override;
  bool eval_g(Index n, const Number* x, bool new_x, Index m, Number* g) override;
  bool eval_jac_g(Index n, const Number* x, bool new_x, Index m, Index nele_jac, Index* iRow, Index* jCol,
                  Number* values) override;
  bool eval_h(Index n, const Number* x, bool new_x, Number obj_factor, Index m, const Number* lambda,
              bool new_lambda, Index nele_hess, Index* iRow, Index* jCol, Number* values) override;
  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number* z_L,
                         const Number* z_U, Index m, const Number* g, const Number* lambda, Number obj_value,
                         const Ipopt::IpoptData* ip_data, Ipopt::IpoptCalculatedQuantities* ip_cq) override;
  bool intermediate_callback(Ipopt::AlgorithmMode mode, Index iter, Number obj_value, Number inf_pr,
                             Number inf_du, Number mu, Number d_norm, Number regularization_size,
                             Number alpha_du, Number alpha_pr, Index ls_trials, const Ipopt::IpoptData* ip_data,
                             Ipopt::IpoptCalculatedQuantities* ip_cq) override;

 private:
  void build_structure();
  // Caches per X: the positions' cost (to `order`) and the RK4 derivatives.
  void update_cost(const Number* x, int order);
  void update_dynamics(const Number* x);  // f and d f / d w at every step (Hessians: eval_h)
  void invalidate(bool new_x);
  State state_at(const Number* x, int k) const;  // eta_k, k = 0..N
  Input input_at(const Number* x, int k) const;
  // The input-rate term's value, its gradient added into grad_f, its Hessian
  // (times obj_factor) added into the step blocks' diagonals and its own
  // off-diagonal entries (from hess_rate_offset_).
  double input_rate_value(const Number* x) const;
  void add_input_rate_gradient(const Number* x, Number* grad_f) const;
  void add_input_rate_hessian_diagonal(int k, double obj_factor, Eigen::Matrix<double, 5, 5>& h) const;
  void write_input_rate_hessian_offdiagonal(double obj_factor, Number* values) const;

  ShootingProblem problem_;
  InputMatrix init_inputs_;
  StateMatrix init_states_;
  bool exact_hessian_ = true;
  std::function<bool(int)> callback_;

  std::vector<Index> jac_rows_, jac_cols_, hess_rows_, hess_cols_;
  bool position_hessian_full_ = false;   // 6 entries (PositionCost) or 3 (ridges only) or none
  bool position_hessian_diag_ = false;
  // Per-step offsets of each step's entries into the value arrays.
  std::vector<Index> jac_step_offset_, hess_step_offset_, hess_pos_offset_;
  Index hess_rate_offset_ = 0;  // first of the rate term's 3 (N-1) off-diagonal entries (when S != 0)

  // Caches (valid until the next new_x).
  int cost_order_ = -1;
  Eigen::Matrix3Xd positions_;
  Eigen::VectorXd cost_values_;
  Eigen::Matrix3Xd cost_gradients_;
  std::vector<Eigen::Matrix3d> cost_hessians_;
  bool dynamics_current_ = false;  // dyn_ holds f and d f / d w at the current x
  std::vector<Rk4Derivatives> dyn_;

  Ipopt::SolverReturn status_ = Ipopt::UNASSIGNED;
  InputMatrix sol_inputs_;
  StateMatrix sol_states_;
  int iterations_ = 0;
  Multipliers warm_duals_;  // given multipliers (empty: a cold start)
  Multipliers sol_duals_;   // Ipopt's at finalize_solution
  bool write_warm_start(Index n, bool init_z, Number* z_L, Number* z_U, Index m, bool init_lambda, Number* lambda) const;
  void keep_multipliers(Index n, const Number* z_L, const Number* z_U, Index m, const Number* lambda);
};

}  // namespace floe::planning
