// The planners' YAML blocks: defaults, values, and errors naming the key.
#include <gtest/gtest.h>

#include "floe/planning/config.hpp"

namespace fp = floe::planning;
using floe::core::ConfigDocument;
using floe::core::ConfigError;

// The one-line error load_ltp_config gives for this YAML ("no error" when none).
static std::string ltp_error_of(const std::string& yaml) {
  try {
    fp::LtpConfig c;
    fp::load_ltp_config(ConfigDocument::from_string(yaml, "c.yaml").section("ltp"), c);
  } catch (const ConfigError& e) {
    return std::string(e.what());
  }
  return std::string("no error");
}

TEST(PlanningConfig, DefaultsAndValues) {
  fp::SolverOptions o;
  fp::load_solver_options(ConfigDocument::from_string("{}", "c.yaml").reader(), o);
  EXPECT_EQ(o.max_iter, 500);
  EXPECT_EQ(o.linear_solver, "frontal");
  EXPECT_EQ(o.gp_threads, 1);
  const auto doc = ConfigDocument::from_string(
      "solver: {tol: 1e-7, max_iter: 40, hessian: lbfgs, mu_strategy: adaptive, linear_solver: mumps,"
      " max_cpu_time_s: 0.5, gp_threads: 2, ipopt: {bound_push: 0.001}}\n"
      "ltp: {guesses: 4, warm_start: false, fallback: {depth_margin_m: 3}}\n"
      "stp: {feasibility_tol: 1e-5}\n",
      "c.yaml");
  fp::load_solver_options(doc.section("solver"), o);
  EXPECT_EQ(o.tol, 1e-7);
  EXPECT_EQ(o.max_iter, 40);
  EXPECT_EQ(o.hessian, fp::HessianMode::LimitedMemory);
  EXPECT_EQ(o.mu_strategy, "adaptive");
  EXPECT_EQ(o.linear_solver, "mumps");
  EXPECT_EQ(o.max_cpu_time, 0.5);
  EXPECT_EQ(o.gp_threads, 2);
  ASSERT_EQ(o.ipopt.size(), 1u);
  EXPECT_EQ(o.ipopt[0].first, "bound_push");
  fp::LtpPlannerSettings l;
  fp::load_ltp_planner_settings(doc.section("ltp"), l);
  EXPECT_EQ(l.guesses, 4);
  EXPECT_EQ(l.warm_start, floe::planning::WarmStart::Off);
  EXPECT_EQ(l.fallback.depth_margin, 3.0);
  EXPECT_EQ(l.fallback.clearance_margin, 5.0);
  fp::StpPlannerSettings s;
  fp::load_stp_planner_settings(doc.section("stp"), s);
  EXPECT_EQ(s.feasibility_tol, 1e-5);
}

TEST(PlanningConfig, ErrorsNameTheKey) {
  const auto expect_error = [](const std::string& yaml, const std::string& text) {
    fp::SolverOptions o;
    fp::LtpPlannerSettings l;
    try {
      const auto doc = ConfigDocument::from_string(yaml, "c.yaml");
      if (doc.root()["solver"]) fp::load_solver_options(doc.section("solver"), o);
      if (doc.root()["ltp"]) fp::load_ltp_planner_settings(doc.section("ltp"), l);
      ADD_FAILURE() << "no error for " << yaml;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  expect_error("solver: {tol: -1}", "c.yaml: solver.tol: expected a number > 0");
  expect_error("solver: {hessian: newton}", "solver.hessian: expected one of exact, lbfgs");
  expect_error("solver: {linear_solver: ma57}", "solver.linear_solver");
  expect_error("solver: {colour: 1}", "solver.colour");
  expect_error("solver: {gp_threads: 0}", "solver.gp_threads");
  expect_error("solver: {ipopt: [1, 2]}", "solver.ipopt");
  expect_error("ltp: {guesses: 0}", "ltp.guesses");
  expect_error("ltp: {fallback: {lookahead_time_s: -2}}", "ltp.fallback.lookahead_time_s");
}

TEST(PlanningConfig, ProcessBlocksAreReadByOneLoaderEach) {
  fp::LtpConfig ltp;
  fp::load_ltp_config(ConfigDocument::from_string("ltp: {}", "c.yaml").section("ltp"), ltp);
  EXPECT_EQ(ltp.rate, 0.5);
  EXPECT_EQ(ltp.horizon().steps, 20);
  EXPECT_EQ(ltp.horizon().dt, 2.0);
  EXPECT_EQ(ltp.weights.mean_gain, 5.0);
  EXPECT_EQ(ltp.weights.mean_exponent, 0.7);
  EXPECT_EQ(ltp.nice, 0) << "floe-ltp keeps the niceness it was started with";
  const auto doc = ConfigDocument::from_string(
      "ltp: {rate: 1, steps: 12, weights: {variance: 10, mean_gain: 0.15, input: [1, 2, 3]}, latency: 0.5,"
      " nice: 10, guesses: 3, faults: {drop_gp_messages: [3, 4]}, solver: {max_iter: 50}}\n"
      "stp: {rate: 10, steps: 8, tracking: [1, 2, 3], max_lead: 3, certify_reference: false, solver: {tol: 1e-7}}\n",
      "c.yaml");
  fp::load_ltp_config(doc.section("ltp"), ltp);
  EXPECT_EQ(ltp.horizon().dt, 1.0);
  EXPECT_EQ(ltp.steps, 12);
  EXPECT_EQ(ltp.weights.variance, 10.0);
  EXPECT_EQ(ltp.weights.mean_gain, 0.15);
  EXPECT_EQ(ltp.weights.input, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(ltp.latency, 0.5);
  EXPECT_EQ(ltp.nice, 10);
  EXPECT_EQ(ltp.planner.guesses, 3);
  EXPECT_EQ(ltp.drop_gp_messages, (std::vector<std::int64_t>{3, 4}));
  EXPECT_EQ(ltp.solver.max_iter, 50);
  fp::StpConfig stp;
  EXPECT_TRUE(stp.planner.ice_recovery) << "the process default";
  fp::load_stp_config(doc.section("stp"), stp);
  const fp::StpTrackerSettings t = stp.tracker(fp::LtpConfig{});
  EXPECT_EQ(t.dt, 0.1);
  EXPECT_EQ(t.steps, 8);
  EXPECT_EQ(t.tracking, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(t.max_lead, 3.0);
  EXPECT_FALSE(stp.planner.certify_reference);
  EXPECT_EQ(stp.solver.tol, 1e-7);
  EXPECT_NE(ltp_error_of("ltp: {weights: {mean_gain: -1}}").find("ltp.weights.mean_gain"), std::string::npos);
  EXPECT_NE(ltp_error_of("ltp: {rate: 0}").find("ltp.rate"), std::string::npos);
  EXPECT_NE(ltp_error_of("ltp: {nice: 20}").find("ltp.nice"), std::string::npos) << "niceness is 0..19";
  EXPECT_NE(ltp_error_of("ltp: {colour: 1}").find("ltp.colour"), std::string::npos);
}

// stp.ltp_max_age 0: the default input age of the LTP's rate (three
// periods); a configured value is taken as it is.
TEST(PlanningConfig, LtpPlanAgeLimitIsDerivedFromTheLtpRate) {
  fp::StpConfig stp;
  fp::LtpConfig ltp;
  EXPECT_DOUBLE_EQ(stp.tracker(ltp).ltp_max_age, 6.0);
  ltp.rate = 1.0;
  EXPECT_DOUBLE_EQ(stp.tracker(ltp).ltp_max_age, 3.0);
  stp.ltp_max_age = 7.0;
  EXPECT_DOUBLE_EQ(stp.tracker(ltp).ltp_max_age, 7.0);
}

TEST(PlanningConfig, LtpObjectiveIsPaperUnlessBloomIsChosen) {
  fp::LtpConfig paper;
  fp::load_ltp_config(ConfigDocument::from_string("ltp: {}", "c.yaml").section("ltp"), paper);
  EXPECT_EQ(paper.weights.objective, fp::LtpObjective::Paper);
  EXPECT_EQ(paper.weights.at(100).level_set, 0.0);
  fp::LtpConfig bloom;
  fp::load_ltp_config(
      ConfigDocument::from_string("ltp: {objective: bloom, level: 1.2, weights: {level_set: 30}}", "c.yaml").section("ltp"),
      bloom);
  const fp::LtpWeights w = bloom.weights.at(100);
  EXPECT_EQ(w.objective, fp::LtpObjective::Bloom);
  EXPECT_EQ(w.level_set, 30.0);
  EXPECT_EQ(w.level, 1.2);
  EXPECT_NE(ltp_error_of("ltp: {objective: straddle}").find("ltp.objective"), std::string::npos);
  EXPECT_NE(ltp_error_of("ltp: {objective: bloom, weights: {level_set: -1}}").find("ltp.weights.level_set"), std::string::npos);
  // A level-set weight with the paper's objective would be silently ignored: refused.
  EXPECT_NE(ltp_error_of("ltp: {weights: {level_set: 30}}").find("ltp.weights.level_set"), std::string::npos);
}

TEST(PlanningConfig, InputRateWeights) {
  fp::LtpConfig ltp;
  fp::StpConfig stp;
  fp::load_ltp_config(ConfigDocument::from_string("{}", "c.yaml").reader(), ltp);
  fp::load_stp_config(ConfigDocument::from_string("{}", "c.yaml").reader(), stp);
  EXPECT_EQ(ltp.weights.at(10).input_rate, Eigen::Vector3d::Zero());  // off: the paper's objectives
  EXPECT_EQ(stp.tracker(fp::LtpConfig{}).input_rate, Eigen::Vector3d::Zero());
  fp::load_ltp_config(ConfigDocument::from_string("weights: {input_rate: [0, 100, 50]}", "c.yaml").reader(), ltp);
  fp::load_stp_config(ConfigDocument::from_string("input_rate: [1, 5, 5]", "c.yaml").reader(), stp);
  EXPECT_EQ(ltp.weights.at(10).input_rate, Eigen::Vector3d(0, 100, 50));
  EXPECT_EQ(stp.tracker(fp::LtpConfig{}).input_rate, Eigen::Vector3d(1, 5, 5));
  const auto expect_error = [](const std::string& yaml, bool is_ltp, const std::string& text) {
    try {
      const auto doc = ConfigDocument::from_string(yaml, "c.yaml");
      fp::LtpConfig l;
      fp::StpConfig s;
      if (is_ltp) fp::load_ltp_config(doc.section("ltp"), l);
      else fp::load_stp_config(doc.section("stp"), s);
      ADD_FAILURE() << "no error for " << yaml;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  expect_error("ltp: {weights: {input_rate: [0, -1, 0]}}", true, "ltp.weights.input_rate: expected three numbers >= 0");
  expect_error("stp: {input_rate: [0, 5]}", false, "stp.input_rate");
}
