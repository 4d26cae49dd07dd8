// Subcommands of the `floe` tool register themselves here:
//   FLOE_COMMAND("plan", "solve a planning-problem file", run_plan);
// `run` gets the arguments after the subcommand name and returns the exit
// code. floe::core::InputError escaping it becomes one line on stderr and
// exit code 2.
#pragma once

#include <string>
#include <vector>

namespace floe::app {

struct Command {
  std::string name;
  std::string summary;
  int (*run)(const std::vector<std::string>& args);
};

bool register_command(const Command& command);
const std::vector<Command>& commands();

}  // namespace floe::app

#define FLOE_COMMAND_CONCAT_INNER(a, b) a##b
#define FLOE_COMMAND_CONCAT(a, b) FLOE_COMMAND_CONCAT_INNER(a, b)
#define FLOE_COMMAND(name, summary, fn) \
  static const bool FLOE_COMMAND_CONCAT(floe_command_registered_, __LINE__) = ::floe::app::register_command({name, summary, fn})
