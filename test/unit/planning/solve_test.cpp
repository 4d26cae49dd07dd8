// Solves: generated instances of every size satisfy all constraints when
// re-simulated; the STP tracks a feasible reference and deviates from an
// unsafe one; the shared reference instances are solved at least as well as
// the reference answers; the multistart reaches the best known objectives.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "floe/core/angles.hpp"
#include "floe/core/config.hpp"
#include "floe/planning/generator.hpp"
#include "floe/planning/multistart.hpp"
#include "floe/planning/problem_file.hpp"
#include "floe/planning/solver.hpp"

namespace fp = floe::planning;

namespace {

const std::string kReference = std::string(FLOE_SHARED_DIR) + "/reference/planning";

// Independent check of an answer: re-simulate its inputs and test every
// constraint directly (not through Constraints::max_violation).
void expect_feasible(const fp::Solution& s, const fp::State& state, const fp::Constraints& c, double dt,
                     double tol, const std::string& what) {
  const fp::StateMatrix sim = fp::rollout(state, s.inputs, dt);
  ASSERT_EQ(sim.cols(), s.states.cols()) << what;
  EXPECT_LT((sim - s.states).cwiseAbs().maxCoeff(), 1e-12) << what << ": states are not the re-simulated inputs";
  const fp::Bounds& b = c.bounds;
  for (Eigen::Index k = 0; k < sim.cols(); ++k) {
    const auto e = sim.col(k);
    const auto u = s.inputs.col(k);
    EXPECT_GE(u[0], b.u.lo - tol) << what;
    EXPECT_LE(u[0], b.u.hi + tol) << what;
    EXPECT_GE(u[1], b.q.lo - tol) << what;
    EXPECT_LE(u[1], b.q.hi + tol) << what;
    EXPECT_GE(u[2], b.r.lo - tol) << what;
    EXPECT_LE(u[2], b.r.hi + tol) << what;
    EXPECT_GE(e[0], b.x.lo - tol) << what << " step " << k + 1;
    EXPECT_LE(e[0], b.x.hi + tol) << what << " step " << k + 1;
    EXPECT_GE(e[1], b.y.lo - tol) << what << " step " << k + 1;
    EXPECT_LE(e[1], b.y.hi + tol) << what << " step " << k + 1;
    EXPECT_LE(e[2], b.z.hi + tol) << what << " step " << k + 1;
    EXPECT_GE(e[2], c.ice_draft + c.min_clearance - tol) << what << " ice, step " << k + 1;
    EXPECT_GE(e[3], b.theta.lo - tol) << what;
    EXPECT_LE(e[3], b.theta.hi + tol) << what;
    for (const auto& r : c.ridges) {
      const Eigen::Vector3d d = (e.head<3>() - r.center).cwiseQuotient(r.semi_axes);
      EXPECT_GE(d.squaredNorm(), 1.0 - tol) << what << " ridge, step " << k + 1;
    }
  }
  EXPECT_LE(s.max_constraint_violation, tol) << what;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

class GeneratedInstances : public ::testing::TestWithParam<int> {};

TEST_P(GeneratedInstances, SolvedAnswersAreFeasibleWhenResimulated) {
  const int n = GetParam();
  fp::NlpSolver solver;
  int solved = 0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const fp::GeneratedLtp ltp = fp::generate_ltp(n, 100 * seed + static_cast<std::uint64_t>(n));
    const fp::Solution a = solver.solve(ltp.problem);
    const std::string what = "ltp n=" + std::to_string(n) + " seed " + std::to_string(seed);
    if (a.status == fp::SolveStatus::Solved) {
      ++solved;
      expect_feasible(a, ltp.problem.state, ltp.problem.constraints, ltp.problem.horizon.dt, 1e-6, what);
      EXPECT_NEAR(a.objective, fp::ltp_objective(ltp.problem, a.inputs, a.states), 1e-9 * std::max(1.0, std::abs(a.objective)));
    }
    const fp::GeneratedStp stp = fp::generate_stp(n, 200 * seed + static_cast<std::uint64_t>(n));
    const fp::Solution b = solver.solve(stp.problem);
    if (b.status == fp::SolveStatus::Solved) {
      ++solved;
      expect_feasible(b, stp.problem.state, stp.problem.constraints, stp.problem.horizon.dt, 1e-6,
                      "stp n=" + std::to_string(n) + " seed " + std::to_string(seed));
    }
  }
  EXPECT_GE(solved, 5) << "most generated problems should solve";
}

INSTANTIATE_TEST_SUITE_P(Sizes, GeneratedInstances, ::testing::Values(0, 50, 200, 400, 800));

TEST(GeneratedInstancesAtBounds, ActiveBoundsHoldWhenResimulated) {
  // Optima pressed against x = 300 m / the ice margin: with Ipopt's default
  // bound_relax_factor (1e-8) these re-simulate 2-3e-6 outside the bounds.
  fp::NlpSolver solver;
  for (const auto& [n, seed] : std::vector<std::pair<int, std::uint64_t>>{{100, 110001}, {400, 240000}}) {
    const fp::GeneratedLtp g = fp::generate_ltp(n, seed);
    const fp::Solution a = solver.solve(g.problem);
    ASSERT_EQ(a.status, fp::SolveStatus::Solved) << n;
    expect_feasible(a, g.problem.state, g.problem.constraints, g.problem.horizon.dt, 1e-7, "n=" + std::to_string(n));
  }
}

TEST(Generator, IsDeterministicAndRoundTripsThroughTheFileFormat) {
  const fp::GeneratedLtp a = fp::generate_ltp(30, 5), b = fp::generate_ltp(30, 5);
  EXPECT_EQ(fp::problem_json(a.problem, a.gp), fp::problem_json(b.problem, b.gp));
  EXPECT_EQ(a.gp.X.cols(), 30);
  const auto doc = floe::core::ConfigDocument::from_string(fp::problem_json(a.problem, a.gp), "gen.json");
  const fp::ProblemFile f = fp::parse_problem(doc);
  ASSERT_TRUE(f.ltp);
  EXPECT_EQ((f.ltp->state - a.problem.state).norm(), 0.0);
  EXPECT_EQ(f.ltp->gp.size(), 30u);
  fp::NlpSolver solver;
  EXPECT_NEAR(solver.solve(*f.ltp).objective, solver.solve(a.problem).objective, 1e-9);
  const fp::GeneratedStp s = fp::generate_stp(10, 6);
  const fp::ProblemFile fs = fp::parse_problem(floe::core::ConfigDocument::from_string(fp::problem_json(s.problem, s.gp), "s.json"));
  ASSERT_TRUE(fs.stp);
  EXPECT_EQ((fs.stp->reference.inputs - s.problem.reference.inputs).norm(), 0.0);
}

namespace {

fp::StpProblem open_water_stp() {
  fp::StpProblem p;
  p.state << 200, 60, 15, 0.0, 1.2;  // far from both ridges, 15 m deep
  p.constraints.ice_draft = 2.0;
  p.constraints.min_clearance = 5.0;
  p.constraints.ridges = {fp::Ridge{{100, 100, 0}, {75, 7.5, 15}}, fp::Ridge{{150, 200, 0}, {75, 7.5, 15}}};
  p.horizon = fp::Horizon{10, 0.2};
  p.reference.inputs.resize(3, 3);
  p.reference.inputs << 2.0, 2.0, 2.0, 0.02, -0.03, 0.01, 0.05, 0.1, -0.08;
  p.reference.dt = 1.0;
  p.reference.offset = 0.3;
  return p;
}

}  // namespace

TEST(Stp, ReferenceIndexRule) {
  fp::StpProblem p = open_water_stp();
  // floor((0.3 + 0.2 j) / 1.0): j = 0..3 -> 0, 4..8 -> 1, 9 -> 2.
  const fp::InputMatrix ref = fp::stp_reference_inputs(p);
  for (int j = 0; j < 10; ++j) {
    const int expect = j <= 3 ? 0 : (j <= 8 ? 1 : 2);
    EXPECT_EQ((ref.col(j) - p.reference.inputs.col(expect)).norm(), 0.0) << "step " << j;
  }
  p.reference.offset = 5.0;  // past the end: the last reference input
  EXPECT_EQ(p.reference.index(0, 0.2), 2);
}

TEST(Stp, FeasibleReferenceIsReproduced) {
  const fp::StpProblem p = open_water_stp();
  fp::NlpSolver solver;
  const fp::Solution s = solver.solve(p);
  ASSERT_EQ(s.status, fp::SolveStatus::Solved);
  const fp::InputMatrix ref = fp::stp_reference_inputs(p);
  EXPECT_LT((s.inputs - ref).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LT(s.objective, 1e-9);
  expect_feasible(s, p.state, p.constraints, p.horizon.dt, 1e-6, "open water");
}

TEST(Stp, DeviatesFromAReferenceIntoARidge) {
  fp::StpProblem p = open_water_stp();
  // Converging on ridge 1's flank at 10 m depth, where its side is at y = 100 - 7.5 sqrt(1 - (10/15)^2) = 94.4,
  // heading 0.6 rad east of north: straight on, the 5 s horizon ends 2.7 m inside; turning away is possible.
  p.horizon = fp::Horizon{10, 0.5};
  p.state << 100, 91.5, 10, 0.0, 0.6;
  p.reference.inputs = fp::InputMatrix(3, 1);
  p.reference.inputs << 2.0, 0.0, 0.0;  // straight on
  const fp::StateMatrix straight = fp::rollout(p.state, fp::stp_reference_inputs(p), p.horizon.dt);
  ASSERT_GT(p.constraints.max_violation(fp::stp_reference_inputs(p), straight), 0.1) << "the reference must be unsafe";
  fp::NlpSolver solver;
  const fp::Solution s = solver.solve(p);
  ASSERT_TRUE(s.status == fp::SolveStatus::Solved || s.status == fp::SolveStatus::Acceptable) << fp::to_string(s.status);
  expect_feasible(s, p.state, p.constraints, p.horizon.dt, 1e-6, "ridge ahead");
  EXPECT_GT(s.objective, 1e-4);
}

TEST(Stp, DeviatesFromAReferenceIntoTheIceMargin) {
  fp::StpProblem p = open_water_stp();
  const double z_min = p.constraints.z_min();
  p.state << 200, 60, z_min + 0.3, 0.12, 1.2;  // nose up, climbing toward the ice margin
  p.reference.inputs = fp::InputMatrix(3, 1);
  p.reference.inputs << 2.0, 0.02, 0.0;  // keeps climbing
  const fp::StateMatrix straight = fp::rollout(p.state, fp::stp_reference_inputs(p), p.horizon.dt);
  ASSERT_GT(p.constraints.max_violation(fp::stp_reference_inputs(p), straight), 0.05) << "the reference must be unsafe";
  fp::NlpSolver solver;
  const fp::Solution s = solver.solve(p);
  ASSERT_EQ(s.status, fp::SolveStatus::Solved);
  expect_feasible(s, p.state, p.constraints, p.horizon.dt, 1e-6, "ice ahead");
  EXPECT_LT(s.inputs.row(1).minCoeff(), 0.0) << "it has to pitch down";
}

TEST(SharedInstances, NoWorseThanTheReferenceAnswers) {
  const std::string dir = kReference + "/instances";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " is absent";
  fp::NlpSolver solver;
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string name = entry.path().stem().string();
    const std::string answer_path = kReference + "/answers/" + name + ".json";
    if (!std::filesystem::exists(answer_path)) continue;
    const auto answer = floe::core::ConfigDocument::from_string(read_file(answer_path), answer_path);
    const double reference = answer.root()["objective"].as<double>();
    const fp::ProblemFile file = fp::load_problem_file(entry.path().string());
    const fp::Solution s = file.ltp ? solver.solve(*file.ltp) : solver.solve(*file.stp);
    EXPECT_EQ(s.status, fp::SolveStatus::Solved) << name;
    EXPECT_LE(s.objective, reference + 1e-6 * std::abs(reference) + 1e-6) << name;
    EXPECT_LE(s.max_constraint_violation, 1e-6) << name;
    ++count;
  }
  EXPECT_EQ(count, 5);
}

TEST(SharedInstances, MultistartReachesTheBestKnown) {
  const std::string path = kReference + "/best_known.json";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is absent";
  const auto best = floe::core::ConfigDocument::from_string(read_file(path), path);
  fp::NlpSolver solver;
  int count = 0;
  for (const auto& kv : best.root()) {
    const std::string name = kv.first.as<std::string>();
    const double known = kv.second.as<double>();
    const fp::ProblemFile file = fp::load_problem_file(kReference + "/instances/" + name + ".json");
    ASSERT_TRUE(file.ltp) << name;
    const fp::MultistartResult r = fp::solve_multistart(solver, *file.ltp, 8);
    ASSERT_GE(r.winner, 0) << name;
    EXPECT_EQ(r.starts.size(), 8u);
    EXPECT_LE(r.best.objective, known + 0.01 * std::abs(known)) << name;
    ++count;
  }
  EXPECT_EQ(count, 3);
}

TEST(Multistart, KeepsTheBestFeasibleStartDeterministically) {
  const fp::GeneratedLtp g = fp::generate_ltp(100, 77);
  fp::NlpSolver solver;
  const fp::MultistartResult a = fp::solve_multistart(solver, g.problem, 6);
  const fp::MultistartResult b = fp::solve_multistart(solver, g.problem, 6);
  ASSERT_GE(a.winner, 0);
  EXPECT_EQ(a.winner, b.winner);
  EXPECT_EQ(a.best.objective, b.best.objective);
  for (const auto& s : a.starts) {
    if (fp::is_feasible(s.solution)) {
      EXPECT_GE(s.solution.objective, a.best.objective);
    }
  }
  EXPECT_EQ(a.starts[0].name, "default");
  // The default start is the single-start answer.
  EXPECT_EQ(a.starts[0].solution.objective, solver.solve(g.problem).objective);
}

TEST(Solver, LimitedMemoryHessianAlsoSolves) {
  const fp::GeneratedLtp g = fp::generate_ltp(50, 8);
  fp::SolverOptions o;
  o.hessian = fp::HessianMode::LimitedMemory;
  fp::NlpSolver solver(o);
  const fp::Solution s = solver.solve(g.problem);
  EXPECT_TRUE(s.status == fp::SolveStatus::Solved || s.status == fp::SolveStatus::Acceptable) << fp::to_string(s.status);
  if (s.status == fp::SolveStatus::Solved) expect_feasible(s, g.problem.state, g.problem.constraints, 2.0, 1e-6, "lbfgs");
}

TEST(Solver, StatusesOfLimitsAndInfeasibility) {
  const fp::GeneratedLtp g = fp::generate_ltp(50, 9);
  fp::SolverOptions o;
  o.max_iter = 1;
  EXPECT_EQ(fp::NlpSolver(o).solve(g.problem).status, fp::SolveStatus::IterationLimit);

  // Wall-time limit through the caller's clock: a clock that jumps 1 s per reading.
  fp::SolverOptions t;
  double fake = 0.0;
  t.clock = [&fake] { return fake += 1.0; };
  t.max_wall_time = 2.5;
  EXPECT_EQ(fp::NlpSolver(t).solve(g.problem).status, fp::SolveStatus::TimeLimit);

  // Ipopt's max_cpu_time still works with floe's Ipopt::CpuTime (solver.cpp):
  // 10 us of CPU is far less than one iteration, and without the limit the
  // same solver set-up solves.
  fp::SolverOptions c;
  c.max_cpu_time = 1e-5;
  EXPECT_EQ(fp::NlpSolver(c).solve(g.problem).status, fp::SolveStatus::TimeLimit);
  EXPECT_EQ(fp::NlpSolver().solve(g.problem).status, fp::SolveStatus::Solved);

  fp::LtpProblem bad = g.problem;
  bad.constraints.ice_draft = 40.0;  // the ice margin lies below z_hi: nothing is feasible
  const fp::Solution s = fp::NlpSolver().solve(bad);
  EXPECT_EQ(s.status, fp::SolveStatus::Infeasible);
  EXPECT_GT(s.max_constraint_violation, 1.0);
}
