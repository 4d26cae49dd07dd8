// floe launch / floe check: the process set from one YAML file.
#include <iostream>

#include "command.hpp"
#include "export_netcdf.hpp"
#include "floe/core/args.hpp"
#include "floe/runtime/launcher.hpp"
#include "foxglove_tools.hpp"
#include "mission_progress.hpp"
#include "run_report.hpp"

namespace {

// The post-run MCAP export: reported on failure, never fatal (the launch's
// exit code is the run's).
void export_run_mcap(const std::string& dir) {
  try {
    floe::app::require_foxglove_venv("[launch] no run.mcap");
    const int rc = floe::app::export_mcap(dir, "");
    if (rc != 0) std::cerr << "[launch] the MCAP export of " << dir << " failed (exit " << rc << ")\n";
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
  }
}

// The post-run NetCDF products: reported on failure, never fatal.
void export_run_netcdf(const std::string& dir) {
  try {
    const int rc = floe::app::export_netcdf(dir, "0,0", "");
    if (rc != 0) std::cerr << "[launch] the NetCDF export of " << dir << " failed (exit " << rc << ")\n";
  } catch (const std::exception& e) {
    std::cerr << "[launch] no NetCDF products: " << e.what() << "\n";
  }
}

int run_launch(const std::vector<std::string>& argv) {
  floe::core::Args args(argv, "floe launch CONFIG.yaml [--set key.path=value ...] [--out DIR] [--no-progress] [--no-report] [--no-mcap] [--no-netcdf] [--recorder builtin|lcm-logger]");
  if (args.help_requested()) {
    std::cout << "usage: " << args.usage() << "\n\n"
              << "Starts the process set of CONFIG.yaml in order, records all LCM traffic into DIR/run.lcmlog,\n"
              << "shows a progress line and stops everything at the end of the mission or on Ctrl-C.\n"
              << "DIR (default runs/<config>-<date>-<time>) always gets run.json, summary.json and the\n"
              << "processes' logs, also when the run aborts, and DIR/run.mcap for Foxglove (floe export --mcap;\n"
              << "--no-mcap skips it) and DIR/netcdf/*.nc (floe export --netcdf; --no-netcdf skips them); a\n"
              << "failure there is reported and does not change the exit code.\n"
              << "Exit code 0 when the run ended normally, 3 when it reached its end with faults (named in\n"
              << "run.json), 1 when it aborted;\n"
              << "2 for configuration errors (nothing is started).\n";
    return 0;
  }
  floe::runtime::LaunchOptions o;
  o.sets = args.options("--set");
  o.out_dir = args.option("--out").value_or("");
  o.progress = !args.flag("--no-progress");
  o.observer = std::make_shared<floe::app::MissionProgress>();
  const bool report = !args.flag("--no-report");
  const bool mcap = !args.flag("--no-mcap");
  const bool netcdf = !args.flag("--no-netcdf") && report;  // the map needs the summary's survey products
  const auto recorder = args.option("--recorder").value_or("builtin");
  if (recorder != "builtin" && recorder != "lcm-logger")
    throw floe::core::UsageError("--recorder: expected builtin or lcm-logger, got '" + recorder + "'");
  o.use_lcm_logger = recorder == "lcm-logger";
  o.config_file = args.positionals(1, 1)[0];
  return floe::runtime::launch(o, [report, mcap, netcdf](const std::string& dir) {
    floe::app::finish_run_folder(dir, report);
    if (mcap) export_run_mcap(dir);
    if (netcdf) export_run_netcdf(dir);
  });
}

int run_check(const std::vector<std::string>& argv) {
  floe::core::Args args(argv, "floe check CONFIG.yaml [--set key.path=value ...]");
  if (args.help_requested()) {
    std::cout << "usage: " << args.usage() << "\n\nValidates the run settings and every process's block of "
              << "CONFIG.yaml with the processes' own loaders.\nExit 0 when valid, 2 with one line naming the "
              << "file and key otherwise.\n";
    return 0;
  }
  const auto sets = args.options("--set");
  const auto file = args.positionals(1, 1)[0];
  return floe::runtime::check_config(file, sets, "");
}

}  // namespace

FLOE_COMMAND("launch", "run a process set from one YAML file", run_launch);
FLOE_COMMAND("check", "validate a run's YAML file for every process in it", run_check);
