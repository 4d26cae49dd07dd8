// Starts solved on several threads give exactly the sequential results; the
// round-robin spreads the guesses over calls; a feasible STP reference is
// certified optimal without a solve, an infeasible one is still solved.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "floe/planning/generator.hpp"
#include "floe/planning/multistart.hpp"
#include "floe/planning/planners.hpp"

using namespace floe::planning;

TEST(SpreadStarts, ParallelStartsEqualSequentialOnes) {
  for (const int n : {0, 60, 200}) {
    const GeneratedLtp g = generate_ltp(n, 11 + static_cast<std::uint64_t>(n));
    const ShootingProblem sp = make_shooting_problem(g.problem);
    const auto guesses = initial_guesses(g.problem.state, g.problem.constraints, g.problem.horizon, 5);
    NlpSolver a, b, c;
    const MultistartResult seq = solve_multistart(a, sp, guesses);
    const MultistartResult par = solve_multistart(std::vector<NlpSolver*>{&b, &c}, sp, guesses);
    ASSERT_EQ(seq.starts.size(), par.starts.size());
    EXPECT_EQ(seq.winner, par.winner) << "n = " << n;
    for (std::size_t i = 0; i < seq.starts.size(); ++i) {
      EXPECT_EQ(seq.starts[i].name, par.starts[i].name);
      EXPECT_EQ(seq.starts[i].solution.iterations, par.starts[i].solution.iterations);
      EXPECT_TRUE(seq.starts[i].solution.inputs == par.starts[i].solution.inputs) << "start " << i << ", n = " << n;
      EXPECT_EQ(seq.starts[i].solution.objective, par.starts[i].solution.objective);
    }
    EXPECT_EQ(seq.total_iterations, par.total_iterations);
  }
}

TEST(SpreadStarts, RoundRobinAlternativesAfterTheFirstCall) {
  const GeneratedLtp g = generate_ltp(30, 5);
  LtpPlannerSettings settings;
  settings.guesses = 4;
  settings.alternatives_per_call = 1;
  settings.alternatives_every = 2;
  settings.threads = 2;
  LtpPlanner planner(SolverOptions{}, settings);
  std::optional<Plan> previous;
  std::vector<std::vector<std::string>> names;
  double t = 0;
  LtpProblem p = g.problem;
  for (int call = 0; call < 5; ++call, t += 2.0) {
    const LtpPlanResult r = planner.plan(p, t, previous);
    std::vector<std::string> starts;
    for (const auto& s : r.starts) starts.push_back(s.name);
    names.push_back(starts);
    ASSERT_EQ(r.source, PlanSource::Solve);
    previous = r.plan;
    p.state = r.plan.states.col(0);  // the planner state one step later
  }
  // Call 0 has no warm start: all four guesses. Then warm + one alternative on
  // every 2nd call (round-robin), warm alone in between.
  EXPECT_EQ(names[0].size(), 4u);
  EXPECT_EQ(names[1], (std::vector<std::string>{"warm", names[0][0]}));
  EXPECT_EQ(names[2], (std::vector<std::string>{"warm"}));
  EXPECT_EQ(names[3], (std::vector<std::string>{"warm", names[0][1]}));
  EXPECT_EQ(names[4], (std::vector<std::string>{"warm"}));
}

// background_alternatives: a call returns after its warm start; its
// alternative is solved after it and joins the next call as a start beside
// the warm start (shifted like it), so the answers do not depend on timing.
TEST(SpreadStarts, BackgroundAlternativesJoinTheNextCall) {
  const GeneratedLtp g = generate_ltp(30, 5);
  LtpPlannerSettings settings;
  settings.guesses = 4;
  settings.alternatives_per_call = 1;
  settings.alternatives_every = 1;
  settings.threads = 2;
  settings.background_alternatives = true;
  const auto run = [&](LtpPlannerSettings s) {
    LtpPlanner planner(SolverOptions{}, s);
    std::optional<Plan> previous;
    std::vector<LtpPlanResult> results;
    LtpProblem p = g.problem;
    double t = 0;
    for (int call = 0; call < 4; ++call, t += 2.0) {
      results.push_back(planner.plan(p, t, previous));
      EXPECT_EQ(results.back().source, PlanSource::Solve) << "call " << call;
      previous = results.back().plan;
      p.state = results.back().plan.states.col(0);
    }
    return results;
  };
  const std::vector<LtpPlanResult> a = run(settings);
  std::vector<std::vector<std::string>> names;
  for (const auto& r : a) {
    names.emplace_back();
    for (const auto& s : r.starts) names.back().push_back(s.name);
  }
  // Call 0 (no warm start) solves all four guesses in the call; call 1 the warm
  // start alone (its alternative, the first of the list, runs after it); call 2
  // the warm start and that alternative's answer moved on by one step.
  EXPECT_EQ(names[0].size(), 4u);
  EXPECT_EQ(names[1], (std::vector<std::string>{"warm"}));
  ASSERT_GE(names[2].size(), 1u);
  EXPECT_EQ(names[2][0], "warm");
  ASSERT_EQ(names[2].size(), 2u) << "the first alternative was feasible on this problem";
  EXPECT_EQ(names[2][1], names[0][0] + "+bg");
  EXPECT_GT(a[2].total_iterations, a[2].starts[0].solution.iterations + a[2].starts[1].solution.iterations)
      << "the joined alternative's iterations are counted";
  // Bit-identical on one thread and on two: nothing depends on when the background finishes.
  settings.threads = 1;
  const std::vector<LtpPlanResult> b = run(settings);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(a[i].plan.inputs == b[i].plan.inputs) << "call " << i;
    EXPECT_EQ(a[i].winner, b[i].winner);
    EXPECT_EQ(a[i].total_iterations, b[i].total_iterations);
  }
}

TEST(StpCertification, FeasibleReferenceIsTheOptimumWithoutASolve) {
  const GeneratedStp g = generate_stp(0, 3);
  StpProblem p = g.problem;
  // A straight, level reference far from everything is feasible.
  p.state << 150, 30, 20, 0, 0;
  p.reference.inputs = InputMatrix::Zero(3, 20);
  p.reference.inputs.row(0).setConstant(2.0);
  p.reference.offset = 0;
  p.constraints.ice_draft = 1.0;
  StpPlanner certified(SolverOptions{});
  const StpStepResult r = certified.step(p, 0.0);
  EXPECT_EQ(r.source, PlanSource::Solve);
  EXPECT_EQ(r.solution.iterations, 0);
  EXPECT_EQ(r.solution.objective, 0.0);
  EXPECT_TRUE(r.solution.inputs == stp_reference_inputs(p));
  // Ipopt agrees: the same optimum.
  StpPlannerSettings solve_always;
  solve_always.certify_reference = false;
  StpPlanner solver(SolverOptions{}, solve_always);
  const StpStepResult s = solver.step(p, 0.0);
  EXPECT_GT(s.solution.iterations, 0);
  EXPECT_NEAR(s.solution.objective, 0.0, 1e-8);
  EXPECT_LT((s.solution.inputs - r.solution.inputs).cwiseAbs().maxCoeff(), 1e-4);
  // A reference into the ice margin is not certified: it is solved, and the answer stays feasible.
  p.state << 150, 30, 6.3, 0.2, 0;  // climbing at 0.4 m/s towards z_min = 6 m: straight on crosses it
  p.reference.inputs.row(1).setConstant(0.0);
  const StpStepResult u = certified.step(p, 0.0);
  EXPECT_GT(u.solution.iterations, 0);
  EXPECT_LE(u.solution.max_constraint_violation, 1e-6);
  EXPECT_GT(u.solution.objective, 0.0);
}

// ranked_guesses: start 0 is the spec's guess (or the given one), then the two
// level 90 degree turns, then distinct pool guesses by non-decreasing score
// (rollout objective + 1000 x violation), deterministically.
TEST(RankedGuesses, OrderAndScores) {
  const GeneratedLtp g = generate_ltp(100, 21);
  const ShootingProblem sp = make_shooting_problem(g.problem);
  const auto guesses = ranked_guesses(sp, 12);
  ASSERT_EQ(guesses.size(), 12u);
  EXPECT_EQ(guesses[0].name, "default");
  EXPECT_TRUE(guesses[0].inputs == default_initial_inputs(g.problem.constraints, g.problem.horizon.steps));
  EXPECT_EQ(guesses[1].name, "right90");
  EXPECT_EQ(guesses[2].name, "left90");
  std::set<std::string> names;
  double previous = -INFINITY;
  for (std::size_t i = 0; i < guesses.size(); ++i) {
    EXPECT_TRUE(names.insert(guesses[i].name).second) << guesses[i].name;
    ASSERT_EQ(guesses[i].inputs.cols(), g.problem.horizon.steps);
    if (i < 3) continue;
    InputMatrix u;
    StateMatrix x;
    starting_point(sp, guesses[i].inputs, u, x);
    const Solution roll = evaluate_inputs(sp, u, SolveStatus::Solved);
    const double score = roll.objective + 1000.0 * roll.max_constraint_violation;
    // (ranked_guesses scores all rollouts in one batch: rounding may differ)
    EXPECT_GE(score, previous - 1e-9 * (1.0 + std::abs(previous))) << guesses[i].name;
    previous = score;
  }
  // Deterministic, a prefix for smaller counts, and the given first guess honoured.
  const auto again = ranked_guesses(sp, 8);
  for (std::size_t i = 0; i < again.size(); ++i) {
    EXPECT_EQ(again[i].name, guesses[i].name);
    EXPECT_TRUE(again[i].inputs == guesses[i].inputs);
  }
  const InputMatrix given = guesses[5].inputs;
  const auto with_first = ranked_guesses(sp, 3, &given);
  ASSERT_EQ(with_first.size(), 3u);
  EXPECT_EQ(with_first[0].name, "given");
  EXPECT_TRUE(with_first[0].inputs == given);
  // Past the pool (3 + 27), seeded random guesses fill up.
  const auto many = ranked_guesses(sp, 32);
  ASSERT_EQ(many.size(), 32u);
  EXPECT_EQ(many[30].name, "random0");
}
