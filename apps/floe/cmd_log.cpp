// floe log: look into a run's LCM log.
#include <floe_msgs/gp_model_t.hpp>
#include <floe_msgs/plan_t.hpp>

#include <iostream>
#include <map>

#include "command.hpp"
#include "floe/runtime/channels.hpp"
#include "floe/core/args.hpp"
#include "floe/runtime/log.hpp"
#include "log_export_plans.hpp"

namespace ch = floe::runtime::channels;

namespace {

int run_log(const std::vector<std::string>& argv) {
  if (!argv.empty() && argv[0] == "export-plans")
    return floe::app::run_log_export_plans(std::vector<std::string>(argv.begin() + 1, argv.end()));
  floe::core::Args args(argv,
                        "floe log info RUN.lcmlog | floe log diff A.lcmlog B.lcmlog [--ignore CHANNEL ...] | "
                        "floe log gp-sync RUN.lcmlog | floe log export-plans RUN_DIR [--planner stp|ltp] [--out F.json]");
  if (args.help_requested()) {
    std::cout << "usage: " << args.usage() << "\n\n"
              << "info: messages per channel.\n"
              << "diff: are two runs' payloads identical? Per channel, the sorted payloads are compared;\n"
              << "      FLOE_STATUS and LCM_SELF_TEST are ignored and plan_t.solve_time_s masked (wall-clock measurements),\n"
              << "      and so are FLOE_RESEND and FLOE_RESEND_REQUEST (lockstep repairs of lost messages),\n"
              << "      clock messages are compared as sets (re-requests repeat them). Exit 0 when identical,\n"
              << "      1 when not (the differences are listed).\n"
              << "gp-sync: did the planners plan on floe-gp's model? Each LTP plan carries the version and\n"
              << "      checksum of its replica; they are checked against the master's GP_MODEL messages.\n"
              << "      Exit 1 on any plan whose replica differed from the master's model of that version.\n"
              << "export-plans: the problems one planner posed, as a plan sequence for floe plan --warm\n"
              << "      (floe log export-plans --help).\n";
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
  if (pos[0] == "gp-sync" && pos.size() == 2) {
    // The master's models as published: version -> every (time, checksum) it
    // had. A restarted floe-gp numbers its versions from the start again, so
    // one version can stand for different models; a plan is on the master's
    // model when the master published that version with that checksum (at
    // any time: in realtime a model can reach the replica stamped a little
    // after the plan's problem time).
    std::map<std::int64_t, std::vector<std::pair<std::int64_t, std::int64_t>>> master;
    std::int64_t first_snapshot = -1, last_snapshot = -1, highest_version = -1;
    int restarts = 0;
    struct Plan {
      double t;
      std::int64_t utime, version, checksum;
    };
    std::vector<Plan> plans;
    floe::runtime::for_each_log_record(pos[1], [&](const floe::runtime::LogRecord& r) {
      if (r.channel == ch::kGpModel.name) {
        floe_msgs::gp_model_t m;
        if (!floe::runtime::decode_record(r, m)) return;
        if (m.version < highest_version) ++restarts;  // numbering started again
        highest_version = m.version;
        master[m.version].emplace_back(m.utime, m.checksum);
        if (m.kind == floe_msgs::gp_model_t::SNAPSHOT) {
          if (first_snapshot < 0) first_snapshot = m.utime;
          last_snapshot = m.utime;
        }
      } else if (r.channel == ch::kLtpPlan.name) {
        floe_msgs::plan_t p;
        if (floe::runtime::decode_record(r, p)) plans.push_back({p.utime * 1e-6, p.utime, p.gp_version, p.gp_checksum});
      }
    });
    std::size_t in_sync = 0, waiting = 0, mismatched = 0;
    double last_wait = -1;
    for (const auto& p : plans) {
      if (p.version == 0) {
        ++waiting;
        last_wait = p.t;
        continue;
      }
      const auto it = master.find(p.version);
      bool same = false;
      std::string published;
      if (it != master.end())
        for (const auto& [utime, checksum] : it->second) {
          same = same || checksum == p.checksum;
          published += (published.empty() ? "" : ", ") + std::to_string(checksum);
        }
      if (same) {
        ++in_sync;
      } else {
        ++mismatched;
        std::cout << "t " << p.t << " s: plan on version " << p.version << " with checksum " << p.checksum
                  << (published.empty() ? " (no such master version)" : " (master: " + published + ")")
                  << "\n";
      }
    }
    std::cout << "plans " << plans.size() << ": on the master's model " << in_sync << ", waiting for a snapshot "
              << waiting << " (last at t " << last_wait << " s), different from the master " << mismatched
              << "; snapshots from t " << first_snapshot * 1e-6 << " to " << last_snapshot * 1e-6 << " s"
              << (restarts ? "; floe-gp restarted " + std::to_string(restarts) + " time(s)" : std::string()) << "\n";
    return mismatched == 0 ? 0 : 1;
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
