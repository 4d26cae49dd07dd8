// The TNLP's hand-coded derivatives (objective gradient, constraint
// Jacobian, Hessian of the Lagrangian with random multipliers) against
// central finite differences at random points, the declared sparsity
// against dense finite differences, and Ipopt's own derivative checker.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <random>
#include <regex>
#include <thread>

#include "floe/core/task_team.hpp"
#include "floe/planning/generator.hpp"
#include "floe/planning/ltp_objective.hpp"
#include "floe/planning/multistart.hpp"
#include "floe/planning/shooting_nlp.hpp"
#include "floe/planning/solver.hpp"

namespace fp = floe::planning;
using Ipopt::Index;

namespace {

// A smooth position cost with known derivatives, independent of the GP:
// c(p) = -sum_j a_j exp(-|p - c_j|^2 / (2 s_j^2)) (bumps in NED m).
class BumpCost : public fp::PositionCost {
 public:
  void evaluate(const Eigen::Matrix3Xd& pos, int order, Eigen::VectorXd& v, Eigen::Matrix3Xd& g,
                std::vector<Eigen::Matrix3d>& h) const override {
    v.setZero(pos.cols());
    if (order >= 1) g.setZero(3, pos.cols());
    if (order >= 2) h.assign(static_cast<std::size_t>(pos.cols()), Eigen::Matrix3d::Zero());
    const Eigen::Vector3d c[2] = {{120, 140, 12}, {200, 90, 18}};
    const double a[2] = {3.0, 2.0}, s[2] = {40.0, 25.0};
    for (Eigen::Index k = 0; k < pos.cols(); ++k)
      for (int j = 0; j < 2; ++j) {
        const Eigen::Vector3d d = pos.col(k) - c[j];
        const double e = -a[j] * std::exp(-d.squaredNorm() / (2 * s[j] * s[j]));
        v[k] += e;
        if (order >= 1) g.col(k) += -e * d / (s[j] * s[j]);
        if (order >= 2)
          h[static_cast<std::size_t>(k)] +=
              e * (d * d.transpose() / std::pow(s[j], 4) - Eigen::Matrix3d::Identity() / (s[j] * s[j]));
      }
  }
};

struct Dense {
  Eigen::VectorXd grad;
  Eigen::MatrixXd jac;
  Eigen::MatrixXd hess;  // symmetric
};

// Random point near a rollout of random inputs (defects non-zero on purpose).
Eigen::VectorXd random_point(const fp::ShootingNlp& nlp, std::mt19937_64& rng) {
  const auto& p = nlp.problem();
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  fp::InputMatrix in(3, p.steps);
  for (int k = 0; k < p.steps; ++k) in.col(k) = fp::Input(2.0 + 0.2 * U(rng), 0.15 * U(rng), 0.15 * U(rng));
  fp::StateMatrix st = fp::rollout(p.initial_state, in, p.dt);
  for (int k = 0; k < p.steps; ++k) {
    st.col(k).head<3>() += Eigen::Vector3d(U(rng), U(rng), U(rng));
    st(3, k) += 0.02 * U(rng);
    st(4, k) += 0.05 * U(rng);
  }
  return nlp.pack(in, st);
}

double eval_f(fp::ShootingNlp& nlp, const Eigen::VectorXd& x) {
  double f = 0;
  EXPECT_TRUE(nlp.eval_f(static_cast<Index>(x.size()), x.data(), true, f));
  return f;
}
Eigen::VectorXd eval_g(fp::ShootingNlp& nlp, const Eigen::VectorXd& x) {
  Eigen::VectorXd g(nlp.num_constraints());
  EXPECT_TRUE(nlp.eval_g(static_cast<Index>(x.size()), x.data(), true, nlp.num_constraints(), g.data()));
  return g;
}

Dense analytic(fp::ShootingNlp& nlp, const Eigen::VectorXd& x, double sigma, const Eigen::VectorXd& lambda) {
  const Index n = nlp.num_variables(), m = nlp.num_constraints();
  Dense d;
  d.grad.resize(n);
  double f = 0;
  // The same call order as Ipopt (f, grad, g, jac, h at one x) exercises the caches.
  nlp.eval_f(n, x.data(), true, f);
  nlp.eval_grad_f(n, x.data(), false, d.grad.data());
  Eigen::VectorXd g(m);
  nlp.eval_g(n, x.data(), false, m, g.data());
  std::vector<Index> ir(static_cast<std::size_t>(nlp.jacobian_nonzeros())), jc(ir.size());
  std::vector<double> jv(ir.size());
  nlp.eval_jac_g(n, nullptr, false, m, nlp.jacobian_nonzeros(), ir.data(), jc.data(), nullptr);
  nlp.eval_jac_g(n, x.data(), false, m, nlp.jacobian_nonzeros(), nullptr, nullptr, jv.data());
  d.jac = Eigen::MatrixXd::Zero(m, n);
  for (std::size_t e = 0; e < jv.size(); ++e) d.jac(ir[e], jc[e]) += jv[e];
  std::vector<Index> hr(static_cast<std::size_t>(nlp.hessian_nonzeros())), hc(hr.size());
  std::vector<double> hv(hr.size());
  nlp.eval_h(n, nullptr, false, sigma, m, nullptr, false, nlp.hessian_nonzeros(), hr.data(), hc.data(), nullptr);
  nlp.eval_h(n, x.data(), false, sigma, m, lambda.data(), true, nlp.hessian_nonzeros(), nullptr, nullptr, hv.data());
  d.hess = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t e = 0; e < hv.size(); ++e) {
    EXPECT_GE(hr[e], hc[e]) << "Hessian entry above the diagonal";
    d.hess(hr[e], hc[e]) += hv[e];
    if (hr[e] != hc[e]) d.hess(hc[e], hr[e]) += hv[e];
  }
  return d;
}

// The Lagrangian's gradient sigma grad f + J^T lambda, analytic.
Eigen::VectorXd lagrangian_gradient(fp::ShootingNlp& nlp, const Eigen::VectorXd& x, double sigma,
                                    const Eigen::VectorXd& lambda) {
  const Dense d = analytic(nlp, x, sigma, lambda);
  return sigma * d.grad + d.jac.transpose() * lambda;
}

double step_for(double v) { return 1e-6 * std::max(1.0, std::abs(v)); }

void check_derivatives(fp::ShootingNlp& nlp, std::uint64_t seed, int points) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const Index n = nlp.num_variables(), m = nlp.num_constraints();
  for (int trial = 0; trial < points; ++trial) {
    const Eigen::VectorXd x = random_point(nlp, rng);
    Eigen::VectorXd lambda(m);
    for (Index i = 0; i < m; ++i) lambda[i] = 10.0 * U(rng);
    const double sigma = 0.5 + std::abs(U(rng));
    const Dense d = analytic(nlp, x, sigma, lambda);

    Eigen::VectorXd fd_grad(n);
    Eigen::MatrixXd fd_jac(m, n), fd_hess(n, n);
    for (Index j = 0; j < n; ++j) {
      const double h = step_for(x[j]);
      Eigen::VectorXd xp = x, xm = x;
      xp[j] += h;
      xm[j] -= h;
      fd_grad[j] = (eval_f(nlp, xp) - eval_f(nlp, xm)) / (2 * h);
      fd_jac.col(j) = (eval_g(nlp, xp) - eval_g(nlp, xm)) / (2 * h);
      fd_hess.col(j) = (lagrangian_gradient(nlp, xp, sigma, lambda) - lagrangian_gradient(nlp, xm, sigma, lambda)) / (2 * h);
    }
    const double gscale = std::max(1.0, d.grad.cwiseAbs().maxCoeff());
    const double jscale = std::max(1.0, d.jac.cwiseAbs().maxCoeff());
    const double hscale = std::max(1.0, d.hess.cwiseAbs().maxCoeff());
    for (Index j = 0; j < n; ++j) {
      EXPECT_NEAR(d.grad[j], fd_grad[j], 1e-6 * gscale) << "grad_f[" << j << "] trial " << trial;
      for (Index i = 0; i < m; ++i) EXPECT_NEAR(d.jac(i, j), fd_jac(i, j), 1e-6 * jscale) << "jac(" << i << ", " << j << ")";
      for (Index i = 0; i < n; ++i) EXPECT_NEAR(d.hess(i, j), fd_hess(i, j), 2e-5 * hscale) << "hess(" << i << ", " << j << ")";
    }
    // No finite-difference nonzero outside the declared structure.
    std::vector<Index> ir(static_cast<std::size_t>(nlp.jacobian_nonzeros())), jc(ir.size());
    nlp.eval_jac_g(n, nullptr, false, m, nlp.jacobian_nonzeros(), ir.data(), jc.data(), nullptr);
    Eigen::MatrixXi jac_pattern = Eigen::MatrixXi::Zero(m, n);
    for (std::size_t e = 0; e < ir.size(); ++e) jac_pattern(ir[e], jc[e]) = 1;
    std::vector<Index> hr(static_cast<std::size_t>(nlp.hessian_nonzeros())), hc(hr.size());
    nlp.eval_h(n, nullptr, false, 1.0, m, nullptr, false, nlp.hessian_nonzeros(), hr.data(), hc.data(), nullptr);
    Eigen::MatrixXi hess_pattern = Eigen::MatrixXi::Zero(n, n);
    for (std::size_t e = 0; e < hr.size(); ++e) hess_pattern(hr[e], hc[e]) = hess_pattern(hc[e], hr[e]) = 1;
    for (Index j = 0; j < n; ++j) {
      for (Index i = 0; i < m; ++i) {
        if (!jac_pattern(i, j)) {
          EXPECT_LT(std::abs(fd_jac(i, j)), 1e-7 * jscale) << "jac(" << i << ", " << j << ") outside the structure";
        }
      }
      for (Index i = 0; i < n; ++i) {
        if (!hess_pattern(i, j)) {
          EXPECT_LT(std::abs(fd_hess(i, j)), 1e-6 * hscale) << "hess(" << i << ", " << j << ") outside the structure";
        }
      }
    }
  }
}

std::unique_ptr<fp::ShootingNlp> make_nlp(const fp::ShootingProblem& p) {
  const fp::InputMatrix in = fp::default_initial_inputs(p.constraints, p.steps);
  return std::make_unique<fp::ShootingNlp>(p, in, fp::rollout(p.initial_state, in, p.dt));
}

fp::ShootingProblem small_problem(std::shared_ptr<const fp::PositionCost> cost, int steps) {
  fp::ShootingProblem p;
  p.initial_state << 110, 120, 14, 0.05, 0.3;
  p.steps = steps;
  p.dt = 2.0;
  p.constraints.ridges = {fp::Ridge{{100, 100, 0}, {75, 7.5, 15}}, fp::Ridge{{150, 200, 0}, {75, 7.5, 15}}};
  p.input_weights = Eigen::Vector3d(1.0, 2.0, 3.0);
  p.input_reference = fp::InputMatrix::Constant(3, steps, 0.01);
  p.position_cost = std::move(cost);
  return p;
}

// The same with the input-rate penalty on, from a previous input or not.
fp::ShootingProblem with_input_rate(fp::ShootingProblem p, bool previous) {
  p.input_rate_weights = Eigen::Vector3d(4.0, 30.0, 7.0);
  if (previous) p.previous_input = fp::Input(1.9, -0.1, 0.12);
  return p;
}

int derivative_checker_errors(const std::string& report) {
  if (report.find("No errors detected by derivative checker") != std::string::npos) return 0;
  std::smatch m;
  if (std::regex_search(report, m, std::regex("Derivative checker detected ([0-9]+) error")))
    return std::stoi(m[1]);
  return -1;  // the checker did not run
}

}  // namespace

TEST(ShootingNlp, StructureSizes) {
  const auto nlp = make_nlp(small_problem(nullptr, 6));
  EXPECT_EQ(nlp->num_variables(), 48);
  EXPECT_EQ(nlp->num_constraints(), 5 * 6 + 2 * 6);
  // Jacobian: step 0 has 16 entries, later steps 27, ridges 3 each.
  EXPECT_EQ(nlp->jacobian_nonzeros(), 16 + 5 * 27 + 3 * 12);
  // Hessian: 6 (step 0) + 15 per later step + 3 (diagonal, ridges only) per state.
  EXPECT_EQ(nlp->hessian_nonzeros(), 6 + 5 * 15 + 3 * 6);
  const auto with_cost = make_nlp(small_problem(std::make_shared<BumpCost>(), 6));
  EXPECT_EQ(with_cost->hessian_nonzeros(), 6 + 5 * 15 + 6 * 6);
}

TEST(ShootingNlp, InputRateTermAddsItsCouplingsOnly) {
  const auto plain = make_nlp(small_problem(nullptr, 6));
  const auto rate = make_nlp(with_input_rate(small_problem(nullptr, 6), true));
  EXPECT_EQ(rate->jacobian_nonzeros(), plain->jacobian_nonzeros());
  // (nu_k[j], nu_{k-1}[j]) for k = 1..5, j = 0..2.
  EXPECT_EQ(rate->hessian_nonzeros(), plain->hessian_nonzeros() + 3 * 5);
}

TEST(ShootingNlp, InputRateObjectiveByHand) {
  fp::ShootingProblem p = small_problem(nullptr, 3);
  p.input_weights.setZero();
  p.input_rate_weights = Eigen::Vector3d(1.0, 10.0, 100.0);
  fp::InputMatrix in(3, 3);
  in << 2.0, 2.0, 2.0,  //
      0.1, -0.1, -0.1,  //
      0.0, 0.0, 0.05;
  // Differences nu_1 - nu_0 = (0, -0.2, 0), nu_2 - nu_1 = (0, 0, 0.05).
  EXPECT_NEAR(fp::input_rate_objective(p, in), 10.0 * 0.04 + 100.0 * 0.0025, 1e-12);
  p.previous_input = fp::Input(1.5, 0.1, 0.0);  // adds nu_0 - nu_{-1} = (0.5, 0, 0)
  EXPECT_NEAR(fp::input_rate_objective(p, in), 0.25 + 10.0 * 0.04 + 100.0 * 0.0025, 1e-12);
  EXPECT_NEAR(fp::input_objective(p, in), fp::input_rate_objective(p, in), 1e-15);
  const auto nlp = make_nlp(p);
  const fp::StateMatrix st = fp::rollout(p.initial_state, in, p.dt);
  EXPECT_NEAR(eval_f(*nlp, nlp->pack(in, st)), fp::input_rate_objective(p, in), 1e-12);
  p.input_rate_weights.setZero();
  EXPECT_EQ(fp::input_rate_objective(p, in), 0.0);
}

TEST(ShootingNlp, DerivativesWithTheInputRateTerm) {
  for (const bool previous : {false, true}) {
    const auto nlp = make_nlp(with_input_rate(small_problem(std::make_shared<BumpCost>(), 5), previous));
    check_derivatives(*nlp, 7 + (previous ? 1 : 0), 3);
  }
  fp::StpProblem stp = fp::generate_stp(0, 5).problem;
  stp.input_rate = Eigen::Vector3d(2.0, 5.0, 5.0);
  stp.previous_input = fp::Input(2.0, 0.05, -0.05);
  const auto nlp = make_nlp(fp::make_shooting_problem(stp));
  check_derivatives(*nlp, 9, 3);
}

TEST(ShootingNlp, DerivativesWithoutPositionCost) {
  const auto nlp = make_nlp(small_problem(nullptr, 5));
  check_derivatives(*nlp, 1, 4);
}

TEST(ShootingNlp, DerivativesWithYawedRidges) {
  // A yawed ridge couples x and y: the full 3x3 position block of the Hessian.
  fp::ShootingProblem p = small_problem(nullptr, 5);
  p.constraints.ridges[0].yaw = 0.6;
  p.constraints.ridges[1].yaw = -1.2;
  const auto nlp = make_nlp(p);
  EXPECT_EQ(nlp->hessian_nonzeros(), 6 + 4 * 15 + 6 * 5);
  check_derivatives(*nlp, 5, 4);
}

TEST(ShootingNlp, DerivativesWithAnalyticPositionCost) {
  const auto nlp = make_nlp(small_problem(std::make_shared<BumpCost>(), 5));
  check_derivatives(*nlp, 2, 4);
}

TEST(ShootingNlp, DerivativesOfTheLtpWithTheGp) {
  for (const int n : {0, 60}) {
    const fp::GeneratedLtp g = fp::generate_ltp(n, 11 + static_cast<std::uint64_t>(n));
    fp::ShootingProblem p = fp::make_shooting_problem(g.problem);
    // A shorter horizon keeps the dense FD cheap; the structure is per step.
    p.steps = 6;
    p.input_reference = fp::InputMatrix::Zero(3, 6);
    const auto nlp = make_nlp(p);
    check_derivatives(*nlp, 3 + static_cast<std::uint64_t>(n), 3);
  }
}

TEST(ShootingNlp, DerivativesOfTheStp) {
  const fp::GeneratedStp g = fp::generate_stp(0, 5);
  const auto nlp = make_nlp(fp::make_shooting_problem(g.problem));
  check_derivatives(*nlp, 4, 3);
}

TEST(ShootingNlp, CachesFollowNewX) {
  // Evaluating at x1 then x2 with new_x must not reuse x1's GP predictions.
  const fp::GeneratedLtp g = fp::generate_ltp(40, 3);
  const fp::ShootingProblem p = fp::make_shooting_problem(g.problem);
  auto a = make_nlp(p), b = make_nlp(p);
  std::mt19937_64 rng(9);
  const Eigen::VectorXd x1 = random_point(*a, rng), x2 = random_point(*a, rng);
  const Index n = a->num_variables();
  Eigen::VectorXd g1(n), g2(n), g2_fresh(n);
  double f = 0;
  a->eval_f(n, x1.data(), true, f);
  a->eval_grad_f(n, x1.data(), false, g1.data());
  a->eval_grad_f(n, x2.data(), true, g2.data());
  b->eval_grad_f(n, x2.data(), true, g2_fresh.data());
  EXPECT_EQ((g2 - g2_fresh).norm(), 0.0);
  EXPECT_GT((g1 - g2).norm(), 0.0);
}

// The GP reward split over a TaskTeam (gp_threads > 1) gives the bits of the
// single-threaded cost, at every order and count (including a value call
// followed by a Hessian call at the same points: the GP's per-thread reuse),
// and a whole solve gives the same answer.
TEST(GpRewardCost, ThreadsChangeNoBit) {
  const fp::GeneratedLtp g = fp::generate_ltp(150, 31);
  const floe::gp::GaussianProcess& gp = g.problem.gp;
  ASSERT_GE(gp.size(), fp::GpRewardCost::kParallelMinSamples);
  const fp::GpRewardCost one(gp, 0.7, 0.3, 1), two(gp, 0.7, 0.3, 2), three(gp, 0.7, 0.3, 3);
  // With derivatives: parts of whole 8-point SIMD blocks, about two per
  // thread, at most 32 points; values only: the GP's 32-point chunks.
  EXPECT_EQ(two.part_points(gp.size(), 20, 2), 8u);
  EXPECT_EQ(two.parts_for(gp.size(), 20, 1), 3);
  EXPECT_EQ(three.parts_for(gp.size(), 20, 2), 3);
  EXPECT_EQ(two.part_points(gp.size(), 540, 2), 32u);
  EXPECT_EQ(two.parts_for(gp.size(), 540, 2), 17);
  EXPECT_EQ(three.parts_for(gp.size(), 8, 2), 1);
  EXPECT_EQ(two.parts_for(gp.size(), 20, 0), 1);
  EXPECT_EQ(two.parts_for(gp.size(), 70, 0), 3);
  EXPECT_EQ(one.parts_for(gp.size(), 20, 2), 1);
  EXPECT_EQ(two.parts_for(fp::GpRewardCost::kParallelMinSamples - 1, 20, 2), 1);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const int count : {1, 7, 20, 33, 70}) {
    Eigen::Matrix3Xd pos(3, count);
    for (int k = 0; k < count; ++k) pos.col(k) << 400 * u(rng), 400 * u(rng), 5 + 40 * u(rng);
    for (const int order : {0, 2, 1}) {
      Eigen::VectorXd v1, v2, v3;
      Eigen::Matrix3Xd g1, g2, g3;
      std::vector<Eigen::Matrix3d> h1, h2, h3;
      one.evaluate(pos, order, v1, g1, h1);
      two.evaluate(pos, order, v2, g2, h2);
      three.evaluate(pos, order, v3, g3, h3);
      EXPECT_EQ(v1, v2) << count << " " << order;
      EXPECT_EQ(v1, v3) << count << " " << order;
      if (order >= 1) {
        EXPECT_EQ(g1, g2) << count << " " << order;
        EXPECT_EQ(g1, g3) << count << " " << order;
      }
      if (order >= 2) {
        EXPECT_EQ(h1, h2) << count << " " << order;
        EXPECT_EQ(h1, h3) << count << " " << order;
      }
    }
  }
  fp::SolverOptions o1, o2;
  o2.gp_threads = 2;
  fp::NlpSolver s1(o1), s2(o2);
  const fp::Solution a = s1.solve(g.problem), b = s2.solve(g.problem);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.objective, b.objective);
  EXPECT_EQ(a.inputs, b.inputs);
}

// A helper descheduled while it holds a part: the caller waits before its
// first claim until a helper has claimed one, the helper then stalls until
// the call has returned, so the caller runs that part itself (overtakes it)
// in every call - and the bits are those of one thread, at every order, with
// the stalled helper's late, discarded result in between.
std::atomic<bool> g_helper_holds_part{false};
std::atomic<unsigned> g_release{0};
void helper_stalls_holding_a_part(int thread, int part) {
  if (part < 0) {
    if (thread == 0)
      while (!g_helper_holds_part.load()) std::this_thread::yield();
    return;
  }
  if (thread == 0) return;
  const unsigned generation = g_release.load();
  g_helper_holds_part = true;
  while (g_release.load() == generation) std::this_thread::yield();
}

TEST(GpRewardCost, AStalledHelperChangesNoBit) {
  const fp::GeneratedLtp g = fp::generate_ltp(120, 32);
  const fp::GpRewardCost one(g.problem.gp, 0.7, 0.3, 1), three(g.problem.gp, 0.7, 0.3, 3);
  floe::core::TaskTeam& team = floe::core::TaskTeam::for_this_thread(2);  // the one `three` uses on this thread
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  team.set_claim_hook(helper_stalls_holding_a_part);
  team.set_scheduler_probe(nullptr);  // split whatever this machine's load
  for (const int count : {20, 33, 70}) {
    Eigen::Matrix3Xd pos(3, count);
    for (int k = 0; k < count; ++k) pos.col(k) << 400 * u(rng), 400 * u(rng), 5 + 40 * u(rng);
    for (const int order : {0, 2, 1}) {
      if (three.parts_for(g.problem.gp.size(), static_cast<std::size_t>(count), order) < 2) continue;  // not split
      Eigen::VectorXd v1, v3;
      Eigen::Matrix3Xd g1, g3;
      std::vector<Eigen::Matrix3d> h1, h3;
      one.evaluate(pos, order, v1, g1, h1);
      const std::uint64_t overtaken = team.parts_overtaken();
      g_helper_holds_part = false;
      while (!team.helpers_available()) {
      }  // the last call had no help (by design): let the team try again
      three.evaluate(pos, order, v3, g3, h3);
      g_release.fetch_add(1);
      EXPECT_GE(team.parts_overtaken(), overtaken + 1) << count << " " << order;
      EXPECT_EQ(v1, v3) << count << " " << order;
      if (order >= 1) {
        EXPECT_EQ(g1, g3) << count << " " << order;
      }
      if (order >= 2) {
        EXPECT_EQ(h1, h3) << count << " " << order;
      }
    }
  }
  team.set_claim_hook(nullptr);
  team.set_scheduler_probe(floe::core::TaskTeam::thread_schedstat);
}

TEST(ShootingNlp, IpoptDerivativeCheckerFindsNoErrors) {
  fp::SolverOptions options;
  fp::NlpSolver solver(options);
  std::vector<std::pair<std::string, fp::ShootingProblem>> problems;
  problems.push_back({"stp", fp::make_shooting_problem(fp::generate_stp(0, 21).problem)});
  problems.push_back({"ltp n=0", fp::make_shooting_problem(fp::generate_ltp(0, 22).problem)});
  problems.push_back({"ltp n=80", fp::make_shooting_problem(fp::generate_ltp(80, 23).problem)});
  problems.push_back({"bumps", small_problem(std::make_shared<BumpCost>(), 8)});
  problems.push_back({"bumps + input rate", with_input_rate(small_problem(std::make_shared<BumpCost>(), 8), true)});
  fp::LtpProblem ltp = fp::generate_ltp(80, 24).problem;
  ltp.weights.input_rate = Eigen::Vector3d(1.0, 50.0, 50.0);
  ltp.previous_input = fp::Input(2.0, 0.1, -0.1);
  problems.push_back({"ltp n=80 + input rate", fp::make_shooting_problem(ltp)});
  for (const auto& [name, p] : problems) {
    const fp::InputMatrix start = fp::steered_inputs(p.initial_state, p.constraints, fp::Horizon{p.steps, p.dt}, 0.8, -0.1, 3);
    const std::string report = solver.derivative_check(p, start);
    EXPECT_EQ(derivative_checker_errors(report), 0) << name << ":\n" << report.substr(0, 4000);
  }
}

// ---- the Bloom objective's level-set term (ltp_objective.hpp) ----------------

namespace {

// A generated LTP switched to the Bloom objective, its level the GP mean at
// the start so the contour runs through the horizon.
fp::LtpProblem bloom_problem(int samples, std::uint64_t seed, double level_set = 40.0) {
  fp::LtpProblem p = fp::generate_ltp(samples, seed).problem;
  p.weights.objective = fp::LtpObjective::Bloom;
  p.weights.level_set = level_set;
  p.weights.level = p.gp.predict(p.state.head<3>(), floe::gp::Derivatives::None).mean + 0.02;
  return p;
}

}  // namespace

TEST(LevelSetReward, DerivativesMatchFiniteDifferences) {
  for (const int n : {0, 60}) {
    const fp::LtpProblem p = bloom_problem(n, 31 + static_cast<std::uint64_t>(n));
    const double noise_var = std::pow(p.gp.hyperparameters().noise_std, 2);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> U(-30.0, 30.0);
    for (int trial = 0; trial < 20; ++trial) {
      Eigen::Vector3d x = p.state.head<3>() + Eigen::Vector3d(U(rng), U(rng), 0.1 * U(rng));
      x.z() = std::clamp(x.z(), 8.0, 28.0);
      // Levels on, near and far from the mean here: z about 0, +-1 and beyond 3.
      const double m = p.gp.predict(x, floe::gp::Derivatives::None).mean;
      for (const double offset : {0.0, 0.05, -0.1, 0.6}) {
        auto reward = [&](const Eigen::Vector3d& q, int order) {
          floe::gp::PointPrediction pp;
          p.gp.predict_points(q.data(), 1, order >= 2 ? floe::gp::Derivatives::Hessian : floe::gp::Derivatives::Gradient, &pp);
          return fp::level_set_reward(pp, m + offset, noise_var, order);
        };
        const fp::LevelSetReward r = reward(x, 2);
        EXPECT_GE(r.value, 0.0);
        // Relative to the largest entry, with a floor above the differences'
        // rounding (erfc and the GP's to ~1e-15 |L|, over h) and 1e-12 absolute
        // (deep in the tail, z < -20, where L < 1e-80 and h^2 terms dominate).
        const double tol_g = std::max({1e-5 * r.gradient.cwiseAbs().maxCoeff(), 1e-9 * r.value, 1e-12});
        const double tol_h = std::max({1e-4 * r.hessian.cwiseAbs().maxCoeff(), 1e-7 * r.value, 1e-12});
        for (int j = 0; j < 3; ++j) {
          const double h = 1e-4;  // m; the error shrinks as h^2 down to here, then rounding takes over
          Eigen::Vector3d xp = x, xm = x;
          xp[j] += h;
          xm[j] -= h;
          const double fd_g = (reward(xp, 0).value - reward(xm, 0).value) / (2 * h);
          EXPECT_NEAR(r.gradient[j], fd_g, tol_g) << "n " << n << " trial " << trial << " offset " << offset;
          const Eigen::Vector3d fd_h = (reward(xp, 1).gradient - reward(xm, 1).gradient) / (2 * h);
          for (int i = 0; i < 3; ++i)
            EXPECT_NEAR(r.hessian(i, j), fd_h[i], tol_h) << "n " << n << " trial " << trial << " offset " << offset;
        }
      }
    }
  }
}

TEST(LevelSetReward, IsTheBandWidthOnTheContourAndVanishesFarFromIt) {
  floe::gp::PointPrediction p;
  p.mean = 1.0;
  p.variance = 0.04;  // s = 0.2 with no noise
  EXPECT_NEAR(fp::level_set_reward(p, 1.0, 0.0, 0).value, 0.2, 1e-6);  // on the contour: s
  p.variance = 1e-4;  // mapped: the same contour pays 100x less
  EXPECT_NEAR(fp::level_set_reward(p, 1.0, 0.0, 0).value, 0.01, 1e-6);
  p.variance = 0.04;
  p.mean = 0.0;  // five standard deviations below the level
  EXPECT_LT(fp::level_set_reward(p, 1.0, 0.0, 0).value, 1e-6);
  // Symmetric in m - h.
  p.mean = 1.13;
  const double above = fp::level_set_reward(p, 1.0, 0.0, 0).value;
  p.mean = 0.87;
  EXPECT_DOUBLE_EQ(fp::level_set_reward(p, 1.0, 0.0, 0).value, above);
}

TEST(GpRewardCost, PaperObjectiveAndAZeroLevelSetWeightAreThePapersBitForBit) {
  const fp::GeneratedLtp g = fp::generate_ltp(60, 41);
  fp::ShootingProblem p = fp::make_shooting_problem(g.problem);
  const fp::InputMatrix in = fp::default_initial_inputs(p.constraints, p.steps);
  const Eigen::Matrix3Xd pos = fp::rollout(p.initial_state, in, p.dt).topRows<3>();
  auto evaluate = [&](const fp::PositionCost& c) {
    Eigen::VectorXd v;
    Eigen::Matrix3Xd gr;
    std::vector<Eigen::Matrix3d> h;
    c.evaluate(pos, 2, v, gr, h);
    Eigen::VectorXd all(v.size() * 13);
    for (Eigen::Index k = 0; k < v.size(); ++k) {
      all[13 * k] = v[k];
      all.segment<3>(13 * k + 1) = gr.col(k);
      all.segment<9>(13 * k + 4) = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(h[static_cast<std::size_t>(k)].data());
    }
    return all;
  };
  const Eigen::VectorXd paper = evaluate(fp::GpRewardCost(g.problem.gp, g.problem.weights.variance, g.problem.weights.mean));
  EXPECT_EQ(evaluate(*p.position_cost), paper);
  fp::LtpWeights bloom = g.problem.weights;
  bloom.objective = fp::LtpObjective::Bloom;
  bloom.level_set = 0.0;
  EXPECT_EQ(evaluate(fp::GpRewardCost(g.problem.gp, bloom)), paper);
  bloom.level_set = 10.0;
  EXPECT_NE(evaluate(fp::GpRewardCost(g.problem.gp, bloom)), paper);
}

TEST(ShootingNlp, DerivativesOfTheBloomLtp) {
  for (const int n : {0, 60}) {
    fp::ShootingProblem p = fp::make_shooting_problem(bloom_problem(n, 51 + static_cast<std::uint64_t>(n)));
    p.steps = 6;
    p.input_reference = fp::InputMatrix::Zero(3, 6);
    const auto nlp = make_nlp(p);
    check_derivatives(*nlp, 5 + static_cast<std::uint64_t>(n), 3);
  }
}

TEST(ShootingNlp, IpoptDerivativeCheckerFindsNoErrorsInTheBloomLtp) {
  fp::SolverOptions options;
  fp::NlpSolver solver(options);
  for (const int n : {0, 80}) {
    const fp::ShootingProblem p = fp::make_shooting_problem(bloom_problem(n, 61 + static_cast<std::uint64_t>(n)));
    const fp::InputMatrix start = fp::steered_inputs(p.initial_state, p.constraints, fp::Horizon{p.steps, p.dt}, 0.8, -0.1, 3);
    const std::string report = solver.derivative_check(p, start);
    EXPECT_EQ(derivative_checker_errors(report), 0) << "bloom n=" << n << ":\n" << report.substr(0, 4000);
  }
}
