#include "floe/vehicle/integrator.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>

namespace floe::vehicle {

using floe::core::ActuatorCommand;

namespace {

// CVODE's Newton systems (I - gamma J) x = b are 15x15; SUNDIALS' generic
// dense LU loops over runtime sizes, while Eigen's fixed-size LU unrolls.
// Measured (20 Hz mission, BDF, rtol = atol = 1e-6): 1.3x the whole run.
using Matrix15d = Eigen::Matrix<double, kStateSize, kStateSize>;
using Vector15d = Eigen::Matrix<double, kStateSize, 1>;

struct FixedLu {
  Eigen::PartialPivLU<Matrix15d> lu{Matrix15d::Identity()};
};

SUNLinearSolver_Type fixed_lu_type(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }

int fixed_lu_setup(SUNLinearSolver s, SUNMatrix a) {
  auto* content = static_cast<FixedLu*>(s->content);
  // SUNDenseMatrix stores column-major, like Eigen's default.
  content->lu.compute(Eigen::Map<const Matrix15d>(SM_DATA_D(a)));
  const auto diag = content->lu.matrixLU().diagonal();
  for (int i = 0; i < kStateSize; ++i)
    if (!(std::abs(diag[i]) > 0.0) || !std::isfinite(diag[i])) return SUNLS_LUFACT_FAIL;  // > 0: recoverable
  return SUNLS_SUCCESS;
}

int fixed_lu_solve(SUNLinearSolver s, SUNMatrix, N_Vector x, N_Vector b, realtype) {
  const auto* content = static_cast<const FixedLu*>(s->content);
  const Vector15d sol = content->lu.solve(Eigen::Map<const Vector15d>(N_VGetArrayPointer(b)));
  Eigen::Map<Vector15d>(N_VGetArrayPointer(x)) = sol;
  return SUNLS_SUCCESS;
}

int fixed_lu_free(SUNLinearSolver s) {
  if (!s) return SUNLS_SUCCESS;
  delete static_cast<FixedLu*>(s->content);
  s->content = nullptr;
  SUNLinSolFreeEmpty(s);
  return SUNLS_SUCCESS;
}

SUNLinearSolver make_fixed_lu(SUNContext ctx) {
  SUNLinearSolver s = SUNLinSolNewEmpty(ctx);
  if (!s) return nullptr;
  s->ops->gettype = fixed_lu_type;
  s->ops->setup = fixed_lu_setup;
  s->ops->solve = fixed_lu_solve;
  s->ops->free = fixed_lu_free;
  s->content = new FixedLu;
  return s;
}

}  // namespace

struct VehicleIntegrator::Impl {
  const Remus100* model = nullptr;
  IntegratorOptions options;
  SUNContext ctx = nullptr;
  N_Vector y = nullptr;
  SUNMatrix jac = nullptr;
  SUNLinearSolver solver = nullptr;
  SUNNonlinearSolver fixed_point = nullptr;
  void* cvode = nullptr;

  ActuatorCommand cmd;
  bool need_reinit = false;  // command changed since the last (re)init
  bool fresh = true;         // no step taken since the last (re)init
  double t = 0.0;            // s
  VehicleState state = VehicleState::Zero();

  // Counters of earlier CVODE runs (CVodeReInit zeroes CVODE's own).
  long steps_before = 0;
  long jac_before = 0;
  long rhs_evals = 0;
  long reinits = 0;
  std::string last_message;  // CVODE's last error/warning text

  ~Impl() {
    if (cvode) CVodeFree(&cvode);
    if (solver) SUNLinSolFree(solver);
    if (fixed_point) SUNNonlinSolFree(fixed_point);
    if (jac) SUNMatDestroy(jac);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }

  static int rhs(realtype /*t*/, N_Vector y, N_Vector ydot, void* user_data) {
    auto* self = static_cast<Impl*>(user_data);
    ++self->rhs_evals;
    const double* x = N_VGetArrayPointer(y);
    double* xd = N_VGetArrayPointer(ydot);
    self->model->derivative(x, self->cmd, xd);
    for (int i = 0; i < kStateSize; ++i)
      if (!std::isfinite(xd[i])) return 1;  // recoverable: CVODE retries with a smaller step
    return 0;
  }

  // CVODE's own dense difference-quotient Jacobian allocates a vector per
  // call; this one does not, uses CVODE's increment rule
  //   inc_j = max(sqrt(uround) |y_j|, min_inc / ewt_j),
  //   min_inc = 1000 |h| uround N ||f||_wrms (1 when f = 0),
  // and skips the three position columns (exact zeros).
  static int jacobian(realtype /*t*/, N_Vector y, N_Vector fy, SUNMatrix jac, void* user_data, N_Vector ewt,
                      N_Vector /*tmp2*/, N_Vector /*tmp3*/) {
    auto* self = static_cast<Impl*>(user_data);
    if (CVodeGetErrWeights(self->cvode, ewt) != CV_SUCCESS) return -1;
    realtype h = 0.0;
    CVodeGetCurrentStep(self->cvode, &h);
    const double uround = std::numeric_limits<double>::epsilon();
    const double fnorm = N_VWrmsNorm(fy, ewt);
    const double min_inc = fnorm != 0.0 ? 1000.0 * std::abs(h) * uround * kStateSize * fnorm : 1.0;
    const double* yd = N_VGetArrayPointer(y);
    const double* w = N_VGetArrayPointer(ewt);
    double inc[kStateSize];
    for (int i = 0; i < kStateSize; ++i) inc[i] = std::max(std::sqrt(uround) * std::abs(yd[i]), min_inc / w[i]);
    self->model->forward_difference_jacobian(yd, self->cmd, N_VGetArrayPointer(fy), inc, SM_DATA_D(jac));
    self->rhs_evals += kStateSize - 3;
    return 0;
  }

  static void error_handler(int /*code*/, const char* /*module*/, const char* function, char* msg, void* user_data) {
    auto* self = static_cast<Impl*>(user_data);
    self->last_message = std::string(function ? function : "CVODE") + ": " + (msg ? msg : "");
  }

  [[noreturn]] void fail(const char* what, int flag) const {
    char* name = CVodeGetReturnFlagName(flag);
    std::string text = std::string("CVODE ") + what + " failed at t = " + std::to_string(t) + " s: " +
                       (name ? name : "unknown flag");
    std::free(name);
    if (!last_message.empty()) text += " (" + last_message + ")";
    throw std::runtime_error(text);
  }

  void check(int flag, const char* what) const {
    if (flag < 0) fail(what, flag);
  }

  void load_state_into_y() {
    double* data = N_VGetArrayPointer(y);
    for (int i = 0; i < kStateSize; ++i) data[i] = state[i];
  }

  void reinit() {
    long nst = 0, nje = 0;
    CVodeGetNumSteps(cvode, &nst);
    if (solver) CVodeGetNumJacEvals(cvode, &nje);
    steps_before += nst;
    jac_before += nje;
    load_state_into_y();
    check(CVodeReInit(cvode, t, y), "CVodeReInit");
    need_reinit = false;
    fresh = true;
  }
};

VehicleIntegrator::VehicleIntegrator(const Remus100& model, const IntegratorOptions& options,
                                     const VehicleState& initial, double t0_s)
    : impl_(std::make_unique<Impl>()) {
  if (!(options.rtol > 0 && std::isfinite(options.rtol) && options.atol > 0 && std::isfinite(options.atol)))
    throw std::invalid_argument("IntegratorOptions: rtol and atol must be finite and > 0");
  if (options.max_steps <= 0) throw std::invalid_argument("IntegratorOptions: max_steps must be > 0");
  if (!(options.max_step >= 0 && std::isfinite(options.max_step)))
    throw std::invalid_argument("IntegratorOptions: max_step must be finite and >= 0");
  if (!std::isfinite(t0_s) || !initial.allFinite())
    throw std::invalid_argument("VehicleIntegrator: the initial state and time must be finite");
  Impl& m = *impl_;
  m.model = &model;
  m.options = options;
  m.t = t0_s;
  m.state = initial;

  if (SUNContext_Create(nullptr, &m.ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
  m.y = N_VNew_Serial(kStateSize, m.ctx);
  if (!m.y) throw std::runtime_error("N_VNew_Serial failed");
  m.load_state_into_y();
  m.cvode = CVodeCreate(options.method == IntegratorOptions::Method::Bdf ? CV_BDF : CV_ADAMS, m.ctx);
  if (!m.cvode) throw std::runtime_error("CVodeCreate failed");
  m.check(CVodeSetErrHandlerFn(m.cvode, &Impl::error_handler, &m), "CVodeSetErrHandlerFn");
  m.check(CVodeInit(m.cvode, &Impl::rhs, t0_s, m.y), "CVodeInit");
  m.check(CVodeSetUserData(m.cvode, &m), "CVodeSetUserData");
  m.check(CVodeSStolerances(m.cvode, options.rtol, options.atol), "CVodeSStolerances");
  if (options.method == IntegratorOptions::Method::Bdf) {
    // Newton with a dense direct solve and a forward-difference Jacobian:
    // 12 right-hand sides about once per restart, ~250 of the ~600 per
    // simulated second at 20 Hz restarts, i.e. ~50 us of ~1.3 ms (bench
    // counters); an analytic Jacobian would not pay for its derivation.
    m.jac = SUNDenseMatrix(kStateSize, kStateSize, m.ctx);
    if (!m.jac) throw std::runtime_error("SUNDenseMatrix failed");
    m.solver = make_fixed_lu(m.ctx);
    if (!m.solver) throw std::runtime_error("SUNLinSolNewEmpty failed");
    m.check(CVodeSetLinearSolver(m.cvode, m.solver, m.jac), "CVodeSetLinearSolver");
    m.check(CVodeSetJacFn(m.cvode, &Impl::jacobian), "CVodeSetJacFn");
  } else {
    // Adams-Moulton with fixed-point iteration (no Jacobian, no linear
    // algebra): the model is non-stiff at these step sizes (fastest modes
    // ~10 1/s: the fin lag and roll), and this is CVODE's non-stiff pairing.
    m.fixed_point = SUNNonlinSol_FixedPoint(m.y, 0, m.ctx);
    if (!m.fixed_point) throw std::runtime_error("SUNNonlinSol_FixedPoint failed");
    m.check(CVodeSetNonlinearSolver(m.cvode, m.fixed_point), "CVodeSetNonlinearSolver");
  }
  m.check(CVodeSetMaxNumSteps(m.cvode, options.max_steps), "CVodeSetMaxNumSteps");
  if (options.max_step > 0) m.check(CVodeSetMaxStep(m.cvode, options.max_step), "CVodeSetMaxStep");
}

VehicleIntegrator::~VehicleIntegrator() = default;
VehicleIntegrator::VehicleIntegrator(VehicleIntegrator&&) noexcept = default;
VehicleIntegrator& VehicleIntegrator::operator=(VehicleIntegrator&&) noexcept = default;

void VehicleIntegrator::set_command(const ActuatorCommand& cmd) {
  Impl& m = *impl_;
  if (!(std::isfinite(cmd.rudder_rad) && std::isfinite(cmd.stern_rad) && std::isfinite(cmd.rpm)))
    throw std::invalid_argument("VehicleIntegrator::set_command: the command must be finite");
  const ActuatorCommand c = m.model->clamp_command(cmd);
  if (c.rudder_rad == m.cmd.rudder_rad && c.stern_rad == m.cmd.stern_rad && c.rpm == m.cmd.rpm) return;
  m.cmd = c;
  // Nothing to restart when no step has been taken since the last (re)init.
  if (!m.fresh) m.need_reinit = true;
}

const ActuatorCommand& VehicleIntegrator::command() const { return impl_->cmd; }

void VehicleIntegrator::advance_to(double t_s) {
  Impl& m = *impl_;
  if (!std::isfinite(t_s) || t_s < m.t)
    throw std::invalid_argument("VehicleIntegrator::advance_to: t = " + std::to_string(t_s) +
                                " s is not finite or before the current time " + std::to_string(m.t) + " s");
  if (t_s == m.t) return;
  if (m.need_reinit) {
    m.reinit();
    ++m.reinits;
  }
  // CVODE refuses an interval below its roundoff (CV_TOO_CLOSE); one explicit
  // Euler step over < 1e-15 relative is exact to that roundoff.
  const double eps = std::numeric_limits<double>::epsilon();
  if (t_s - m.t <= 4.0 * eps * std::max(std::abs(t_s), std::abs(m.t))) {
    m.state += (t_s - m.t) * m.model->derivative(m.state, m.cmd);
    m.t = t_s;
    m.need_reinit = true;
    m.fresh = false;
    return;
  }
  m.check(CVodeSetStopTime(m.cvode, t_s), "CVodeSetStopTime");
  realtype t_reached = m.t;
  const int flag = CVode(m.cvode, t_s, m.y, &t_reached, CV_NORMAL);
  m.fresh = false;
  const double* data = N_VGetArrayPointer(m.y);
  for (int i = 0; i < kStateSize; ++i) m.state[i] = data[i];
  if (flag < 0) {
    m.t = t_reached;
    m.need_reinit = true;  // restart cleanly from where CVODE stopped
    m.fail("CVode", flag);
  }
  m.t = t_s;
}

const VehicleState& VehicleIntegrator::state() const { return impl_->state; }

floe::core::MotionState VehicleIntegrator::motion_state() const {
  floe::core::MotionState s;
  s.eta = impl_->state.head<6>();
  s.nu = impl_->state.segment<6>(6);
  return s;
}

double VehicleIntegrator::time() const { return impl_->t; }

VehicleIntegrator::Stats VehicleIntegrator::stats() const {
  const Impl& m = *impl_;
  long nst = 0, nje = 0;
  CVodeGetNumSteps(m.cvode, &nst);
  if (m.solver) CVodeGetNumJacEvals(m.cvode, &nje);
  Stats s;
  s.steps = m.steps_before + nst;
  s.rhs_evals = m.rhs_evals;
  s.reinits = m.reinits;
  s.jac_evals = m.jac_before + nje;
  return s;
}

void VehicleIntegrator::reset(const VehicleState& state, double t0_s) {
  if (!std::isfinite(t0_s) || !state.allFinite())
    throw std::invalid_argument("VehicleIntegrator::reset: the state and time must be finite");
  Impl& m = *impl_;
  m.state = state;
  m.t = t0_s;
  m.reinit();
  m.steps_before = 0;
  m.jac_before = 0;
  m.rhs_evals = 0;
  m.reinits = 0;
}

}  // namespace floe::vehicle
