// floe launch: start a process set from one YAML file and supervise it.
//
//  1. Validate: the run block, every process's own block (`<exec> --check`,
//     the same loader the process runs), and top-level keys nobody reads.
//     Any problem: one line, exit 2, nothing started.
//  2. Create the run folder: config.yaml (effective config), run.json.
//  3. Start recording the run's bus into run.lcmlog (LCM log format) and
//     wait (with a timeout, by a probe message) until it records. The
//     built-in recorder loses nothing; `--recorder lcm-logger` uses Debian's
//     lcm-logger, which drops messages in bursts (queue of 30).
//  4. Start the processes in `after` order; each gets
//     `--config FILE --name NAME [--set ...]`; wait for its first READY
//     status (timeout, not sleep). Output is prefixed and collected into
//     <name>.log; stderr lines are echoed to the terminal.
//  5. Show one live progress line; on a child's death apply its on_exit
//     (abort: stop the set, name it, exit non-zero; restart: restart with
//     backoff, up to max_restarts).
//  6. Stop at mission end or on SIGINT/SIGTERM (SIGTERM to every child,
//     timeout, SIGKILL), stop the logger, write run.json (config, start/end,
//     exit reasons, verdict) and summary.json — also when the run aborts.
//  Exit code 0 only when the run ended normally.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace floe::runtime {

// What the live progress line shows besides mission time, wall time and the
// real-time factor: an observer the caller attaches to the run's bus (the
// launcher itself knows only the runtime's channels). Its handlers run in the
// launcher's thread.
class ProgressObserver {
 public:
  virtual ~ProgressObserver() = default;
  virtual void attach(lcm::LCM& bus) = 0;
  virtual std::string progress_text() const = 0;  // appended to the line, e.g. "  samples 12  chla 0.31"
};

struct LaunchOptions {
  std::string config_file;
  std::vector<std::string> sets;   // key.path=value overrides, passed on to every process
  std::string out_dir;             // default: runs/<config stem>-<date>-<time>
  std::string bin_dir;             // where floe-* executables live (default: next to `floe`)
  double stop_timeout_s = 5.0;     // SIGTERM -> SIGKILL grace
  bool progress = true;            // live progress line on stderr
  bool use_lcm_logger = false;     // record with Debian's lcm-logger instead of the built-in recorder
  std::shared_ptr<ProgressObserver> observer;  // optional: more on the progress line
};

// Called after the run (also after an abort) with the run folder, to write
// summary.json and figures. Failures are reported, never fatal.
using PostRunHook = std::function<void(const std::string& run_dir)>;

int launch(const LaunchOptions& options, const PostRunHook& post_run = {});

// `floe check`: the validation of step 1 alone. Returns 0 or 2 (message on stderr).
int check_config(const std::string& config_file, const std::vector<std::string>& sets, const std::string& bin_dir);

// Resolves a process's `exec`: a path, or a name found in bin_dir or on PATH.
std::string resolve_executable(const std::string& exec, const std::string& bin_dir);

// The folder holding the running executable (for finding floe-* next to floe).
std::string executable_dir();

}  // namespace floe::runtime
