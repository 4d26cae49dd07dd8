// floe log: look into a run's LCM log.
#include <iostream>
#include <map>

#include "command.hpp"
#include "floe/core/args.hpp"
#include "floe/runtime/log.hpp"

namespace {

int run_log(const std::vector<std::string>& argv) {
  floe::core::Args args(argv, "floe log info RUN.lcmlog | floe log diff A.lcmlog B.lcmlog [--ignore CHANNEL ...]");
  if (args.help_requested()) {
    std::cout << "usage: " << args.usage() << "\n\n"
              << "info: messages per channel.\n"
              << "diff: are two runs' payloads identical? Per channel, the sorted payloads are compared;\n"
              << "      FLOE_STATUS is ignored and plan_t.solve_time_s masked (wall-clock measurements),\n"
              << "      clock messages are compared as sets (re-requests repeat them). Exit 0 when identical,\n"
              << "      1 when not (the differences are listed).\n";
    return 0;
  }
  const auto ignore = args.options("--ignore");
  const auto pos = args.positionals(2, 3);
  if (pos[0] == "info" && pos.size() == 2) {
    std::map<std::string, std::size_t> counts;
    std::map<std::string, std::size_t> bytes;
    floe::runtime::for_each_log_record(pos[1], [&](const floe::runtime::LogRecord& r) {
      ++counts[r.channel];
      bytes[r.channel] += r.data.size();
    });
    for (const auto& [c, n] : counts) std::cout << c << "\t" << n << "\t" << bytes[c] << " bytes\n";
    return 0;
  }
  if (pos[0] == "diff" && pos.size() == 3) {
    const auto d = floe::runtime::compare_logs(pos[1], pos[2], ignore);
    std::size_t total = 0;
    for (const auto& [c, n] : d.counts_a) total += n;
    if (d.identical) {
      std::cout << "identical: " << total << " payloads on " << d.counts_a.size() << " channels\n";
      return 0;
    }
    for (const auto& line : d.differences) std::cout << line << "\n";
    return 1;
  }
  throw floe::core::UsageError("expected 'info FILE' or 'diff A B'\nusage: " + args.usage());
}

}  // namespace

FLOE_COMMAND("log", "inspect or compare run logs (run.lcmlog)", run_log);
