// floe report: run products and figures of one or more run folders.
#include <filesystem>
#include <iostream>

#include "child_process.hpp"
#include "command.hpp"
#include "floe/core/args.hpp"
#include "floe/report/run_products.hpp"
#include "run_report.hpp"

namespace floe::app {

int run_figures(const std::vector<std::string>& runs, const std::string& out) {
  std::vector<std::string> argv{FLOE_PYTHON, FLOE_REPORT_SCRIPT};
  argv.insert(argv.end(), runs.begin(), runs.end());
  if (!out.empty()) {
    argv.push_back("--out");
    argv.push_back(out);
  }
  return run_and_wait(std::move(argv), "install python3-matplotlib: sudo scripts/setup");
}

void finish_run_folder(const std::string& dir, bool figures) {
  floe::report::write_run_products(dir);
  if (figures && run_figures({dir}, "") != 0) std::cerr << "[launch] the figures of " << dir << " failed\n";
}

}  // namespace floe::app

namespace {

int run_report(const std::vector<std::string>& argv) {
  floe::core::Args args(argv, "floe report RUN_DIR [RUN_DIR ...] [--out DIR] [--summary-only]");
  if (args.help_requested()) {
    std::cout << "usage: " << args.usage() << "\n\n"
              << "Recomputes each run folder's products from its run.lcmlog (trajectory.csv, samples.csv,\n"
              << "events.csv, planner_timing.csv, gp_rmse.csv, gp_map_final.csv, ice.csv, summary.json) and\n"
              << "draws its figures into RUN_DIR/figures (matplotlib): the paper's Fig. 2 and 3, GP slices,\n"
              << "RMSE vs time, solve time vs samples, samples. With several runs also a comparison table\n"
              << "and overlays in --out (default: the first run's comparison/).\n";
    return 0;
  }
  const auto out = args.option("--out").value_or("");
  const bool summary_only = args.flag("--summary-only");
  const auto runs = args.positionals(1, 1000);
  for (const auto& r : runs) {
    if (!std::filesystem::exists(std::filesystem::path(r) / "run.lcmlog"))
      throw floe::core::UsageError(r + ": expected a run folder with run.lcmlog, got none");
    floe::report::write_run_products(r);
  }
  if (summary_only) return 0;
  return floe::app::run_figures(runs, out);
}

}  // namespace

FLOE_COMMAND("report", "summary and figures of run folders (and a comparison of several)", run_report);
