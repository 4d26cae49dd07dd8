// Reading the planning-problem `gp` object (shared/spec/planning-problem.md).
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "floe/core/limits.hpp"
#include "floe/gp/gaussian_process.hpp"

namespace floe::gp {

namespace {

using floe::core::Check;
using floe::core::ConfigError;
using floe::core::ConfigReader;
namespace limits = floe::core::limits;

// As floe::core::in_range writes its limits (12 significant digits).
std::string number_text(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

Check<Eigen::Vector3d> lengthscales3() {
  return {"a sequence of 3 numbers in [" + number_text(limits::kMinLength) + ", " +
              number_text(limits::kMaxLength) + "] m",
          [](const Eigen::Vector3d& v) {
            return (v.array() >= limits::kMinLength).all() && (v.array() <= limits::kMaxLength).all();
          }};
}

bool position_ok(const Eigen::Vector3d& p) {
  return std::abs(p.x()) <= limits::kMaxHorizontal && std::abs(p.y()) <= limits::kMaxHorizontal &&
         std::abs(p.z()) <= limits::kMaxDepth;
}

std::string position_text() {
  return "[x, y, z] with |x|, |y| <= " + number_text(limits::kMaxHorizontal) + " m, |z| <= " +
         number_text(limits::kMaxDepth) + " m";
}

Check<Eigen::Vector3d> position() {
  return {position_text(), [](const Eigen::Vector3d& p) { return position_ok(p); }};
}

Check<double> value() { return floe::core::in_range(-limits::kMaxGpValue, limits::kMaxGpValue); }

}  // namespace

void load_prior_mean(ConfigReader r, PriorMean& prior) {
  r.required_enum("type", prior.kind,
                  std::vector<std::pair<std::string, PriorMean::Kind>>{{"gaussian", PriorMean::Kind::Gaussian},
                                                                       {"constant", PriorMean::Kind::Constant}});
  if (prior.kind == PriorMean::Kind::Gaussian) {
    r.optional("amplitude", prior.amplitude, value());
    r.required("center", prior.center, position());
    r.required("lengthscales", prior.lengthscales, lengthscales3());
  } else {
    r.required("value", prior.value, value());
  }
  r.finish();
}

GaussianProcess load_gp_object(floe::core::ConfigReader r) {
  Hyperparameters hyper;
  PriorMean prior;
  const std::string gp_max = number_text(limits::kMaxGpValue);
  r.required("signal_std", hyper.signal_std,
             Check<double>{"a number in (0, " + gp_max + "]",
                           [](const double& v) { return v > 0 && v <= limits::kMaxGpValue; }});
  r.required("lengthscales", hyper.lengthscales, lengthscales3());
  r.required("noise_std", hyper.noise_std, floe::core::in_range(0.0, limits::kMaxGpValue));
  load_prior_mean(r.section("prior_mean"), prior);

  const YAML::Node xnode = r.raw("X");
  if (!xnode.IsDefined() || xnode.IsNull())
    r.fail("X", "a sequence of [x, y, z] positions", "nothing (the key is missing)");
  if (!xnode.IsSequence()) r.fail("X", "a sequence of [x, y, z] positions", floe::core::describe_node(xnode));
  if (xnode.size() > limits::kMaxGpPoints)
    r.fail("X", "at most " + std::to_string(limits::kMaxGpPoints) + " samples", std::to_string(xnode.size()));
  std::vector<Sample> samples(xnode.size());
  for (std::size_t i = 0; i < xnode.size(); ++i) {
    Eigen::Vector3d p;
    const std::string at = r.file() + ": " + r.path_of("X") + "[" + std::to_string(i) + "]: expected ";
    if (!floe::core::convert_node(xnode[i], p))
      throw ConfigError(at + "a sequence of 3 finite numbers, got " + floe::core::describe_node(xnode[i]));
    if (!position_ok(p))
      throw ConfigError(at + position_text() + ", got [" + number_text(p.x()) + ", " + number_text(p.y()) + ", " +
                        number_text(p.z()) + "]");
    samples[i].id = i;
    samples[i].position = p;
  }
  std::vector<double> y;
  r.required("y", y);
  if (y.size() != samples.size())
    r.fail("y", "a sequence of " + std::to_string(samples.size()) + " finite numbers (one per row of X)",
           "a sequence of " + std::to_string(y.size()));
  for (std::size_t i = 0; i < y.size(); ++i) {
    if (!(std::abs(y[i]) <= limits::kMaxGpValue))
      throw ConfigError(r.file() + ": " + r.path_of("y") + "[" + std::to_string(i) + "]: expected a number in [-" +
                        gp_max + ", " + gp_max + "], got " + number_text(y[i]));
    samples[i].value = y[i];
  }
  r.finish();
  // No filter and no budget: a problem file is taken as written.
  return GaussianProcess::from_snapshot(hyper, prior, GpOptions{}, samples);
}

}  // namespace floe::gp
