// Fallback semantics of the planners and the safe fallback sequence.
#include <gtest/gtest.h>

#include <cmath>

#include "floe/core/angles.hpp"
#include "floe/planning/fallback.hpp"
#include "floe/planning/generator.hpp"
#include "floe/planning/planners.hpp"

namespace fp = floe::planning;

namespace {

fp::Constraints paper_constraints() {
  fp::Constraints c;
  c.ice_draft = 2.0;
  c.min_clearance = 5.0;
  c.ridges = {fp::Ridge{{100, 100, 0}, {75, 7.5, 15}}, fp::Ridge{{150, 200, 0}, {75, 7.5, 15}}};
  return c;
}

double max_violation_of(const fp::Plan& plan, const fp::Constraints& c) {
  return c.max_violation(plan.inputs, plan.states);
}

}  // namespace

TEST(Fallback, LevelsOffAndHoldsHeadingInOpenWater) {
  const fp::Constraints c = paper_constraints();
  fp::State s;
  s << 220, 60, 15, 0.2, 0.4;  // nose up, far from everything
  const fp::InputMatrix in = fp::safe_fallback_inputs(s, c, 10, 2.0);
  const fp::StateMatrix st = fp::rollout(s, in, 2.0);
  EXPECT_LT(std::abs(st(3, 9)), 1e-9) << "levels off";
  EXPECT_EQ(in.row(2).cwiseAbs().maxCoeff(), 0.0) << "holds heading";
  EXPECT_LE(c.max_violation(in, st), 0.0);
}

TEST(Fallback, DescendsAwayFromTheIce) {
  const fp::Constraints c = paper_constraints();
  fp::State s;
  s << 220, 60, c.z_min() + 0.5, 0.0, 0.4;
  const fp::InputMatrix in = fp::safe_fallback_inputs(s, c, 5, 2.0);
  const fp::StateMatrix st = fp::rollout(s, in, 2.0);
  EXPECT_GT(st(2, 4), s[2] + 1.0);
  EXPECT_LE(c.max_violation(in, st), 0.0);
}

TEST(Fallback, ClimbsFromTheBottomBound) {
  const fp::Constraints c = paper_constraints();
  fp::State s;
  s << 220, 60, 29.5, 0.0, 0.4;
  const fp::StateMatrix st = fp::rollout(s, fp::safe_fallback_inputs(s, c, 5, 2.0), 2.0);
  EXPECT_LT(st(2, 4), 29.5);
}

TEST(Fallback, KeepsClearOfRidgesAndTheBox) {
  const fp::Constraints c = paper_constraints();
  // Headed at ridge 1's flank, the box edge, and ridge 2's end, from 25-40 m away.
  const std::vector<std::array<double, 5>> starts = {
      {100, 60, 10, 0, floe::core::kPi / 2},   // north of... heading east into ridge 1 (y = 92.5)
      {100, 135, 10, 0, -floe::core::kPi / 2},  // heading west into ridge 1 (y = 107.5)
      {270, 150, 12, 0, 0.0},                   // heading north at the x = 300 edge
      {150, 30, 12, 0, floe::core::kPi},        // heading south at the x = 0 edge? (x = 150: far) -> west
      {60, 200, 9, 0, 0.0},                     // heading north toward ridge 2's end (x = 75)
  };
  for (const auto& a : starts) {
    fp::State s;
    s << a[0], a[1], a[2], a[3], a[4];
    const fp::InputMatrix in = fp::safe_fallback_inputs(s, c, 30, 2.0);
    const fp::StateMatrix st = fp::rollout(s, in, 2.0);
    EXPECT_LE(c.max_violation(in, st), 0.0) << "from " << s.transpose();
  }
}

TEST(Plans, ShiftKeepsTheTrajectoryAndPadsWithTheFallback) {
  const fp::Constraints c = paper_constraints();
  fp::Plan p;
  p.t0 = 10.0;
  p.dt = 2.0;
  p.initial_state << 200, 60, 15, 0, 0.3;
  p.inputs = fp::InputMatrix(3, 5);
  p.inputs << 2, 2, 2, 2, 2, 0.01, 0.02, -0.01, 0, 0, 0.05, 0.05, 0.05, 0.05, 0.05;
  p.states = fp::rollout(p.initial_state, p.inputs, p.dt);
  EXPECT_EQ(fp::steps_elapsed(p, 13.9), 1);
  EXPECT_EQ(fp::steps_elapsed(p, 14.0), 2);
  EXPECT_EQ(fp::steps_elapsed(p, 5.0), 0);
  const fp::Plan s = fp::shift_plan(p, 2, c);
  EXPECT_EQ(s.t0, 14.0);
  EXPECT_EQ(s.steps(), 5);
  EXPECT_EQ((s.initial_state - p.states.col(1)).norm(), 0.0);
  EXPECT_EQ((s.inputs.leftCols(3) - p.inputs.rightCols(3)).norm(), 0.0);
  EXPECT_EQ((s.states.leftCols(3) - p.states.rightCols(3)).norm(), 0.0);
  EXPECT_LT((s.states - fp::rollout(s.initial_state, s.inputs, s.dt)).norm(), 1e-9);
}

TEST(LtpPlanner, WarmStartAndFailuresKeepAFeasiblePlanInForce) {
  const fp::GeneratedLtp g = fp::generate_ltp(60, 31);
  fp::LtpPlannerSettings settings;
  settings.guesses = 3;
  fp::LtpPlanner planner(fp::SolverOptions{}, settings);
  const fp::LtpPlanResult first = planner.plan(g.problem, 100.0, std::nullopt);
  ASSERT_EQ(first.source, fp::PlanSource::Solve) << first.message;
  ASSERT_GE(first.winner, 0);
  EXPECT_EQ(first.starts.size(), 3u);
  EXPECT_LE(max_violation_of(first.plan, g.problem.constraints), 1e-6);

  // One step later, from the plan's own next state: the warm start is start 0.
  fp::LtpProblem next = g.problem;
  next.state = first.plan.states.col(0);
  const fp::LtpPlanResult second = planner.plan(next, 102.0, first.plan);
  ASSERT_EQ(second.source, fp::PlanSource::Solve);
  EXPECT_EQ(second.starts.size(), 4u);
  EXPECT_EQ(second.starts[0].name, "warm");
  EXPECT_EQ(second.plan.t0, 102.0);

  // Injected failure: one Ipopt iteration per start. The previous plan stays in force, shifted.
  fp::SolverOptions one;
  one.max_iter = 1;
  fp::LtpPlanner failing(one, settings);
  const fp::LtpPlanResult failed = failing.plan(next, 104.0, second.plan);
  EXPECT_EQ(failed.source, fp::PlanSource::Previous) << failed.message;
  EXPECT_EQ(failed.status, fp::SolveStatus::IterationLimit);
  EXPECT_EQ(failed.winner, -1);
  EXPECT_FALSE(failed.message.empty());
  EXPECT_EQ(failed.plan.t0, 104.0);
  EXPECT_EQ((failed.plan.inputs.leftCols(19) - second.plan.inputs.rightCols(19)).norm(), 0.0);
  EXPECT_LE(max_violation_of(failed.plan, next.constraints), 1e-6);

  // No previous plan at all: the safe fallback, feasible here.
  const fp::LtpPlanResult none = failing.plan(next, 104.0, std::nullopt);
  EXPECT_EQ(none.source, fp::PlanSource::Fallback);
  EXPECT_EQ(none.plan.steps(), 20);

  // A late result is replaced by the previous plan.
  const fp::LtpPlanResult late = fp::LtpPlanner::reject_late(second, 106.0, first.plan, next.constraints);
  EXPECT_EQ(late.source, fp::PlanSource::Previous);
  EXPECT_EQ(late.plan.t0, 106.0);
}

TEST(StpPlanner, UsesTheRestOfItsLastSolutionThenTheFallback) {
  const fp::GeneratedStp g = fp::generate_stp(0, 41);
  fp::StpPlanner planner(fp::SolverOptions{});
  const fp::StpStepResult ok = planner.step(g.problem, 50.0);
  ASSERT_EQ(ok.source, fp::PlanSource::Solve) << ok.message;
  ASSERT_TRUE(planner.last_feasible());

  fp::StpPlanner p2(fp::SolverOptions{});
  ASSERT_EQ(p2.step(g.problem, 50.0).source, fp::PlanSource::Solve);
  fp::StpProblem unsolvable = g.problem;
  // An injected failure: the ice margin moves below z_hi, nothing is feasible.
  unsolvable.constraints.ice_draft = 40.0;
  const fp::StpStepResult r1 = p2.step(unsolvable, 50.4);
  EXPECT_EQ(r1.source, fp::PlanSource::Previous) << r1.message;
  EXPECT_NE(r1.solution.status, fp::SolveStatus::Solved);
  EXPECT_EQ(r1.plan.t0, 50.4);
  const auto& last = *p2.last_feasible();
  EXPECT_EQ((r1.plan.inputs.leftCols(8) - last.inputs.rightCols(8)).norm(), 0.0);
  EXPECT_EQ((r1.plan.initial_state - last.states.col(1)).norm(), 0.0);
  // Past its horizon (10 x 0.2 s) the last solution has run out: the fallback from the current state.
  const fp::StpProblem& later = unsolvable;
  const fp::StpStepResult r2 = p2.step(later, 52.5);
  EXPECT_EQ(r2.source, fp::PlanSource::Fallback);
  EXPECT_EQ(r2.plan.steps(), 10);
  EXPECT_EQ((r2.plan.initial_state - later.state).norm(), 0.0);
  EXPECT_TRUE(r2.plan.inputs.allFinite());
}
