// The planner processes' logic without a bus: StpTracker (floe-stp) and
// LtpSession (floe-ltp).
#include <gtest/gtest.h>

#include <cmath>

#include "floe/gp/config.hpp"
#include "floe/planning/ltp_session.hpp"
#include "floe/planning/stp_tracker.hpp"

namespace fp = floe::planning;

namespace {

fp::Constraints open_water() {
  fp::Constraints c;
  c.ice_draft = 2.0;
  c.min_clearance = 5.0;
  return c;
}

fp::Constraints with_paper_ridges() {
  fp::Constraints c = open_water();
  c.ridges = {fp::Ridge{{100, 100, 0}, {87, 19.5, 27}}, fp::Ridge{{150, 200, 0}, {87, 19.5, 27}}};
  return c;
}

fp::State pose(double x, double y, double z, double psi) { return fp::State(x, y, z, 0.0, psi); }

// A plan of `steps` constant inputs from `state` at t0.
fp::Plan constant_plan(double t0, const fp::State& state, const fp::Input& nu, int steps, double dt) {
  fp::Plan p;
  p.t0 = t0;
  p.dt = dt;
  p.initial_state = state;
  p.inputs = fp::InputMatrix(3, steps);
  for (int k = 0; k < steps; ++k) p.inputs.col(k) = nu;
  p.states = fp::rollout(state, p.inputs, dt);
  return p;
}

}  // namespace

TEST(StpTracker, StartsAtTheVehicleAndAdvancesWithTheInputInForce) {
  fp::StpTracker tracker(fp::SolverOptions{}, fp::StpTrackerSettings{});
  const fp::State start = pose(50, 50, 12, 0.3);
  const fp::StpCycle first = tracker.step(0.0, start, open_water());
  EXPECT_EQ(first.state, start);
  EXPECT_EQ(first.result.source, fp::PlanSource::Solve);
  // Before any LTP plan the reference is straight ahead at the lowest speed.
  EXPECT_DOUBLE_EQ(first.input[0], 2.0);
  EXPECT_DOUBLE_EQ(first.input[2], 0.0);
  // The vehicle keeps up exactly: the state is the RK4 step of the input in force.
  const fp::State expected = fp::rk4_step(first.state, first.input, 0.2);
  const fp::StpCycle second = tracker.step(0.2, expected, open_water());
  EXPECT_EQ(second.state, expected);
  EXPECT_FALSE(second.lead.pulled);
}

TEST(StpTracker, TakesLtpPlansWhenTheyComeIntoForce) {
  fp::StpTracker tracker(fp::SolverOptions{}, fp::StpTrackerSettings{});
  const fp::State start = pose(50, 50, 12, 0.0);
  const fp::Input turn(2.0, 0.0, 0.1);  // turn right at 0.1 rad/s
  tracker.add_ltp_plan(constant_plan(0.0, start, turn, 20, 2.0), 1.0);
  fp::StpCycle c = tracker.step(0.0, start, open_water());
  EXPECT_FALSE(tracker.ltp_plan());
  EXPECT_DOUBLE_EQ(c.input[2], 0.0) << "not yet in force";
  fp::State vehicle = c.state;
  for (double t = 0.2; t < 1.0 - 1e-9; t += 0.2) vehicle = tracker.step(t, vehicle, open_water()).state;
  c = tracker.step(1.0, fp::rk4_step(vehicle, c.input, 0.2), open_water());
  ASSERT_TRUE(tracker.ltp_plan());
  EXPECT_NEAR(c.input[2], 0.1, 1e-6) << "a feasible reference is the STP's optimum";
}

TEST(StpTracker, LeadRulePullsTheStateBackToTheVehicle) {
  fp::StpTrackerSettings settings;
  settings.max_lead = 4.0;
  fp::StpTracker tracker(fp::SolverOptions{}, settings);
  const fp::State start = pose(50, 50, 12, 0.0);
  tracker.step(0.0, start, open_water());
  // The vehicle stays put while the planner state runs on: after a few
  // cycles it leads by more than 4 m and is held on the 4 m sphere.
  fp::StpCycle c;
  for (int k = 1; k <= 20; ++k) c = tracker.step(0.2 * k, start, open_water());
  EXPECT_TRUE(c.lead.pulled);
  EXPECT_NEAR((c.state.head<3>() - start.head<3>()).norm(), 4.0, 1e-9);
  EXPECT_GT(tracker.lead_pulls(), 0);
  EXPECT_EQ(tracker.lead_held_off(), 0);
}

TEST(StpTracker, KeepsTheRestOfItsLastSolutionWhenASolveFails) {
  fp::StpTracker tracker(fp::SolverOptions{}, fp::StpTrackerSettings{});
  const fp::State start = pose(50, 50, 12, 0.0);
  const fp::StpCycle ok = tracker.step(0.0, start, open_water());
  ASSERT_EQ(ok.result.source, fp::PlanSource::Solve);
  // A ridge appears on the planner state itself: no plan can leave it in one step.
  fp::Constraints blocked = open_water();
  const fp::State next = fp::rk4_step(ok.state, ok.input, 0.2);
  blocked.ridges = {fp::Ridge{next.head<3>(), {30, 30, 30}}};
  const fp::StpCycle failed = tracker.step(0.2, next, blocked);
  EXPECT_EQ(failed.result.source, fp::PlanSource::Previous);
  EXPECT_EQ(failed.input, ok.result.plan.inputs.col(1)) << "the last solution's next input";
}

TEST(ExploitationWeight, IsThePapersSchedule) {
  EXPECT_DOUBLE_EQ(fp::exploitation_weight(5.0, 0.7, 0), 0.0);
  EXPECT_DOUBLE_EQ(fp::exploitation_weight(5.0, 0.7, 1), 5.0);
  EXPECT_DOUBLE_EQ(fp::exploitation_weight(5.0, 0.7, 100), 5.0 * std::pow(100.0, 0.7));
  const fp::LtpWeights w = fp::LtpWeightSchedule{}.at(10);
  EXPECT_EQ(w.variance, 1000.0);
  EXPECT_DOUBLE_EQ(w.mean, 5.0 * std::pow(10.0, 0.7));
}

TEST(LtpStartState, PrefersThePlannerStateAdvancedToNow) {
  const fp::State vehicle = pose(10, 10, 10, 0.0);
  EXPECT_FALSE(fp::ltp_start_state(1.0, std::nullopt, std::nullopt));
  EXPECT_EQ(*fp::ltp_start_state(1.0, std::nullopt, vehicle), vehicle);
  fp::PlannerStateSample s;
  s.t = 0.5;
  s.state = pose(20, 20, 12, 0.5);
  s.input = fp::Input(2.0, 0.0, 0.05);
  EXPECT_EQ(*fp::ltp_start_state(1.5, s, vehicle), fp::rk4_step(s.state, s.input, 1.0));
  EXPECT_EQ(*fp::ltp_start_state(0.5, s, vehicle), s.state) << "no age, no step";
}

TEST(LtpSession, ReportsTheSolvesObjectiveAndKeepsThePlanInForce) {
  floe::gp::GpConfig gp_config;
  const floe::gp::GaussianProcess gp = floe::gp::make_gp(gp_config);
  fp::LtpPlannerSettings settings;
  settings.guesses = 2;
  fp::LtpSession session(fp::SolverOptions{}, settings, fp::Horizon{10, 2.0}, fp::LtpWeightSchedule{});
  const fp::State start = pose(40, 40, 12, 0.785);
  const fp::Constraints c = with_paper_ridges();
  const fp::LtpCycleResult r = session.plan(0.0, start, gp, c);
  ASSERT_EQ(r.source, fp::PlanSource::Solve);
  EXPECT_GE(r.winner, 0);
  EXPECT_EQ(r.num_starts, 2);
  fp::LtpProblem problem;
  problem.gp = gp;
  problem.state = start;
  problem.constraints = c;
  problem.horizon = fp::Horizon{10, 2.0};
  problem.weights = fp::LtpWeightSchedule{}.at(gp.size());
  EXPECT_EQ(r.objective, fp::ltp_objective(problem, r.plan.inputs, r.plan.states))
      << "the objective read from the solve is the plan's";
  ASSERT_TRUE(session.plan_in_force());
  EXPECT_EQ(session.plan_in_force()->inputs, r.plan.inputs);
}

TEST(LtpSession, FollowsTheLawnmowerWhenAsked) {
  floe::gp::GpConfig gp_config;
  fp::LtpSession session(fp::SolverOptions{}, fp::LtpPlannerSettings{}, fp::Horizon{20, 2.0}, fp::LtpWeightSchedule{},
                         fp::LawnmowerSpec{});
  const fp::LtpCycleResult r = session.plan(0.0, pose(20, 20, 12, 0.785), floe::gp::make_gp(gp_config), open_water());
  EXPECT_EQ(r.source, fp::PlanSource::Solve);
  EXPECT_EQ(r.num_starts, 0);
  EXPECT_EQ(r.objective, 0.0);
  EXPECT_EQ(r.message, "lawnmower waypoint 0");
  EXPECT_EQ(r.plan.steps(), 20);
}
