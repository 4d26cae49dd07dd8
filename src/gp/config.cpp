// Loading the `gp` configuration block (see config.hpp).
#include "floe/gp/config.hpp"

#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace floe::gp {

namespace {

using floe::core::Check;
using floe::core::ConfigReader;

Check<Eigen::Vector3d> positive3() {
  return {"a sequence of 3 finite numbers > 0", [](const Eigen::Vector3d& v) { return (v.array() > 0).all(); }};
}
Check<Eigen::Vector2d> interval() {
  return {"a sequence [lo, hi] of finite numbers with lo <= hi", [](const Eigen::Vector2d& v) { return v[0] <= v[1]; }};
}
Check<Eigen::Vector2d> positive_interval() {
  return {"a sequence [lo, hi] of finite numbers with 0 < lo <= hi",
          [](const Eigen::Vector2d& v) { return v[0] > 0 && v[0] <= v[1]; }};
}

}  // namespace

GpConfig::GpConfig() {
  prior.kind = PriorMean::Kind::Gaussian;  // amplitude 1, center [150, 150, 10], L = [125, 125, 6.3]
  options.budget.max_samples = 2000;
  options.budget.removal = RemovalPolicy::Oldest;
  options.filter.box_min = {0.0, 0.0, 0.0};
  options.filter.box_max = {300.0, 300.0, 30.0};
  options.filter.value_min = -0.1;
  options.filter.value_max = 100.0;
}

void load_gp_config(ConfigReader r, GpConfig& c) {
  r.optional("rate", c.rate, floe::core::in_range(1e-3, 1000.0));
  r.optional("snapshot_period", c.snapshot_period, floe::core::in_range(0.01, 1e6));
  r.optional("map_period", c.map_period, floe::core::in_range(0.0, 1e6));
  r.optional("map_grid", c.map_grid, Check<std::array<double, 3>>{
      "three whole numbers of points in [1, 200]", [](const std::array<double, 3>& a) {
        for (double v : a)
          if (v < 1 || v > 200 || v != static_cast<int>(v)) return false;
        return true;
      }});
  r.optional("fit_apply_delay", c.fit_apply_delay, floe::core::in_range(0.0, 1e6));
  {
    ConfigReader h = r.optional_section("hyperparameters");
    h.optional("signal_std", c.hyper.signal_std, floe::core::positive());
    h.optional("lengthscales", c.hyper.lengthscales, positive3());
    h.optional("noise_std", c.hyper.noise_std, floe::core::nonnegative());
    h.finish();
  }
  if (r.has("prior_mean")) load_prior_mean(r.section("prior_mean"), c.prior);  // replaces the prior whole
  {
    ConfigReader n = r.optional_section("numerics");
    NumericsOptions& o = c.options.numerics;
    n.optional("jitter_ratio", o.jitter_ratio, floe::core::in_range(1e-15, 1.0));
    n.optional("min_pivot_ratio", o.min_pivot_ratio,
               Check<double>{"a number in (0, 1e6]", [](const double& v) { return v > 0 && v <= 1e6; }});
    n.optional_enum("duplicate_policy", o.duplicate_policy,
                    std::vector<std::pair<std::string, DuplicatePolicy>>{{"merge", DuplicatePolicy::Merge},
                                                                         {"skip", DuplicatePolicy::Skip},
                                                                         {"refactor", DuplicatePolicy::Refactor}});
    n.optional("jitter_growth", o.jitter_growth, Check<double>{"a number > 1", [](const double& v) { return v > 1; }});
    n.optional("max_jitter_ratio", o.max_jitter_ratio,
               Check<double>{"a number in (0, 1]", [](const double& v) { return v > 0 && v <= 1; }});
    n.finish();
  }
  {
    ConfigReader b = r.optional_section("budget");
    std::int64_t max_samples = static_cast<std::int64_t>(c.options.budget.max_samples);
    b.optional("max_samples", max_samples, floe::core::int64_at_least(1));
    c.options.budget.max_samples = static_cast<std::size_t>(max_samples);
    b.optional_enum("removal", c.options.budget.removal,
                    std::vector<std::pair<std::string, RemovalPolicy>>{
                        {"oldest", RemovalPolicy::Oldest}, {"least_informative", RemovalPolicy::LeastInformative}});
    b.finish();
  }
  {
    ConfigReader f = r.optional_section("filter");
    SampleFilter& s = c.options.filter;
    {
      ConfigReader box = f.optional_section("box");
      const char* axes[3] = {"x", "y", "z"};
      for (int a = 0; a < 3; ++a) {
        Eigen::Vector2d range(s.box_min[a], s.box_max[a]);
        box.optional(axes[a], range, interval());
        s.box_min[a] = range[0];
        s.box_max[a] = range[1];
      }
      box.finish();
    }
    Eigen::Vector2d values(s.value_min, s.value_max);
    f.optional("value_range", values, interval());
    s.value_min = values[0];
    s.value_max = values[1];
    f.finish();
  }
  {
    ConfigReader f = r.optional_section("fit");
    FitOptions& o = c.fit;
    f.optional("enabled", o.enabled);
    f.optional("period_s", o.period_s, floe::core::positive());
    f.optional("starts", o.starts, floe::core::int_in_range(1, 1000));
    std::int64_t seed = static_cast<std::int64_t>(o.seed);
    f.optional("seed", seed, floe::core::int64_at_least(0));
    o.seed = static_cast<std::uint64_t>(seed);
    f.optional("learn_noise", o.learn_noise);
    f.optional("max_evaluations", o.max_evaluations, floe::core::int_in_range(1, 100000));
    ConfigReader b = f.optional_section("bounds");
    b.optional("signal_std", o.bounds.signal_std, positive_interval());
    b.optional("lengthscale", o.bounds.lengthscale, positive_interval());
    b.optional("noise_std", o.bounds.noise_std, positive_interval());
    b.finish();
    f.finish();
  }
  r.finish();
}

GaussianProcess make_gp(const GpConfig& config) { return GaussianProcess(config.hyper, config.prior, config.options); }

}  // namespace floe::gp
