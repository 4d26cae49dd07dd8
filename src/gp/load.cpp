// Reading the planning-problem `gp` object (shared/spec/planning-problem.md).
#include <cmath>
#include <string>
#include <vector>

#include "floe/gp/gaussian_process.hpp"

namespace floe::gp {

namespace {

using floe::core::Check;
using floe::core::ConfigError;
using floe::core::ConfigReader;

Check<Eigen::Vector3d> positive_vector3() {
  return {"a sequence of 3 finite numbers > 0",
          [](const Eigen::Vector3d& v) { return v.allFinite() && (v.array() > 0).all(); }};
}

}  // namespace

void load_prior_mean(ConfigReader r, PriorMean& prior) {
  r.required_enum("type", prior.kind,
                  std::vector<std::pair<std::string, PriorMean::Kind>>{{"gaussian", PriorMean::Kind::Gaussian},
                                                                       {"constant", PriorMean::Kind::Constant}});
  if (prior.kind == PriorMean::Kind::Gaussian) {
    r.optional("amplitude", prior.amplitude);
    r.required("center", prior.center);
    r.required("lengthscales", prior.lengthscales, positive_vector3());
  } else {
    r.required("value", prior.value);
  }
  r.finish();
}

GaussianProcess load_gp_object(floe::core::ConfigReader r) {
  Hyperparameters hyper;
  PriorMean prior;
  r.required("signal_std", hyper.signal_std, floe::core::positive());
  r.required("lengthscales", hyper.lengthscales, positive_vector3());
  r.required("noise_std", hyper.noise_std, floe::core::nonnegative());
  load_prior_mean(r.section("prior_mean"), prior);

  const YAML::Node xnode = r.raw("X");
  if (!xnode.IsDefined() || xnode.IsNull())
    r.fail("X", "a sequence of [x, y, z] positions", "nothing (the key is missing)");
  if (!xnode.IsSequence()) r.fail("X", "a sequence of [x, y, z] positions", floe::core::describe_node(xnode));
  std::vector<Sample> samples(xnode.size());
  for (std::size_t i = 0; i < xnode.size(); ++i) {
    Eigen::Vector3d p;
    if (!floe::core::convert_node(xnode[i], p))
      throw ConfigError(r.file() + ": " + r.path_of("X") + "[" + std::to_string(i) +
                        "]: expected a sequence of 3 finite numbers, got " + floe::core::describe_node(xnode[i]));
    samples[i].id = i;
    samples[i].position = p;
  }
  std::vector<double> y;
  r.required("y", y);
  if (y.size() != samples.size())
    r.fail("y", "a sequence of " + std::to_string(samples.size()) + " finite numbers (one per row of X)",
           "a sequence of " + std::to_string(y.size()));
  for (std::size_t i = 0; i < y.size(); ++i) samples[i].value = y[i];
  r.finish();
  // No filter and no budget: a problem file is taken as written.
  return GaussianProcess::from_snapshot(hyper, prior, GpOptions{}, samples);
}

}  // namespace floe::gp
