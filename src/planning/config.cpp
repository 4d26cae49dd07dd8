#include "floe/planning/config.hpp"

#include "floe/core/input_age.hpp"
#include "floe/core/limits.hpp"

#include <array>

namespace floe::planning {

using floe::core::ConfigReader;

namespace {

// diag S of the input-rate penalty: three numbers >= 0.
floe::core::Check<std::array<double, 3>> rate_weights() {
  return {"three numbers >= 0 [u, q, r]", [](const std::array<double, 3>& w) {
            return w[0] >= 0.0 && w[1] >= 0.0 && w[2] >= 0.0;
          }};
}

Eigen::Vector3d load_rate_weights(ConfigReader& r, const Eigen::Vector3d& current) {
  std::array<double, 3> w{current[0], current[1], current[2]};
  r.optional("input_rate", w, rate_weights());
  return Eigen::Vector3d(w[0], w[1], w[2]);
}

}  // namespace

void load_solver_options(ConfigReader r, SolverOptions& o) {
  r.optional("tol", o.tol, floe::core::positive());
  r.optional("max_iter", o.max_iter, floe::core::int_at_least(0));
  r.optional("constr_viol_tol", o.constr_viol_tol, floe::core::positive());
  r.optional("bound_relax_factor", o.bound_relax_factor, floe::core::nonnegative());
  r.optional("max_cpu_time_s", o.max_cpu_time, floe::core::nonnegative());
  r.optional("max_wall_time_s", o.max_wall_time, floe::core::nonnegative());
  r.optional_enum("hessian", o.hessian,
                  std::vector<std::pair<std::string, HessianMode>>{{"exact", HessianMode::Exact}, {"lbfgs", HessianMode::LimitedMemory}});
  r.optional("mu_strategy", o.mu_strategy, floe::core::one_of({"monotone", "adaptive"}));
  r.optional("linear_solver", o.linear_solver, floe::core::one_of({"frontal", "mumps"}));
  r.optional("print_level", o.print_level, floe::core::int_in_range(0, 12));
  r.optional("gp_threads", o.gp_threads, floe::core::int_in_range(1, 64));
  r.optional("warm_mu_init", o.warm.mu_init, floe::core::positive());
  r.optional("warm_bound_push", o.warm.bound_push, floe::core::positive());
  r.optional("warm_mult_bound_push", o.warm.mult_bound_push, floe::core::positive());
  if (r.has("ipopt")) {
    const YAML::Node extra = r.raw("ipopt");
    if (!extra.IsMap()) r.fail("ipopt", "a map of Ipopt options {key: value}", floe::core::describe_node(extra));
    o.ipopt.clear();
    for (const auto& kv : extra) {
      if (!kv.second.IsScalar())
        r.fail("ipopt", "a map of Ipopt options {key: value}", "a non-scalar value for " + kv.first.as<std::string>());
      o.ipopt.push_back({kv.first.as<std::string>(), kv.second.Scalar()});
    }
  } else {
    r.raw("ipopt");
  }
  r.finish();
}

namespace {

// warm_start: off | primal | primal_dual; false and true mean off and primal.
void load_warm_start(ConfigReader& r, WarmStart& mode) {
  r.optional_enum("warm_start", mode,
                  std::vector<std::pair<std::string, WarmStart>>{{"off", WarmStart::Off},
                                                                 {"primal", WarmStart::Primal},
                                                                 {"primal_dual", WarmStart::PrimalDual},
                                                                 {"false", WarmStart::Off},
                                                                 {"true", WarmStart::Primal}});
}

}  // namespace

void load_fallback_settings(ConfigReader r, FallbackSettings& s) {
  r.optional("depth_margin_m", s.depth_margin, floe::core::nonnegative());
  r.optional("clearance_margin_m", s.clearance_margin, floe::core::nonnegative());
  r.optional("lookahead_time_s", s.lookahead_time, floe::core::nonnegative());
  r.finish();
}

void load_ltp_planner_settings(ConfigReader r, LtpPlannerSettings& s) {
  r.optional("guesses", s.guesses, floe::core::int_at_least(1));
  load_warm_start(r, s.warm_start);
  r.optional("alternatives_per_call", s.alternatives_per_call, floe::core::int_at_least(0));
  r.optional("alternatives_every", s.alternatives_every, floe::core::int_at_least(1));
  r.optional("background_alternatives", s.background_alternatives);
  r.optional("threads", s.threads, floe::core::int_in_range(1, 64));
  r.optional("feasibility_tol", s.feasibility_tol, floe::core::nonnegative());
  load_fallback_settings(r.optional_section("fallback"), s.fallback);
  r.finish();
}

void load_stp_planner_settings(ConfigReader r, StpPlannerSettings& s) {
  r.optional("feasibility_tol", s.feasibility_tol, floe::core::nonnegative());
  r.optional("certify_reference", s.certify_reference);
  r.optional("ice_recovery", s.ice_recovery);
  load_warm_start(r, s.warm_start);
  load_fallback_settings(r.optional_section("fallback"), s.fallback);
  r.finish();
}

void load_ltp_config(ConfigReader r, LtpConfig& c) {
  r.optional("rate", c.rate, floe::core::positive());
  r.optional_enum("objective", c.weights.objective,
                  std::vector<std::pair<std::string, LtpObjective>>{{"paper", LtpObjective::Paper}, {"bloom", LtpObjective::Bloom}});
  r.optional("level", c.weights.level, floe::core::in_range(-1e4, 1e4));
  r.optional("steps", c.steps, floe::core::int_in_range(1, floe::core::limits::kMaxHorizonSteps));
  auto w = r.optional_section("weights");
  w.optional("variance", c.weights.variance, floe::core::nonnegative());
  w.optional("level_set", c.weights.level_set, floe::core::nonnegative());
  if (c.weights.level_set != 0.0 && c.weights.objective != LtpObjective::Bloom)
    w.fail("level_set", "0 or absent unless ltp.objective is bloom", std::to_string(c.weights.level_set));
  w.optional("mean_gain", c.weights.mean_gain, floe::core::nonnegative());
  w.optional("mean_exponent", c.weights.mean_exponent, floe::core::in_range(0.0, 5.0));
  std::array<double, 3> input{c.weights.input[0], c.weights.input[1], c.weights.input[2]};
  w.optional("input", input);
  c.weights.input = Eigen::Vector3d(input[0], input[1], input[2]);
  c.weights.input_rate = load_rate_weights(w, c.weights.input_rate);
  w.finish();
  r.optional("latency", c.latency, floe::core::in_range(0.0, 100.0));
  r.optional("nice", c.nice, floe::core::int_in_range(0, 19));
  auto faults = r.optional_section("faults");
  std::vector<double> drop;
  faults.optional("drop_gp_messages", drop);
  for (const double d : drop) c.drop_gp_messages.push_back(static_cast<std::int64_t>(d));
  faults.finish();
  load_solver_options(r.optional_section("solver"), c.solver);
  load_ltp_planner_settings(r, c.planner);  // finishes the block
}

StpTrackerSettings StpConfig::tracker(const LtpConfig& ltp) const {
  StpTrackerSettings t;
  t.steps = steps;
  t.dt = 1.0 / rate;
  t.tracking = Eigen::Vector3d(tracking[0], tracking[1], tracking[2]);
  t.max_lead = max_lead;
  t.input_rate = Eigen::Vector3d(input_rate[0], input_rate[1], input_rate[2]);
  t.ltp_max_age = ltp_max_age > 0.0 ? ltp_max_age : floe::core::default_max_age(ltp.rate);
  return t;
}

void load_stp_config(ConfigReader r, StpConfig& c) {
  r.optional("rate", c.rate, floe::core::positive());
  r.optional("steps", c.steps, floe::core::int_in_range(1, floe::core::limits::kMaxHorizonSteps));
  r.optional("tracking", c.tracking);
  r.optional("input_rate", c.input_rate, rate_weights());
  r.optional("max_lead", c.max_lead, floe::core::in_range(0.5, 1000.0));
  r.optional("ltp_max_age", c.ltp_max_age, floe::core::in_range(0.0, 1e6));
  load_solver_options(r.optional_section("solver"), c.solver);
  load_stp_planner_settings(r, c.planner);  // finishes the block
}

}  // namespace floe::planning
