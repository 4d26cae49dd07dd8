// Small command-line parser shared by every floe executable.
//   Args args(argv_after_command, "floe gp predict MODEL.json POINTS.csv [--grad]");
//   bool grad = args.flag("--grad");
//   auto out = args.option("--out");           // --out X or --out=X
//   auto sets = args.options("--set");         // repeatable
//   auto files = args.positionals(2, 2);       // after all options are taken
// Anything left that starts with "--" is an unknown option: UsageError.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "floe/core/error.hpp"

namespace floe::core {

class UsageError : public InputError {
 public:
  using InputError::InputError;
};

class Args {
 public:
  Args(std::vector<std::string> args, std::string usage);

  bool flag(const std::string& name);
  std::optional<std::string> option(const std::string& name);
  std::vector<std::string> options(const std::string& name);
  double number(const std::string& name, double fallback);
  int integer(const std::string& name, int fallback);
  // The remaining arguments; UsageError on unknown options or a wrong count.
  std::vector<std::string> positionals(std::size_t min_count, std::size_t max_count);
  bool help_requested() const { return help_; }
  const std::string& usage() const { return usage_; }

 private:
  std::vector<std::string> args_;
  std::string usage_;
  bool help_ = false;
};

}  // namespace floe::core
