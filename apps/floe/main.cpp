// floe: the one tool for people. Each subcommand lives in its own cmd_*.cpp.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <iostream>

#include "command.hpp"
#include "floe/core/error.hpp"

namespace floe::app {

namespace {
std::vector<Command>& registry() {
  static std::vector<Command> commands;
  return commands;
}
}  // namespace

bool register_command(const Command& command) {
  registry().push_back(command);
  std::sort(registry().begin(), registry().end(),
            [](const Command& a, const Command& b) { return a.name < b.name; });
  return true;
}

const std::vector<Command>& commands() { return registry(); }

}  // namespace floe::app

namespace {
void print_usage(std::ostream& out) {
  out << "usage: floe <command> [arguments]   (floe <command> --help for details)\n\ncommands:\n";
  for (const auto& c : floe::app::commands()) {
    out << "  " << c.name;
    for (std::size_t i = c.name.size(); i < 10; ++i) out << ' ';
    out << "  " << c.summary << "\n";
  }
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    print_usage(std::cerr);
    return floe::core::kExitUsage;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    print_usage(std::cout);
    return 0;
  }
  for (const auto& c : floe::app::commands()) {
    if (c.name != name) continue;
    try {
      return c.run(std::vector<std::string>(argv + 2, argv + argc));
    } catch (const floe::core::InputError& e) {
      std::cerr << "floe " << name << ": " << e.what() << "\n";
      return floe::core::kExitUsage;
    } catch (const std::exception& e) {
      std::cerr << "floe " << name << ": error: " << e.what() << "\n";
      return 1;
    }
  }
  std::cerr << "floe: unknown command '" << name << "'\n";
  print_usage(std::cerr);
  return floe::core::kExitUsage;
}
