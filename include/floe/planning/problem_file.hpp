// Planning-problem files and answers (shared/spec/planning-problem.md).
//
// Loading is strict: every field is checked (types, sizes, finite decimal
// numbers, lo <= hi, horizon.steps rows of initial_inputs, 3-wide reference
// inputs) against the physical ranges of floe/core/limits.hpp (positions,
// depths, 0 < u_min, pitch bounds within +-89 deg, rates, step lengths,
// weights, GP sizes), the `gp` block is required for both kinds, and unknown
// keys are rejected. Each error is ONE ConfigError line naming the file and
// the field, e.g.
//   p.json: bounds.u: expected [lo, hi] with lo <= hi, got [3, 2]
// An infeasible problem is not an error (it is solved to status infeasible).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "floe/core/config.hpp"
#include "floe/gp/gaussian_process.hpp"
#include "floe/planning/problem.hpp"
#include "floe/planning/solver.hpp"

namespace floe::planning {

enum class ProblemKind { Ltp, Stp };

struct ProblemFile {
  ProblemKind kind = ProblemKind::Ltp;
  std::optional<LtpProblem> ltp;  // set when kind == Ltp
  std::optional<StpProblem> stp;  // set when kind == Stp
};

ProblemFile load_problem_file(const std::string& path);
ProblemFile parse_problem(const floe::core::ConfigDocument& document);
// The same from a map inside another file (plan_sequence.hpp); finishes `root`.
ProblemFile parse_problem(floe::core::ConfigReader root);
// Field readers of the format, for the files that extend it: a state
// [x, y, z, theta, psi] and `rows` rows of [u, q, r], checked as in a problem.
State read_state_field(const floe::core::ConfigReader& reader, const std::string& key);
InputMatrix read_input_rows_field(const floe::core::ConfigReader& reader, const std::string& key, int rows);

// The GP data of a problem file, kept raw so that a generated problem can be
// written out (GaussianProcess does not expose its samples).
struct GpData {
  floe::gp::Hyperparameters hyper;
  floe::gp::PriorMean prior;
  Eigen::Matrix3Xd X = Eigen::Matrix3Xd(3, 0);  // sample positions (NED m)
  Eigen::VectorXd y = Eigen::VectorXd(0);       // raw measurements (prior not subtracted)
  floe::gp::GaussianProcess build() const;
};
// The data of a model (its hyperparameters, prior and ordered samples).
GpData gp_data_of(const floe::gp::GaussianProcess& gp);

// Problem files (JSON) for generated problems.
std::string problem_json(const LtpProblem& problem, const GpData& gp);
std::string problem_json(const StpProblem& problem, const GpData& gp);

// The spec's answer object, one line of JSON.
std::string answer_json(const Solution& solution);

}  // namespace floe::planning
