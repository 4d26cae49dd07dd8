// floe export: a run folder in other tools' formats. Each format is its own
// option and its own function; several can be asked for at once.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <iostream>

#include "command.hpp"
#include "export_netcdf.hpp"
#include "floe/core/args.hpp"
#include "foxglove_tools.hpp"

namespace fs = std::filesystem;

namespace floe::app {

void require_foxglove_venv(const std::string& what) {
  if (!fs::exists(FLOE_VENV_PYTHON))
    throw floe::core::UsageError(what + ": the project virtual environment " FLOE_VENV_PYTHON
                                        " is missing (run scripts/setup)");
}

namespace {

volatile sig_atomic_t g_tool_pid = 0;
void forward_signal(int sig) {
  if (g_tool_pid > 0) kill(static_cast<pid_t>(g_tool_pid), sig);
}

}  // namespace

int run_foxglove_tool(const std::string& script, const std::vector<std::string>& args) {
  std::vector<std::string> argv{FLOE_VENV_PYTHON, std::string(FLOE_FOXGLOVE_SCRIPTS) + "/" + script, "--gen-dir",
                                FLOE_FOXGLOVE_GEN_DIR};
  argv.insert(argv.end(), args.begin(), args.end());
  const pid_t pid = fork();
  if (pid < 0) return 127;
  if (pid == 0) {
    std::vector<char*> c;
    for (auto& a : argv) c.push_back(a.data());
    c.push_back(nullptr);
    execv(c[0], c.data());
    std::cerr << "floe: cannot run " << argv[0] << " (run scripts/setup)\n";
    _exit(127);
  }
  // Ctrl-C and SIGTERM go to the tool, which stops cleanly; we wait for it.
  g_tool_pid = pid;
  struct sigaction sa {}, old_int {}, old_term {};
  sa.sa_handler = forward_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  g_tool_pid = 0;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

int export_mcap(const std::string& run_dir, const std::string& out) {
  std::vector<std::string> args{run_dir};
  if (!out.empty()) args.insert(args.end(), {"--out", out});
  return run_foxglove_tool("export.py", args);
}

}  // namespace floe::app

namespace {

int run_export(const std::vector<std::string>& argv) {
  floe::core::Args args(argv, "floe export RUN_DIR [--mcap] [--netcdf [--origin LAT,LON]] [--out PATH]");
  if (args.help_requested()) {
    std::cout << "usage: " << args.usage() << "\n\n"
              << "--mcap  the whole run (RUN_DIR/run.lcmlog) as an MCAP file for Foxglove, default\n"
              << "        RUN_DIR/run.mcap: every LCM channel as JSON with its JSON Schema (generated from\n"
              << "        lcmtypes/*.lcm), the 3-D scene in Foxglove's schemas (vehicle frame and pose,\n"
              << "        LTP/STP plans, ice underside, ridges, mission box, Chla samples, GP map slice,\n"
              << "        events); message times are mission times; zstd chunks, index and summary.\n"
              << "        floe launch writes it at the end of every run (--no-mcap skips it).\n"
              << "--netcdf  CF-1.8 NetCDF products into RUN_DIR/netcdf: samples.nc and navigation.nc\n"
              << "        (featureType trajectory: time, lat/lon from --origin, depth positive down, chla as\n"
              << "        mass_concentration_of_chlorophyll_a_in_sea_water in mg m-3) and map.nc (the final GP\n"
              << "        map: mean, sd, probability of exceeding the hotspot level, depth-integrated column).\n"
              << "        floe launch writes them at the end of every run (--no-netcdf skips them).\n"
              << "--origin LAT,LON  geographic origin of the NED frame (decimal degrees, default 0,0)\n"
              << "--out   the output file (--mcap) or folder (--netcdf), only with a single format.\n"
              << "Needs the project virtual environment (scripts/setup). Exit 2 when RUN_DIR is not a run\n"
              << "folder or the environment is missing.\n";
    return 0;
  }
  const bool mcap = args.flag("--mcap");
  const bool netcdf = args.flag("--netcdf");
  const auto origin = args.option("--origin");
  const auto out = args.option("--out").value_or("");
  const auto run_dir = args.positionals(1, 1)[0];
  const int formats = (mcap ? 1 : 0) + (netcdf ? 1 : 0);
  if (formats == 0) throw floe::core::UsageError("expected a format (--mcap, --netcdf)\nusage: " + args.usage());
  if (origin && !netcdf) throw floe::core::UsageError("--origin: only with --netcdf");
  if (!out.empty() && formats > 1) throw floe::core::UsageError("--out needs a single format");
  int rc = 0;
  if (mcap) {
    if (!fs::is_regular_file(fs::path(run_dir) / "run.lcmlog"))
      throw floe::core::UsageError(run_dir + ": expected a run folder with run.lcmlog, got none");
    floe::app::require_foxglove_venv("--mcap");
    rc = floe::app::export_mcap(run_dir, out);
  }
  if (netcdf) {
    const int n = floe::app::export_netcdf(run_dir, origin.value_or("0,0"), out);
    if (rc == 0) rc = n;
  }
  return rc;
}

}  // namespace

FLOE_COMMAND("export", "a run folder as MCAP for Foxglove (--mcap) or CF NetCDF products (--netcdf)", run_export);
