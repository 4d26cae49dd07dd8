// Fallback semantics of the planners and the safe fallback sequence.
#include <gtest/gtest.h>

#include <algorithm>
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

TEST(Fallback, LeavesARidgeMarginItFindsItselfIn) {
  // floe-stp's view of the paper's ridges (12 m margin), the planner state
  // already in ridge 2's margin near its east end (as in the seed-8 mission,
  // t = 281 s), headed along or into the ridge.
  fp::Constraints c = paper_constraints();
  for (auto& r : c.ridges) r.semi_axes += Eigen::Vector3d::Constant(12.0);
  const double dt = 0.2;
  for (const double psi : {floe::core::kPi, 0.75 * floe::core::kPi, -0.75 * floe::core::kPi, 0.5 * floe::core::kPi}) {
    const fp::State s(215, 203, 10.7, 0.0, psi);
    ASSERT_LT(c.ridges[1].level(s.head<3>()), 0.75);
    const fp::StateMatrix st = fp::rollout(s, fp::safe_fallback_inputs(s, c, 150, dt), dt);  // 30 s
    int out = -1;
    double deepest = 1.0;
    for (int k = 0; k < st.cols() && out < 0; ++k) {
      const double level = c.ridges[1].level(st.col(k).head<3>());
      deepest = std::min(deepest, level);
      if (level >= 1.0) out = k;
    }
    EXPECT_GE(out, 0) << "still in the margin after 30 s, heading " << psi;
    EXPECT_LT((out + 1) * dt, 20.0) << "heading " << psi;
    // A turn of up to 135 deg at 8.6 deg/s first: the true ridge (level 1 of
    // the 75 x 7.5 x 15 m ellipsoid) is never reached.
    EXPECT_GT(deepest, 0.35) << "heading " << psi;
    for (int k = 0; k < st.cols(); ++k)
      EXPECT_GT(paper_constraints().ridges[1].level(st.col(k).head<3>()), 1.0) << "true ridge hit, heading " << psi;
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

// ---- Lead rule -----------------------------------------------------------------

namespace {

// The second paper ridge with the planners' 8 m margin on every semi-axis, as
// floe-stp sees it. At depth 8 m its boundary on the line x = 150 is at
// y = 200 - 15.5 sqrt(1 - (8/23)^2) = 185.47 m.
fp::Constraints ridge_margin_constraints() {
  fp::Constraints c;
  c.ice_draft = 1.0;
  c.min_clearance = 5.0;
  c.ridges = {fp::Ridge{{150, 200, 0}, {83, 15.5, 23}}};
  return c;
}

fp::InputMatrix straight(int steps) {
  fp::InputMatrix u(3, steps);
  u.row(0).setConstant(2.0);
  u.row(1).setZero();
  u.row(2).setZero();
  return u;
}

}  // namespace

TEST(LeadRule, WithinMaxLeadNothingMoves) {
  const fp::State s(150, 180, 8, 0.05, 0.3);
  const fp::LeadRuleResult r =
      fp::apply_lead_rule(s, Eigen::Vector3d(150, 183, 8), 4.0, ridge_margin_constraints(), straight(9), 0.2);
  EXPECT_FALSE(r.pulled);
  EXPECT_FALSE(r.held_off);
  EXPECT_EQ((r.state - s).norm(), 0.0);
  EXPECT_DOUBLE_EQ(r.lead, 3.0);
}

TEST(LeadRule, InOpenWaterPullsOntoTheSphereKeepingPitchAndHeading) {
  const fp::State s(50, 40, 12, 0.1, -1.2);
  const Eigen::Vector3d vehicle(44, 32, 12);  // 10 m behind
  const fp::LeadRuleResult r = fp::apply_lead_rule(s, vehicle, 4.0, ridge_margin_constraints(), straight(9), 0.2);
  EXPECT_TRUE(r.pulled);
  EXPECT_FALSE(r.held_off);
  EXPECT_NEAR(r.lead, 4.0, 1e-12);
  EXPECT_NEAR((r.state.head<3>() - vehicle).norm(), 4.0, 1e-12);
  EXPECT_NEAR((r.state.head<3>() - (vehicle + 0.4 * (s.head<3>() - vehicle))).norm(), 0.0, 1e-12);
  EXPECT_EQ(r.state[3], s[3]);
  EXPECT_EQ(r.state[4], s[4]);
}

TEST(LeadRule, AVehicleOutsideTheBoundsDoesNotDragTheStateOut) {
  // The vehicle ran wide 6 m past the y bound; the planner state, on the
  // bound and 10 m ahead, is pulled toward it but stays inside the bounds.
  fp::Constraints c = ridge_margin_constraints();
  c.bounds.y = {4.4, 295.6};
  const fp::State s(60, 295.6, 12, 0.0, 0.0);
  const Eigen::Vector3d vehicle(50, 301.6, 12);
  const fp::LeadRuleResult r = fp::apply_lead_rule(s, vehicle, 4.0, c, straight(9), 0.2);
  EXPECT_TRUE(r.pulled);
  EXPECT_LE(r.state[1], 295.6);
  EXPECT_NEAR(r.state[0], 50 + 4.0 * 10 / std::hypot(10.0, 6.0), 1e-9);
  EXPECT_NEAR(r.lead, (r.state.head<3>() - vehicle).norm(), 1e-12);
  EXPECT_GT(r.lead, 4.0);
}

TEST(LeadRule, StopsAtTheRidgeMarginTheLaggingVehicleIsIn) {
  const fp::Constraints c = ridge_margin_constraints();
  const fp::State s(150, 184, 8, 0.0, 0.0);  // heading north along the ridge, 1.47 m outside its margin
  const Eigen::Vector3d vehicle(150, 190, 8);  // 6 m away, inside the margin (the true ridge is 2.7 m farther)
  ASSERT_LT(c.ridges[0].level(vehicle), 1.0);
  const fp::InputMatrix continuation = straight(9);
  const fp::LeadRuleResult r = fp::apply_lead_rule(s, vehicle, 4.0, c, continuation, 0.2);
  EXPECT_TRUE(r.pulled);
  EXPECT_TRUE(r.held_off);
  // The plain rule's sphere point (y = 186) lies inside the margin; the held
  // state is on the margin's boundary (to 1 mm), on the segment toward eta_check.
  EXPECT_GT(r.lead, 4.0);
  EXPECT_NEAR(r.state[1], 200 - 15.5 * std::sqrt(1 - std::pow(8.0 / 23, 2)), 2e-3);
  EXPECT_EQ(r.state[0], 150.0);
  EXPECT_EQ(r.state[2], 8.0);
  EXPECT_LE(c.max_violation(continuation, fp::rollout(r.state, continuation, 0.2)), 1e-6);
  EXPECT_NEAR(r.lead, (r.state.head<3>() - vehicle).norm(), 1e-12);

  // What it is for: the STP from the held state solves; from the sphere point it cannot.
  fp::StpProblem problem;
  problem.constraints = c;
  problem.reference.inputs = straight(1);
  problem.reference.dt = 2.0;
  fp::StpPlanner held(fp::SolverOptions{});
  problem.state = r.state;
  const fp::StpStepResult from_held = held.step(problem, 10.0);
  EXPECT_EQ(from_held.source, fp::PlanSource::Solve) << from_held.message;
  fp::StpPlanner plain(fp::SolverOptions{});
  problem.state = s;
  problem.state[1] = 186.0;
  const fp::StpStepResult from_sphere = plain.step(problem, 10.0);
  EXPECT_NE(from_sphere.source, fp::PlanSource::Solve);
  EXPECT_NE(from_sphere.message.find("worst constraint: ridge 1"), std::string::npos) << from_sphere.message;
}

TEST(LeadRule, AnInadmissibleStateGetsThePlainRule) {
  fp::Constraints c = ridge_margin_constraints();
  c.ice_draft = 4.0;  // the ice margin (9 m) moved below the planner state at 8 m
  const fp::State s(150, 170, 8, 0.0, 0.0);
  const Eigen::Vector3d vehicle(150, 180, 8);
  const fp::LeadRuleResult r = fp::apply_lead_rule(s, vehicle, 4.0, c, straight(9), 0.2);
  EXPECT_TRUE(r.pulled);
  EXPECT_FALSE(r.held_off);
  EXPECT_NEAR(r.lead, 4.0, 1e-12);
  EXPECT_NEAR(r.state[1], 176.0, 1e-12);
}

TEST(LeadRule, WithoutAContinuationTheStateItselfIsChecked) {
  const fp::Constraints c = ridge_margin_constraints();
  const fp::State s(150, 184, 8, 0.0, 0.0);
  const fp::LeadRuleResult r = fp::apply_lead_rule(s, Eigen::Vector3d(150, 190, 8), 4.0, c, fp::InputMatrix(3, 0), 0.2);
  EXPECT_TRUE(r.held_off);
  EXPECT_LE(c.max_state_violation(r.state), 1e-6);
  EXPECT_NEAR(r.state[1], 200 - 15.5 * std::sqrt(1 - std::pow(8.0 / 23, 2)), 2e-3);
}

TEST(Constraints, WorstViolationNamesTheConstraintAndWhere) {
  fp::Constraints c = ridge_margin_constraints();
  fp::InputMatrix u = straight(3);
  fp::StateMatrix x(5, 3);
  x.col(0) << 150, 150, 12, 0, 0;
  x.col(1) << 150, 186, 8, 0, 0;   // inside the ridge margin
  x.col(2) << 150, 150, 5.5, 0, 0;  // 0.5 m too shallow (ice margin at 6 m)
  fp::Constraints::Violation w = c.worst_violation(u, x);
  EXPECT_STREQ(w.what, "ice clearance");
  EXPECT_EQ(w.step, 3);
  EXPECT_NEAR(w.amount, 0.5, 1e-12);
  EXPECT_EQ(w.describe(), "ice clearance by 0.5 at eta_3");
  EXPECT_DOUBLE_EQ(w.amount, c.max_violation(u, x));
  x(2, 2) = 12;
  w = c.worst_violation(u, x);
  EXPECT_STREQ(w.what, "ridge");
  EXPECT_EQ(w.ridge, 0);
  EXPECT_EQ(w.step, 2);
  EXPECT_EQ(w.describe().rfind("ridge 1 by ", 0), 0u);
  u(2, 1) = 1.0;  // yaw rate far beyond 8.6 deg/s
  w = c.worst_violation(u, x);
  EXPECT_TRUE(w.input);
  EXPECT_EQ(w.describe().rfind("r by ", 0), 0u);
  EXPECT_NE(w.describe().find("at nu_1"), std::string::npos);
  x(2, 2) = NAN;
  EXPECT_STREQ(c.worst_violation(u, x).what, "not finite");
  fp::StateMatrix open_water(5, 1);
  open_water << 10, 10, 10, 0, 0;
  EXPECT_EQ(fp::Constraints{}.worst_violation(straight(1), open_water).describe(), "none");
}

// ---- Ice recovery --------------------------------------------------------------

namespace {

// Open water under a 3 m ice draft: the margin (t_ice + 6 m) is at 9 m.
fp::Constraints ice_constraints() {
  fp::Constraints c;
  c.ice_draft = 3.0;
  c.min_clearance = 6.0;
  return c;
}

fp::StpProblem ice_problem(double z0) {
  fp::StpProblem p;
  p.constraints = ice_constraints();
  p.state = fp::State(150, 150, z0, 0.0, 0.3);
  p.reference.inputs = straight(1);  // level, straight ahead: the dive is all the constraint's doing
  p.reference.dt = 2.0;
  return p;
}

}  // namespace

TEST(IceRecovery, NothingIsRelaxedWhenTheMarginIsReachable) {
  const fp::Constraints c = ice_constraints();
  EXPECT_TRUE(fp::ice_recovery_bounds(fp::State(150, 150, 9.0, 0.0, 0.0), c, fp::Horizon{10, 0.2}).empty());
  EXPECT_TRUE(fp::ice_recovery_bounds(fp::State(150, 150, 12.0, 0.2, 0.0), c, fp::Horizon{10, 0.2}).empty());
  // Nose up at the margin: even the steepest dive first rises above it.
  EXPECT_FALSE(fp::ice_recovery_bounds(fp::State(150, 150, 9.0, 0.2, 0.0), c, fp::Horizon{10, 0.2}).empty());
}

TEST(IceRecovery, BoundsAreTheSteepestDiveLessAQuarterOfItsDescent) {
  const fp::Constraints c = ice_constraints();
  const fp::State start(150, 150, 8.0, 0.05, 0.3);  // 1 m above the margin, slightly nose up
  const fp::Horizon h{10, 0.2};
  const std::vector<double> bounds = fp::ice_recovery_bounds(start, c, h);
  ASSERT_EQ(bounds.size(), 10u);
  fp::State dive = start;
  for (int k = 1; k <= h.steps; ++k) {
    const double q = std::clamp((c.bounds.theta.lo - dive[3]) / h.dt, c.bounds.q.lo, c.bounds.q.hi);
    dive = fp::rk4_step(dive, fp::Input(c.bounds.u.hi, q, 0.0), h.dt);
    const double b = bounds[static_cast<std::size_t>(k - 1)];
    EXPECT_DOUBLE_EQ(b, std::min(c.z_min(), dive[2] - 0.25 * std::max(0.0, dive[2] - start[2]) - 1e-3)) << k;
    EXPECT_LE(b, dive[2]) << "the steepest dive itself must be admissible";
    EXPECT_LT(b, c.z_min());
  }
  EXPECT_GT(bounds.back(), start[2] + 0.1) << "the bound must demand a real descent";
}

TEST(StpPlanner, IceRecoverySolvesWhereThePlainStpCannot) {
  const fp::StpProblem problem = ice_problem(8.7);  // 0.3 m above the margin, level
  fp::StpPlanner plain(fp::SolverOptions{});
  const fp::StpStepResult r0 = plain.step(problem, 5.0);
  EXPECT_NE(r0.source, fp::PlanSource::Solve);
  EXPECT_NE(r0.message.find("worst constraint: ice clearance"), std::string::npos) << r0.message;
  EXPECT_EQ(r0.ice_recovery_m, 0.0);

  fp::StpPlannerSettings settings;
  settings.ice_recovery = true;
  fp::StpPlanner recovering(fp::SolverOptions{}, settings);
  const fp::StpStepResult r = recovering.step(problem, 5.0);
  ASSERT_EQ(r.source, fp::PlanSource::Solve) << r.message;
  EXPECT_GT(r.ice_recovery_m, 0.0);
  EXPECT_NE(r.message.find("ice recovery"), std::string::npos) << r.message;
  const std::vector<double> bounds = fp::ice_recovery_bounds(problem.state, problem.constraints, problem.horizon);
  for (int k = 0; k < r.plan.steps(); ++k) {
    EXPECT_GE(r.plan.states(2, k), bounds[static_cast<std::size_t>(k)] - 1e-6) << k;
    EXPECT_GE(r.plan.states(2, k), problem.state[2] - 1e-3 - 1e-6) << "never above the start";
  }
  EXPECT_GT(r.plan.states(2, r.plan.steps() - 1), problem.state[2] + 0.1) << "it dives";

  // Below the margin recovery changes nothing, bit for bit.
  const fp::StpProblem below = ice_problem(10.0);
  fp::StpPlanner a(fp::SolverOptions{}), b(fp::SolverOptions{}, settings);
  const fp::StpStepResult ra = a.step(below, 5.0), rb = b.step(below, 5.0);
  ASSERT_EQ(ra.source, fp::PlanSource::Solve);
  EXPECT_EQ(rb.ice_recovery_m, 0.0);
  EXPECT_EQ((ra.plan.inputs - rb.plan.inputs).norm(), 0.0);
  EXPECT_TRUE(rb.message.empty()) << rb.message;
}

// The input-rate penalty: a reference that steps in q is certified without
// it (the STP's plan is the reference itself) and smoothed with it (a solve;
// the first input lies between the input in force and the reference, and the
// plan approaches the reference along the horizon). An LTP plan starts its
// rate term from the previous plan's input.
TEST(InputRate, TheStpSmoothsAReferenceStepFromTheInputInForce) {
  fp::StpProblem p;
  p.state << 150, 50, 14, 0.0, 0.3;
  p.constraints = paper_constraints();
  p.horizon = fp::Horizon{10, 0.2};
  p.reference.inputs = fp::InputMatrix(3, 1);
  p.reference.inputs.col(0) = fp::Input(2.0, 0.1, 0.0);
  p.reference.dt = 2.0;
  p.previous_input = fp::Input(2.0, -0.1, 0.0);
  fp::StpPlanner plain(fp::SolverOptions{});
  const fp::StpStepResult certified = plain.step(p, 10.0);
  ASSERT_EQ(certified.source, fp::PlanSource::Solve);
  EXPECT_EQ(certified.solution.ipopt_status, "REFERENCE_CERTIFIED");
  EXPECT_EQ(certified.plan.inputs(1, 0), 0.1);

  p.input_rate = Eigen::Vector3d(0.0, 5.0, 5.0);
  fp::StpPlanner smoothing(fp::SolverOptions{});
  const fp::StpStepResult smoothed = smoothing.step(p, 10.0);
  ASSERT_EQ(smoothed.source, fp::PlanSource::Solve) << smoothed.message;
  EXPECT_NE(smoothed.solution.ipopt_status, "REFERENCE_CERTIFIED");
  const auto q = smoothed.plan.inputs.row(1);
  EXPECT_GT(q[0], -0.1);
  EXPECT_LT(q[0], 0.0);  // S/Gamma = 5: most of the step is still ahead
  for (int k = 1; k < 10; ++k) EXPECT_GT(q[k], q[k - 1]) << k;
  EXPECT_LT(q[9], 0.1);
  // A reference that costs no rate is certified again.
  p.previous_input = fp::Input(2.0, 0.1, 0.0);
  fp::StpPlanner steady(fp::SolverOptions{});
  EXPECT_EQ(steady.step(p, 10.0).solution.ipopt_status, "REFERENCE_CERTIFIED");
}

TEST(InputRate, TheLtpStartsFromThePreviousPlansInput) {
  fp::GeneratedLtp g = fp::generate_ltp(40, 33);
  g.problem.weights.input_rate = Eigen::Vector3d(0.0, 1e4, 1e4);
  fp::LtpPlannerSettings settings;
  settings.guesses = 1;
  settings.warm_start = fp::WarmStart::Off;
  fp::LtpPlanner planner(fp::SolverOptions{}, settings);
  // A previous plan that held r = -0.1 rad/s over its first step (t0 = 98,
  // dt = 2); r, unlike q, meets no state bound (theta) that could hold it back.
  fp::Plan previous;
  previous.t0 = 98.0;
  previous.dt = g.problem.horizon.dt;
  previous.initial_state = g.problem.state;
  previous.inputs = fp::InputMatrix::Zero(3, g.problem.horizon.steps);
  previous.inputs.row(0).setConstant(2.0);
  previous.inputs.row(2).setConstant(-0.1);
  previous.states = fp::rollout(previous.initial_state, previous.inputs, previous.dt);
  const fp::LtpPlanResult r = planner.plan(g.problem, 100.0, previous);
  ASSERT_EQ(r.source, fp::PlanSource::Solve) << r.message;
  // With so heavy a rate weight the plan stays near the input in force.
  EXPECT_LT(std::abs(r.plan.inputs(2, 0) + 0.1), 0.05);  // 0.028 measured
  // Without the rate weight the same call is free to turn otherwise.
  g.problem.weights.input_rate.setZero();
  fp::LtpPlanner free(fp::SolverOptions{}, settings);
  const fp::LtpPlanResult f = free.plan(g.problem, 100.0, previous);
  ASSERT_EQ(f.source, fp::PlanSource::Solve) << f.message;
  EXPECT_GT(std::abs(f.plan.inputs(2, 0) + 0.1), 0.1);  // 0.195: it turns the other way
}
