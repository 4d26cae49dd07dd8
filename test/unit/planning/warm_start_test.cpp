// Warm starts in the loop (planners.hpp WarmStart, solver.hpp Multipliers)
// and plan sequences (plan_sequence.hpp) on sequences exported from the
// paper mission (test/data/plan_sequences, `floe log export-plans`).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "floe/core/config.hpp"
#include "floe/core/error.hpp"
#include "floe/planning/config.hpp"
#include "floe/planning/plan_sequence.hpp"

namespace fp = floe::planning;

namespace {

std::string data(const std::string& name) { return std::string(FLOE_SOURCE_DIR) + "/test/data/plan_sequences/" + name; }

int total_iterations(const std::vector<fp::SequenceSolve>& solves) {
  int n = 0;
  for (const auto& s : solves) n += s.solution.iterations;
  return n;
}

// Warm and cold reach the same answer (within the solver's tolerance) on
// every problem, and warm needs fewer iterations over the sequence.
void expect_same_answers_fewer_iterations(const std::vector<fp::SequenceSolve>& cold,
                                          const std::vector<fp::SequenceSolve>& warm) {
  ASSERT_EQ(cold.size(), warm.size());
  int dual_starts = 0;
  for (std::size_t i = 0; i < cold.size(); ++i) {
    SCOPED_TRACE("problem " + std::to_string(i));
    ASSERT_TRUE(fp::is_feasible(cold[i].solution));
    ASSERT_TRUE(fp::is_feasible(warm[i].solution));
    EXPECT_NEAR(warm[i].solution.objective, cold[i].solution.objective,
                1e-5 * std::max(1.0, std::abs(cold[i].solution.objective)));
    EXPECT_LT((warm[i].solution.inputs - cold[i].solution.inputs).cwiseAbs().maxCoeff(), 1e-3);
    dual_starts += warm[i].warm_dual ? 1 : 0;
  }
  EXPECT_GT(dual_starts, 0);
  EXPECT_LT(total_iterations(warm), total_iterations(cold));
}

TEST(WarmStart, StpSequenceSameAnswersFewerIterations) {
  const fp::PlanSequence seq = fp::load_plan_sequence(data("stp_under_ice.json"));
  ASSERT_EQ(seq.kind, fp::ProblemKind::Stp);
  const auto cold = fp::solve_plan_sequence(seq, {}, fp::WarmStart::Off);
  const auto warm = fp::solve_plan_sequence(seq, {}, fp::WarmStart::PrimalDual);
  expect_same_answers_fewer_iterations(cold, warm);
  int ipopt = 0;
  for (const auto& s : cold) ipopt += s.solution.iterations > 0 ? 1 : 0;
  EXPECT_GE(ipopt, 5);  // the window holds Ipopt solves, not only certified references
}

TEST(WarmStart, LtpSequenceDualsSaveIterationsOverThePrimalStart) {
  // The LTP is non-convex: the cold default guess finds other local optima,
  // so the comparison is with the same primal start (the previous plan).
  fp::SolverOptions options;
  const fp::PlanSequence seq = fp::load_plan_sequence(data("ltp_under_ice.json"));
  ASSERT_EQ(seq.kind, fp::ProblemKind::Ltp);
  const auto primal = fp::solve_plan_sequence(seq, options, fp::WarmStart::Primal);
  const auto warm = fp::solve_plan_sequence(seq, options, fp::WarmStart::PrimalDual);
  expect_same_answers_fewer_iterations(primal, warm);
  for (const auto& s : primal) EXPECT_FALSE(s.warm_dual);
}

TEST(WarmStart, ShiftMultipliersMovesStepsAndRepeatsTheLast) {
  const int steps = 3, ridges = 1;
  fp::Multipliers d;
  d.z_lower = Eigen::VectorXd::LinSpaced(8 * steps, 0, 8 * steps - 1);
  d.z_upper = -d.z_lower;
  d.lambda = Eigen::VectorXd::LinSpaced(steps * (5 + ridges), 100, 100 + steps * (5 + ridges) - 1);
  ASSERT_TRUE(d.fits(steps, ridges));
  EXPECT_FALSE(d.fits(steps, 0));
  const fp::Multipliers s = fp::shift_multipliers(d, 1, steps, ridges);
  EXPECT_EQ(s.z_lower.segment(0, 8), d.z_lower.segment(8, 8));
  EXPECT_EQ(s.z_lower.segment(8, 8), d.z_lower.segment(16, 8));
  EXPECT_EQ(s.z_lower.segment(16, 8), d.z_lower.segment(16, 8));
  EXPECT_EQ(s.z_upper.segment(0, 8), d.z_upper.segment(8, 8));
  EXPECT_EQ(s.lambda.segment(0, 5), d.lambda.segment(5, 5));
  EXPECT_EQ(s.lambda.segment(10, 5), d.lambda.segment(10, 5));
  // Ridge rows (after the 5 N defect rows) shift alike.
  EXPECT_EQ(s.lambda[15], d.lambda[16]);
  EXPECT_EQ(s.lambda[17], d.lambda[17]);
  EXPECT_EQ(fp::shift_multipliers(d, 0, steps, ridges).lambda, d.lambda);
}

TEST(WarmStart, SequenceRoundTrip) {
  for (const char* name : {"stp_under_ice.json", "ltp_under_ice.json"}) {
    SCOPED_TRACE(name);
    const fp::PlanSequence a = fp::load_plan_sequence(data(name));
    const std::string text = fp::plan_sequence_json(a);
    const fp::PlanSequence b = fp::parse_plan_sequence(floe::core::ConfigDocument::from_string(text, "round-trip.json"));
    ASSERT_EQ(a.entries.size(), b.entries.size());
    EXPECT_EQ(a.kind, b.kind);
    EXPECT_EQ(a.certify_reference, b.certify_reference);
    EXPECT_EQ(a.ice_recovery, b.ice_recovery);
    for (std::size_t i = 0; i < a.entries.size(); ++i) {
      EXPECT_EQ(a.entries[i].t, b.entries[i].t);
      ASSERT_EQ(a.entries[i].previous.has_value(), b.entries[i].previous.has_value());
      if (a.entries[i].previous) {
        EXPECT_EQ(a.entries[i].previous->inputs, b.entries[i].previous->inputs);
      }
    }
    EXPECT_EQ(fp::plan_sequence_json(b), text);
  }
}

TEST(WarmStart, ConfigKeys) {
  const auto doc = floe::core::ConfigDocument::from_string(
      "ltp: {warm_start: primal_dual, solver: {warm_mu_init: 1.0e-6, warm_bound_push: 1.0e-4}}\n"
      "stp: {warm_start: primal}\n",
      "w.yaml");
  fp::LtpConfig l;
  fp::load_ltp_config(doc.section("ltp"), l);
  EXPECT_EQ(l.planner.warm_start, fp::WarmStart::PrimalDual);
  EXPECT_EQ(l.solver.warm.mu_init, 1e-6);
  EXPECT_EQ(l.solver.warm.bound_push, 1e-4);
  fp::StpConfig s;
  fp::load_stp_config(doc.section("stp"), s);
  EXPECT_EQ(s.planner.warm_start, fp::WarmStart::Primal);
  const auto bad = floe::core::ConfigDocument::from_string("stp: {warm_start: dual}\n", "b.yaml");
  try {
    fp::StpConfig c;
    fp::load_stp_config(bad.section("stp"), c);
    FAIL() << "accepted warm_start: dual";
  } catch (const floe::core::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("stp.warm_start"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("primal_dual"), std::string::npos) << e.what();
  }
}

}  // namespace

namespace {

// LtpPlanner in the loop on the exported problems, each call given the plan
// its previous call put in force (as LtpSession does).
std::vector<fp::LtpPlanResult> plan_in_the_loop(const fp::PlanSequence& seq, fp::WarmStart mode) {
  fp::LtpPlannerSettings settings;
  settings.guesses = 1;  // the warm start and the default guess
  settings.warm_start = mode;
  fp::LtpPlanner planner({}, settings);
  std::optional<fp::Plan> previous;
  std::vector<fp::LtpPlanResult> out;
  for (const auto& e : seq.entries) {
    out.push_back(planner.plan(*e.ltp, e.t, previous));
    previous = out.back().plan;
  }
  return out;
}

TEST(WarmStart, LtpPlannerGivesTheWarmStartItsMultipliers) {
  const fp::PlanSequence seq = fp::load_plan_sequence(data("ltp_under_ice.json"));
  const auto primal = plan_in_the_loop(seq, fp::WarmStart::Primal);
  const auto dual = plan_in_the_loop(seq, fp::WarmStart::PrimalDual);
  int primal_iterations = 0, dual_iterations = 0, dual_starts = 0;
  for (std::size_t i = 1; i < seq.entries.size(); ++i) {
    ASSERT_EQ(primal[i].starts.at(0).name, "warm");
    ASSERT_EQ(dual[i].starts.at(0).name, "warm");
    EXPECT_FALSE(primal[i].starts[0].solution.warm);
    EXPECT_FALSE(dual[i].starts[1].solution.warm);  // the alternative starts cold
    primal_iterations += primal[i].starts[0].solution.iterations;
    dual_iterations += dual[i].starts[0].solution.iterations;
    dual_starts += dual[i].starts[0].solution.warm ? 1 : 0;
    EXPECT_EQ(dual[i].source, fp::PlanSource::Solve);
  }
  EXPECT_FALSE(dual[0].starts[0].solution.warm);  // the first call has nothing to start from
  EXPECT_GT(dual_starts, 0);
  EXPECT_LT(dual_iterations, primal_iterations);
}

}  // namespace
