// floe campaign run | status | report: many randomized missions on GNU
// parallel or a Slurm job array (include/floe/world/campaign.hpp draws the
// worlds). Layout of a campaign folder DIR:
//   DIR/plan.json                 the spec, seed, overrides, every world drawn (and every rejection)
//   DIR/runs/NNNN-<planner>/      one mission: config.yaml (a complete floe launch config),
//                                 then what floe launch writes (run.json, summary.json, ...)
//   DIR/jobs.txt                  the missions the last `run` handed to the engine
//   DIR/joblog                    GNU parallel's job log (appended by every run)
//   DIR/slurm/                    the Slurm job script, job ids and task outputs
//   DIR/campaign.csv, campaign.json, failures.txt, figures/   (floe campaign report)
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "command.hpp"
#include "floe/core/args.hpp"
#include "floe/core/json.hpp"
#include "floe/runtime/launcher.hpp"
#include "floe/world/campaign.hpp"

namespace fs = std::filesystem;

namespace {

using floe::core::UsageError;

std::atomic<int> g_signal{0};
void on_signal(int sig) { g_signal = sig; }

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const fs::path& p, const std::string& text) {
  const fs::path tmp = p.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out) throw std::runtime_error(p.string() + ": cannot write");
  }
  fs::rename(tmp, p);
}

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string self_exe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("floe") : p.string();
}

std::string netns_run() {
  if (const char* e = std::getenv("FLOE_NETNS_RUN")) return e;
  return FLOE_NETNS_RUN;
}

std::string num(double v) { return std::isfinite(v) ? floe::world::shortest_decimal(v) : std::string(); }

std::string mission_id(int index, const std::string& planner) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%04d-", index);
  return buf + planner;
}

// ---- plan --------------------------------------------------------------------

struct Mission {
  std::string id;
  int index = 0;
  std::string planner;
};

// One mission's state from its run.json.
struct MissionState {
  std::string verdict;  // "" when there is no run.json
  bool finished = false;
  bool completed = false;
  double wall_time_s = NAN;
};

MissionState mission_state(const fs::path& run) {
  MissionState s;
  const fs::path rj = run / "run.json";
  std::error_code ec;
  if (!fs::exists(rj, ec)) return s;
  try {
    const YAML::Node n = YAML::LoadFile(rj.string());
    s.verdict = n["verdict"] ? n["verdict"].as<std::string>() : "";
    s.finished = static_cast<bool>(n["exit_code"]);
    // Reached its end (faults, if any, are named in its summary), and its
    // products are written: the launcher writes run.json before the summary.
    s.completed = s.finished && s.verdict.rfind("completed", 0) == 0 && fs::exists(run / "summary.json", ec);
    if (n["wall_time_s"]) s.wall_time_s = n["wall_time_s"].as<double>();
  } catch (const std::exception&) {
    s.verdict = "unreadable run.json";
    s.finished = true;
  }
  return s;
}

struct Counts {
  int total = 0, completed = 0, failed = 0, running = 0, pending = 0;
};

// `completed` (optional) remembers the missions seen completed, whose
// run.json no longer changes, so that a progress poll reads only the others.
Counts count(const fs::path& dir, const std::vector<Mission>& missions, std::set<std::string>* completed = nullptr) {
  Counts c;
  for (const auto& m : missions) {
    ++c.total;
    if (completed && completed->count(m.id)) {
      ++c.completed;
      continue;
    }
    const MissionState s = mission_state(dir / "runs" / m.id);
    if (completed && s.completed) completed->insert(m.id);
    if (s.completed)
      ++c.completed;
    else if (s.finished)
      ++c.failed;
    else if (!s.verdict.empty())
      ++c.running;
    else
      ++c.pending;
  }
  return c;
}

std::vector<Mission> read_plan_missions(const fs::path& dir) {
  const fs::path p = dir / "plan.json";
  std::error_code ec;
  if (!fs::exists(p, ec)) throw UsageError(dir.string() + ": expected a campaign folder with plan.json, got none");
  const YAML::Node plan = YAML::LoadFile(p.string());
  std::vector<Mission> out;
  for (const auto& m : plan["missions"])
    out.push_back({m["id"].as<std::string>(), m["index"].as<int>(), m["planner"].as<std::string>()});
  return out;
}

std::string format_duration(double s) {
  char buf[32];
  if (!std::isfinite(s)) return "-";
  if (s < 90)
    std::snprintf(buf, sizeof buf, "%.0f s", s);
  else if (s < 5400)
    std::snprintf(buf, sizeof buf, "%.1f min", s / 60);
  else
    std::snprintf(buf, sizeof buf, "%.1f h", s / 3600);
  return buf;
}

// "[campaign] 12/40 done, 1 failed, 2 running, 25 pending  48.0 missions/h  ETA 31 min"
std::string progress_line(const Counts& c, int done_before, double elapsed_s) {
  const int done_now = c.completed + c.failed - done_before;
  const double rate = elapsed_s > 0 && done_now > 0 ? done_now / elapsed_s : NAN;
  const int left = c.total - c.completed - c.failed;
  char buf[256];
  std::snprintf(buf, sizeof buf, "[campaign] %d/%d done, %d failed, %d running, %d pending  %s missions/h  ETA %s",
                c.completed, c.total, c.failed, c.running, c.pending,
                std::isfinite(rate) ? num(std::round(rate * 3600 * 10) / 10).c_str() : "-",
                std::isfinite(rate) ? format_duration(left / rate).c_str() : "-");
  return buf;
}

// ---- engines -------------------------------------------------------------------

pid_t spawn(const std::vector<std::string>& argv, const std::string& stdout_file = "") {
  std::vector<char*> cargv;
  for (const auto& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
  cargv.push_back(nullptr);
  std::cout.flush();  // the child must not inherit (and repeat) buffered output
  std::cerr.flush();
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    if (!stdout_file.empty()) {
      if (!std::freopen(stdout_file.c_str(), "w", stdout)) _exit(127);
    }
    execvp(cargv[0], cargv.data());
    std::fprintf(stderr, "floe campaign: cannot run %s: %s\n", cargv[0], std::strerror(errno));
    _exit(127);
  }
  return pid;
}

// Runs argv, returns (exit code, stdout).
std::pair<int, std::string> capture(const std::vector<std::string>& argv) {
  char tmpl[] = "/tmp/floe-campaign-XXXXXX";
  const int fd = mkstemp(tmpl);
  if (fd < 0) throw std::runtime_error("mkstemp failed");
  close(fd);
  const pid_t pid = spawn(argv, tmpl);
  int status = 0;
  waitpid(pid, &status, 0);
  std::string out = read_text(tmpl);
  fs::remove(tmpl);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), out};
}

bool on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "");
  std::string d;
  while (std::getline(ss, d, ':'))
    if (!d.empty() && access((fs::path(d) / name).c_str(), X_OK) == 0) return true;
  return false;
}

// The shell command of one mission (RUN is the mission folder).
std::string mission_command(const std::string& run) {
  // A fresh namespace per mission, also when the engine itself runs inside one (netns-run
  // only sets up the namespace it is started in when FLOE_IN_NETNS is set). No figures and
  // no MCAP: the report reads summary.json, and the MCAP export took 28 % of a 600 s
  // mission's job; the replay command (failures.txt) writes both.
  return "env -u FLOE_IN_NETNS " + shell_quote(netns_run()) + " " + shell_quote(self_exe()) + " launch " + run + "/config.yaml --out " + run +
         " --no-progress --no-report --no-mcap > " + run + "/launch.log 2>&1";
}

struct EngineOptions {
  std::string engine = "parallel";
  int jobs = 1;
  double timeout_s = 900;
  int retries = 0;
  std::string sshloginfile;
  std::vector<std::string> slurm_args;
  bool wait = true;
  bool quiet = false;
};

// Polls the missions until `finished()` says the engine has ended, showing progress;
// on SIGINT/SIGTERM calls `stop()` once and keeps watching until the engine ends.
void watch(const fs::path& dir, const std::vector<Mission>& missions, int done_before, const EngineOptions& o,
           const std::function<bool()>& finished, const std::function<void()>& stop) {
  const auto start = std::chrono::steady_clock::now();
  const bool tty = isatty(2);
  std::string last;
  auto last_print = start - std::chrono::hours(1);
  bool stopping = false;
  std::set<std::string> completed;
  while (true) {
    const bool end = finished();
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - start).count();
    const std::string line = progress_line(count(dir, missions, &completed), done_before, elapsed);
    if (!o.quiet && (end || (tty ? line != last : (line != last && now - last_print > std::chrono::seconds(10))))) {
      if (tty)
        std::cerr << "\r\033[K" << line << (end ? "\n" : "") << std::flush;
      else
        std::cerr << line << "\n";
      last = line;
      last_print = now;
    }
    if (end) return;
    if (g_signal && !stopping) {
      stopping = true;
      std::cerr << "\n[campaign] stopping (" << strsignal(g_signal) << ")\n";
      stop();
    }
    for (int i = 0; i < 10 && (stopping || !g_signal); ++i)  // a signal is acted on within 0.1 s
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

int run_parallel(const fs::path& dir, const std::vector<Mission>& all, int done_before, const EngineOptions& o) {
  std::vector<std::string> argv{"parallel", "--joblog", "+" + (dir / "joblog").string(), "--jobs", std::to_string(o.jobs),
                                "--timeout", num(o.timeout_s), "--retries", std::to_string(o.retries + 1),
                                // a stopped mission gets 5 s to stop its processes and write run.json
                                "--termseq", "TERM,5000,TERM,2000,KILL,25",
                                "--arg-file", (dir / "jobs.txt").string()};
  if (!o.sshloginfile.empty()) {
    argv.push_back("--sshloginfile");
    argv.push_back(o.sshloginfile);
  }
  argv.push_back(mission_command("{}"));
  setenv("PARALLEL_SHELL", "/bin/sh", 1);
  const pid_t pid = spawn(argv, "/dev/null");
  int status = 0;
  bool reaped = false;
  watch(
      dir, all, done_before, o,
      [&] {
        if (!reaped && waitpid(pid, &status, WNOHANG) == pid) reaped = true;
        return reaped;
      },
      [&] {
        // GNU parallel: the first TERM stops new jobs, the second ends the running ones.
        kill(pid, SIGTERM);
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        kill(pid, SIGTERM);
      });
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

long slurm_max_array_size() {
  const auto [code, out] = capture({"scontrol", "show", "config"});
  if (code != 0) return 1001;
  std::stringstream ss(out);
  std::string line;
  while (std::getline(ss, line)) {
    if (line.rfind("MaxArraySize", 0) != 0) continue;
    const auto eq = line.find('=');
    if (eq != std::string::npos) return std::max(1L, std::strtol(line.c_str() + eq + 1, nullptr, 10));
  }
  return 1001;
}

// The Slurm job ids of every submission of the campaign in DIR, comma-separated ("" when none).
std::string slurm_job_ids(const fs::path& dir) {
  std::string ids, line;
  std::ifstream in(dir / "slurm" / "job_ids");
  while (std::getline(in, line))
    if (!line.empty()) ids += (ids.empty() ? "" : ",") + line;
  return ids;
}

int run_slurm(const fs::path& dir, const std::vector<Mission>& all, int n_todo, int done_before, const EngineOptions& o) {
  const fs::path sdir = dir / "slurm";
  fs::create_directories(sdir);
  const fs::path script = sdir / "mission.sh";
  // Each submission reads its own copy of the mission list, so a later `run` rewriting
  // jobs.txt cannot change what queued tasks run.
  int k = 1;
  while (fs::exists(sdir / ("jobs-" + std::to_string(k) + ".txt"))) ++k;
  const fs::path list = sdir / ("jobs-" + std::to_string(k) + ".txt");
  fs::copy_file(dir / "jobs.txt", list);
  std::ostringstream sh;
  sh << "#!/bin/sh\n"
     << "# One campaign mission per Slurm array task: line SLURM_ARRAY_TASK_ID + FLOE_CAMPAIGN_OFFSET + 1 of\n"
     << "# FLOE_CAMPAIGN_JOBS (a copy of jobs.txt per submission).\n"
     << "line=$((SLURM_ARRAY_TASK_ID + FLOE_CAMPAIGN_OFFSET + 1))\n"
     << "run=$(sed -n \"${line}p\" \"$FLOE_CAMPAIGN_JOBS\")\n"
     << "[ -n \"$run\" ] || { echo \"no mission on line $line\" >&2; exit 2; }\n"
     << "exec timeout --kill-after=30 " << num(o.timeout_s) << " " << mission_command("\"$run\"") << "\n";
  write_text(script, sh.str());
  fs::permissions(script, fs::perms::owner_all | fs::perms::group_read | fs::perms::others_read);
  const long chunk = slurm_max_array_size();
  const int minutes = static_cast<int>(std::ceil(o.timeout_s / 60.0)) + 2;
  std::vector<std::string> ids;
  for (long offset = 0; offset < n_todo; offset += chunk) {
    const long n = std::min<long>(chunk, n_todo - offset);
    std::vector<std::string> argv{"sbatch", "--parsable", "--job-name", "floe-campaign",
                                  "--array", "0-" + std::to_string(n - 1) + "%" + std::to_string(o.jobs),
                                  "--time", std::to_string(minutes), "--output", (sdir / "%A_%a.out").string(),
                                  "--chdir", fs::current_path().string(),
                                  "--export", "ALL,FLOE_CAMPAIGN_OFFSET=" + std::to_string(offset) + ",FLOE_CAMPAIGN_JOBS=" + list.string()};
    argv.insert(argv.end(), o.slurm_args.begin(), o.slurm_args.end());
    argv.push_back(script.string());
    const auto [code, out] = capture(argv);
    if (code != 0) throw std::runtime_error("sbatch failed (exit " + std::to_string(code) + ")");
    std::string id = out.substr(0, out.find_first_of(";\n"));
    ids.push_back(id);
    std::ofstream(sdir / "job_ids", std::ios::app) << id << "\n";
    std::cerr << "[campaign] submitted Slurm job array " << id << " (" << n << " missions)\n";
  }
  if (!o.wait) return 0;
  std::string joined;
  for (const auto& id : ids) joined += (joined.empty() ? "" : ",") + id;
  auto last_poll = std::chrono::steady_clock::now() - std::chrono::hours(1);
  bool done = false;
  watch(
      dir, all, done_before, o,
      [&] {
        if (done) return true;
        const auto now = std::chrono::steady_clock::now();
        if (now - last_poll < std::chrono::seconds(2)) return false;
        last_poll = now;
        const auto [code, out] = capture({"squeue", "--noheader", "--array", "--jobs", joined, "--format", "%i"});
        done = code != 0 || out.find_first_not_of(" \n") == std::string::npos;
        return done;
      },
      [&] {
        for (const auto& id : ids) capture({"scancel", id});
      });
  return 0;
}

// ---- run ---------------------------------------------------------------------

// DIR/plan.json: what `run` resumes against and `report` reads (every world drawn, every rejection).
void write_plan(const fs::path& dir, const std::string& spec_file, const std::string& spec_text,
                const floe::world::CampaignSpec& spec, const std::string& base_text, std::uint64_t seed, int runs,
                const std::vector<std::string>& sets, const std::vector<floe::world::CampaignWorld>& worlds,
                const std::vector<Mission>& missions) {
  floe::core::JsonWriter w(true);
  w.begin_object();
  w.field("spec", fs::absolute(spec_file).lexically_normal().string());
  w.field("spec_text", spec_text);
  w.field("base", fs::absolute(spec.base_config).lexically_normal().string());
  w.field("base_text", base_text);
  w.field("seed", std::to_string(seed));
  w.field("runs", runs);
  w.key("sets").begin_array();
  for (const auto& s : sets) w.value(s);
  w.end_array();
  w.key("planners").begin_array();
  for (const auto& p : spec.planners) w.value(p);
  w.end_array();
  w.key("near_miss").begin_object();
  w.field("ridge_value", spec.near_miss_ridge_value).field("clearance_m", spec.near_miss_clearance_m);
  w.end_object();
  std::map<std::string, long> by_rule;
  for (const auto& r : floe::world::kRejectionRules) by_rule[r] = 0;
  long rejected_attempts = 0, rejected_runs = 0;
  for (const auto& wd : worlds) {
    rejected_attempts += static_cast<long>(wd.rejections.size());
    rejected_runs += wd.accepted ? 0 : 1;
    for (const auto& r : wd.rejections) ++by_rule[r.rule];
  }
  w.key("rejections").begin_object();
  w.field("attempts", rejected_attempts).field("runs_without_world", rejected_runs);
  w.key("by_rule").begin_object();
  for (const auto& [k, v] : by_rule) w.field(k, v);
  w.end_object();
  w.end_object();
  int max_ridges = 0, max_blobs = 0;
  for (const auto& wd : worlds) {
    max_ridges = std::max(max_ridges, static_cast<int>(wd.world.ridges.size()));
    max_blobs = std::max(max_blobs, static_cast<int>(wd.world.chla_blobs.size()));
  }
  w.field("max_ridges", max_ridges).field("max_blobs", max_blobs);
  w.key("worlds").begin_array();
  for (const auto& wd : worlds) {
    w.begin_object();
    w.field("index", wd.index).field("accepted", wd.accepted).field("attempt", wd.attempt);
    w.field("seed", static_cast<std::int64_t>(wd.run_seed));
    w.key("rejections").begin_array();
    for (const auto& r : wd.rejections) {
      w.begin_object();
      w.field("attempt", r.attempt).field("rule", r.rule).field("detail", r.detail);
      w.end_object();
    }
    w.end_array();
    w.key("parameters").begin_object();
    for (const auto& [k, v] : floe::world::world_parameters(wd, max_ridges, max_blobs)) w.field(k, v);
    w.end_object();
    w.end_object();
  }
  w.end_array();
  w.key("missions").begin_array();
  for (const auto& m : missions) {
    w.begin_object();
    w.field("id", m.id).field("index", m.index).field("planner", m.planner);
    w.end_object();
  }
  w.end_array();
  w.end_object();
  write_text(dir / "plan.json", w.str() + "\n");
}


const char* kRunUsage =
    "floe campaign run SPEC.yaml --out DIR [--runs N] [--seed S] [--jobs J] [--engine parallel|slurm] "
    "[--set key.path=value ...] [--timeout SEC] [--retries K] [--sshloginfile FILE] [--slurm-arg ARG ...] "
    "[--no-wait] [--draw-only] [--quiet]";

int run_campaign(const std::vector<std::string>& argv) {
  floe::core::Args args(argv, kRunUsage);
  if (args.help_requested()) {
    std::cout << "usage: " << args.usage() << "\n\n"
              << "Draws the worlds of SPEC.yaml (config/campaigns/, include/floe/world/campaign.hpp) for run indices\n"
              << "0..N-1 from the campaign seed S, writes each mission's complete config to\n"
              << "DIR/runs/NNNN-<planner>/config.yaml, then flies the missions that are missing or did not\n"
              << "complete: each one `floe launch` in its own network namespace (scripts/netns-run).\n"
              << "On an existing DIR it resumes: missions whose run.json says 'completed' are kept.\n\n"
              << "  --runs N, --seed S     default: the spec's runs and seed\n"
              << "  --set k=v              applied to every mission's config (baked into its config.yaml)\n"
              << "  --jobs J               missions at once (default 1; parallel -j, Slurm array %J)\n"
              << "  --engine E             parallel (GNU parallel, default) or slurm (a job array per\n"
              << "                         MaxArraySize chunk; results land in DIR as tasks end)\n"
              << "  --timeout SEC          per mission (default: the spec's engine.timeout_s)\n"
              << "  --retries K            parallel: run a failing mission up to K more times\n"
              << "  --sshloginfile FILE    parallel: also run on these hosts (same paths on every host)\n"
              << "  --slurm-arg ARG        extra sbatch argument (repeatable), e.g. --slurm-arg=--partition=cpu\n"
              << "  --no-wait              slurm: submit and return (floe campaign status DIR)\n"
              << "  --draw-only            draw and write the configs, run nothing\n"
              << "Exit 0 when every mission completed, 1 otherwise, 2 on bad input (nothing started).\n"
              << "Then: floe campaign status DIR, floe campaign report DIR.\n";
    return 0;
  }
  const auto out = args.option("--out");
  const auto runs_opt = args.option("--runs");
  const auto seed_opt = args.option("--seed");
  EngineOptions eo;
  eo.jobs = args.integer("--jobs", 1);
  eo.engine = args.option("--engine").value_or("parallel");
  const auto timeout_opt = args.option("--timeout");
  const auto retries_opt = args.option("--retries");
  eo.sshloginfile = args.option("--sshloginfile").value_or("");
  eo.slurm_args = args.options("--slurm-arg");
  eo.wait = !args.flag("--no-wait");
  eo.quiet = args.flag("--quiet");
  const bool draw_only = args.flag("--draw-only");
  // Every mission flies with the planners' box margin (planner.box_margin:
  // auto, runtime/planner_link.hpp) unless a --set gives one: the base's own
  // value (the paper's config flies without) is for its single mission.
  // The same for the lawnmower's escape rule (planning/lawnmower.hpp), which
  // relies on that margin.
  auto sets = args.options("--set");
  const auto given = [&sets](const std::string& key) {
    return std::any_of(sets.begin(), sets.end(), [&key](const std::string& s) { return s.rfind(key + "=", 0) == 0; });
  };
  if (!given("planner.lawnmower.escape")) sets.insert(sets.begin(), "planner.lawnmower.escape=true");
  if (!given("planner.box_margin")) sets.insert(sets.begin(), "planner.box_margin=auto");
  const std::string spec_file = args.positionals(1, 1)[0];
  if (!out) throw UsageError("--out: expected the campaign folder, got nothing");
  if (eo.engine != "parallel" && eo.engine != "slurm")
    throw UsageError("--engine: expected parallel or slurm, got '" + eo.engine + "'");
  if (eo.jobs < 1) throw UsageError("--jobs: expected an integer >= 1, got " + std::to_string(eo.jobs));
  if (!draw_only && eo.engine == "parallel" && !on_path("parallel"))
    throw UsageError("--engine parallel: expected GNU parallel on PATH, got none (Debian package 'parallel'; scripts/setup)");
  if (!draw_only && eo.engine == "slurm" && !on_path("sbatch"))
    throw UsageError("--engine slurm: expected sbatch on PATH, got none (Debian package 'slurm-wlm')");

  const floe::world::CampaignSpec spec = floe::world::load_campaign_spec(spec_file);
  int runs = spec.runs;
  if (runs_opt) {
    runs = std::atoi(runs_opt->c_str());
    if (runs < 1 || std::to_string(runs) != *runs_opt) throw UsageError("--runs: expected an integer >= 1, got '" + *runs_opt + "'");
  }
  std::uint64_t seed = spec.seed;
  if (seed_opt) {
    char* end = nullptr;
    seed = std::strtoull(seed_opt->c_str(), &end, 10);
    if (seed_opt->empty() || *end || (*seed_opt)[0] == '-') throw UsageError("--seed: expected an integer >= 0, got '" + *seed_opt + "'");
  }
  eo.timeout_s = spec.timeout_s;
  if (timeout_opt) {
    eo.timeout_s = std::atof(timeout_opt->c_str());
    if (!(eo.timeout_s >= 1)) throw UsageError("--timeout: expected seconds >= 1, got '" + *timeout_opt + "'");
  }
  eo.retries = retries_opt ? std::atoi(retries_opt->c_str()) : spec.retries;
  if (eo.retries < 0) throw UsageError("--retries: expected an integer >= 0, got '" + *retries_opt + "'");

  // A --set must not replace what the spec draws: the rules were checked on the drawn values.
  std::vector<std::string> drawn{"seed", "planner.kind"};
  if (spec.h0) drawn.push_back("world.ice.h0");
  if (spec.r0) drawn.push_back("world.ice.r0");
  if (spec.rr) drawn.push_back("world.ice.rr");
  if (spec.ridges) drawn.push_back("world.ridges");
  if (spec.chla) drawn.push_back("world.chla.blobs");
  if (spec.start_position) drawn.push_back("vehicle.initial.position");
  if (spec.start_heading_deg) drawn.push_back("vehicle.initial.attitude_deg");
  for (const auto& [key, d] : spec.sensors) drawn.push_back(key);
  for (const auto& s : sets) {
    const std::string key = s.substr(0, s.find('='));
    for (const auto& d : drawn)
      if (key == d || key.rfind(d + ".", 0) == 0 || d.rfind(key + ".", 0) == 0)
        throw UsageError("--set " + s + ": expected a key that " + spec_file + " does not draw, got one that sets '" + d +
                         "' (change the spec instead)");
  }
  const floe::world::CampaignBase base = floe::world::load_campaign_base(spec.base_config, sets);
  if ((spec.h0 || spec.r0 || spec.rr) && base.world.ice_source != floe::world::IceSource::Fractal)
    throw UsageError(spec_file + ": ice: expected a base config with world.ice.source fractal (" + spec.base_config +
                     "), got another source");
  const fs::path dir(*out);
  const std::string spec_text = read_text(spec_file);
  const std::string base_text = base.doc.dump();

  // The same campaign, or a new folder.
  if (fs::exists(dir / "plan.json")) {
    const YAML::Node old = YAML::LoadFile((dir / "plan.json").string());
    auto same = [&](const char* key, const std::string& v) { return old[key] && old[key].as<std::string>() == v; };
    std::string old_sets, new_sets;
    for (const auto& s : old["sets"]) old_sets += s.as<std::string>() + "\n";
    for (const auto& s : sets) new_sets += s + "\n";
    if (!same("spec_text", spec_text) || !same("base_text", base_text) || !same("seed", std::to_string(seed)) ||
        old_sets != new_sets)
      throw UsageError(dir.string() + ": expected the campaign folder of this spec, base config, seed and --set "
                       "(to resume) or a new folder, got a folder of another campaign");
  }

  // One `run` at a time on a folder (the lock goes with the process).
  fs::create_directories(dir);
  const int lock_fd = open((dir / "campaign.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd < 0 || flock(lock_fd, LOCK_EX | LOCK_NB) != 0)
    throw UsageError(dir.string() + ": expected a campaign folder no other `floe campaign run` is using, got one in use");

  // Missions of an earlier Slurm submission still queued or running would be run twice.
  if (const std::string ids = slurm_job_ids(dir); !draw_only && !ids.empty() && on_path("squeue")) {
    const auto [code, out] = capture({"squeue", "--noheader", "--array", "--jobs", ids, "--format", "%i"});
    if (code == 0 && out.find_first_not_of(" \n") != std::string::npos)
      throw UsageError(dir.string() + ": expected no queued Slurm task of this campaign, got some of jobs " + ids +
                       " (wait for them: floe campaign status " + dir.string() + ", or scancel them)");
  }

  // Draw every world (pure per index) and write the configs.
  std::vector<floe::world::CampaignWorld> worlds;
  std::vector<Mission> missions;
  for (int i = 0; i < runs; ++i) {
    worlds.push_back(floe::world::sample_world(spec, base, i, seed));
    if (!worlds.back().accepted) continue;
    for (const auto& p : spec.planners) missions.push_back({mission_id(i, p), i, p});
  }
  if (missions.empty()) throw UsageError(spec_file + ": every drawn world was rejected (see the rules in campaign.hpp)");

  fs::create_directories(dir / "runs");
  std::vector<std::string> todo;
  int done_before = 0;
  bool validated = false;
  for (const auto& m : missions) {
    const auto& w = worlds[static_cast<std::size_t>(m.index)];
    const std::string text = floe::world::campaign_run_config(spec, base, w, m.planner, sets);
    const fs::path run = dir / "runs" / m.id;
    fs::create_directories(run);
    const fs::path cfg = run / "config.yaml";
    if (fs::exists(cfg)) {
      const std::string have = floe::core::ConfigDocument::load_file(cfg.string()).dump();
      if (have != floe::core::ConfigDocument::from_string(text, "drawn").dump())
        throw UsageError(cfg.string() + ": expected the world this campaign draws for run " + std::to_string(m.index) +
                         ", got another config (edited, or another spec version)");
    }
    if (mission_state(run).completed) {
      ++done_before;
      continue;
    }
    write_text(cfg, "# floe campaign " + fs::absolute(spec_file).lexically_normal().string() + ", seed " +
                        std::to_string(seed) + ", run " + std::to_string(m.index) + " (world seed " +
                        std::to_string(w.run_seed) + "), " + m.planner + "\n# replay: floe launch " +
                        cfg.string() + "\n" + text + "\n");
    if (!validated) {  // the launch's own checks on one mission before anything starts
      std::ostringstream sink;
      auto* old = std::cout.rdbuf(sink.rdbuf());
      const int code = floe::runtime::check_config(cfg.string(), {}, "");
      std::cout.rdbuf(old);
      if (code != 0) return code;
      validated = true;
    }
    if (!draw_only)  // the engine starts it afresh; --draw-only keeps the failed results
      for (const char* f : {"run.json", "summary.json"}) fs::remove(run / f);
    todo.push_back(fs::absolute(run).lexically_normal().string());  // absolute: also valid on --sshloginfile hosts
  }

  write_plan(dir, spec_file, spec_text, spec, base_text, seed, runs, sets, worlds, missions);
  std::string jobs;
  for (const auto& t : todo) jobs += t + "\n";
  write_text(dir / "jobs.txt", jobs);

  long rejected = 0;
  for (const auto& wd : worlds) rejected += static_cast<long>(wd.rejections.size());
  std::cerr << "[campaign] " << runs << " worlds (" << rejected << " draws rejected), " << missions.size()
            << " missions: " << done_before << " already completed, " << todo.size() << " to run on " << eo.engine
            << " with " << eo.jobs << " job" << (eo.jobs > 1 ? "s" : "") << "\n";
  if (draw_only || todo.empty()) return 0;

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  if (eo.engine == "parallel")
    run_parallel(dir, missions, done_before, eo);
  else {
    run_slurm(dir, missions, static_cast<int>(todo.size()), done_before, eo);
    if (!eo.wait) return 0;
  }
  if (g_signal) return 128 + g_signal;
  const Counts c = count(dir, missions);
  std::cerr << "[campaign] " << c.completed << " of " << c.total << " missions completed"
            << (c.failed ? ", " + std::to_string(c.failed) + " failed" : std::string()) << "; floe campaign report " << dir.string()
            << "\n";
  return c.completed == c.total ? 0 : 1;
}

// ---- status ------------------------------------------------------------------

int run_status(const std::vector<std::string>& argv) {
  floe::core::Args args(argv, "floe campaign status DIR");
  if (args.help_requested()) {
    std::cout << "usage: " << args.usage() << "\n\nMissions of the campaign in DIR: completed, failed (run.json "
              << "says why), running (or\ninterrupted), pending; Slurm jobs still queued. Exit 0.\n";
    return 0;
  }
  const fs::path dir(args.positionals(1, 1)[0]);
  const auto missions = read_plan_missions(dir);
  const Counts c = count(dir, missions);
  std::cout << dir.string() << ": " << c.total << " missions: " << c.completed << " completed, " << c.failed
            << " failed, " << c.running << " running or interrupted, " << c.pending << " pending\n";
  for (const auto& m : missions) {
    const MissionState s = mission_state(dir / "runs" / m.id);
    if (s.finished && !s.completed) std::cout << "  failed  " << m.id << ": " << s.verdict << "\n";
  }
  if (const std::string ids = slurm_job_ids(dir); !ids.empty() && on_path("squeue")) {
    std::string line;
    const auto [code, out] = capture({"squeue", "--noheader", "--array", "--jobs", ids, "--format", "%T"});
    std::map<std::string, int> states;
    std::stringstream ss(out);
    while (code == 0 && std::getline(ss, line))
      if (!line.empty()) ++states[line];
    std::cout << "  slurm jobs " << ids << ":";
    if (states.empty()) std::cout << " none queued";
    for (const auto& [k, v] : states) std::cout << " " << v << " " << k;
    std::cout << "\n";
  }
  return 0;
}

// ---- report ------------------------------------------------------------------

// Scalar leaves of a JSON (YAML) tree as "a.b.c" -> text, in document order.
void flatten(const YAML::Node& n, const std::string& prefix, std::vector<std::pair<std::string, std::string>>& out) {
  if (n.IsMap()) {
    for (const auto& kv : n) {
      const std::string k = kv.first.as<std::string>();
      if (prefix.empty() && (k == "world" || k == "events")) continue;
      flatten(kv.second, prefix.empty() ? k : prefix + "." + k, out);
    }
  } else if (n.IsScalar()) {
    out.emplace_back(prefix, n.as<std::string>());
  } else if (n.IsNull()) {
    out.emplace_back(prefix, "");
  }
}

double to_double(const std::string& s) {
  if (s.empty()) return NAN;
  if (s == "true") return 1;
  if (s == "false") return 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  return end && *end == 0 ? v : NAN;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c);
  return o + "\"";
}

double quantile(std::vector<double> v, double q) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(pos));
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

struct Row {
  Mission m;
  std::uint64_t seed = 0;
  std::vector<std::pair<std::string, double>> params;
  MissionState state;
  std::map<std::string, std::string> summary;  // flattened
  bool has_summary = false;
  std::string klass;   // ok, near_miss, unsafe, failed, pending
  std::string why;
  double get(const std::string& k) const {
    const auto it = summary.find(k);
    return it == summary.end() ? NAN : to_double(it->second);
  }
};

const std::vector<std::string> kScience{"samples.mean_chla",
                                        "samples.max_chla",
                                        "samples.fraction_at_or_above_hotspot",
                                        "samples.time_to_first_hotspot_sample_s",
                                        "gp.rmse_hotspot_end",
                                        "gp.rmse_box_end",
                                        "tracking.rms_m"};

void write_rate(floe::core::JsonWriter& w, const std::string& name, long k, long n) {
  w.key(name).begin_object();
  w.field("runs", k).field("of", n);
  if (n > 0) {
    w.field("rate", static_cast<double>(k) / static_cast<double>(n));
    const auto ci = floe::world::wilson_interval95(k, n);
    w.field("wilson95", std::vector<double>{ci[0], ci[1]});
    w.field("upper95_clopper_pearson", floe::world::clopper_pearson_upper95(k, n));
  }
  w.end_object();
}

void write_group(floe::core::JsonWriter& w, const std::vector<const Row*>& rows) {
  long n = 0, completed = 0, failed = 0, coll = 0, warn = 0, box = 0, near = 0, pending = 0;
  for (const Row* r : rows) {
    if (r->klass == "pending") {
      ++pending;
      continue;
    }
    ++n;
    if (r->state.completed) ++completed;
    else ++failed;
    if (r->get("safety.collisions") > 0) ++coll;
    if (r->get("safety.clearance_warnings") > 0) ++warn;
    if (r->get("safety.box_exits") > 0) ++box;
    if (r->klass == "near_miss") ++near;
  }
  w.field("missions", n).field("completed", completed).field("pending", pending);
  w.key("rates").begin_object();
  write_rate(w, "collision", coll, n);
  write_rate(w, "clearance_warning", warn, n);
  write_rate(w, "box_exit", box, n);
  write_rate(w, "aborted", failed, n);
  write_rate(w, "near_miss", near, n);
  w.end_object();
  w.key("worst").begin_object();
  for (const auto& [key, lowest] : std::vector<std::pair<std::string, bool>>{{"safety.min_ice_clearance_m", true},
                                                                              {"safety.min_ridge_value", true},
                                                                              {"tracking.max_m", false},
                                                                              {"tracking.max_shallower_m", false},
                                                                              {"planners.stp.failures", false}}) {
    const Row* best = nullptr;
    for (const Row* r : rows) {
      const double v = r->get(key);
      if (!std::isfinite(v)) continue;
      if (!best || (lowest ? v < best->get(key) : v > best->get(key))) best = r;
    }
    if (!best) continue;
    w.key(key).begin_object();
    w.field("value", best->get(key)).field("mission", best->m.id);
    w.end_object();
  }
  w.end_object();
  w.key("science").begin_object();
  for (const auto& key : kScience) {
    std::vector<double> v;
    for (const Row* r : rows)
      if (r->has_summary) v.push_back(r->get(key));
    w.key(key).begin_object();
    w.field("median", quantile(v, 0.5)).field("p5", quantile(v, 0.05)).field("p95", quantile(v, 0.95));
    w.end_object();
  }
  w.end_object();
  std::vector<double> wall;
  double total = 0;
  for (const Row* r : rows)
    if (std::isfinite(r->state.wall_time_s)) wall.push_back(r->state.wall_time_s), total += r->state.wall_time_s;
  w.key("wall_time_s").begin_object();
  w.field("median", quantile(wall, 0.5)).field("max", quantile(wall, 1.0)).field("total", total);
  w.end_object();
}

int run_report(const std::vector<std::string>& argv) {
  floe::core::Args args(argv, "floe campaign report DIR [--no-figures]");
  if (args.help_requested()) {
    std::cout << "usage: " << args.usage() << "\n\n"
              << "Writes DIR/campaign.csv (one row per mission: index, planner, world seed and parameters, verdict,\n"
              << "wall time, class, then every scalar of its summary.json), DIR/campaign.json (counts, rates with\n"
              << "Wilson 95 % intervals and the exact Clopper-Pearson one-sided 95 % upper bound, worst cases,\n"
              << "science medians and 5th/95th percentiles, per planner and overall), DIR/failures.txt (every\n"
              << "failed, unsafe or near-miss mission with the command that replays it) and, with python3 and\n"
              << "matplotlib, DIR/figures/*.png (scripts/campaign-figures).\n"
              << "Classes: failed (the launch did not complete), unsafe (collision, clearance warning or box\n"
              << "exit), near_miss (min ridge value or min ice clearance below the spec's near_miss), ok.\n";
    return 0;
  }
  const bool figures = !args.flag("--no-figures");
  const fs::path dir(args.positionals(1, 1)[0]);
  if (!fs::exists(dir / "plan.json")) throw UsageError(dir.string() + ": expected a campaign folder with plan.json, got none");
  const YAML::Node plan = YAML::LoadFile((dir / "plan.json").string());
  const double nm_ridge = plan["near_miss"]["ridge_value"].as<double>();
  const double nm_clear = plan["near_miss"]["clearance_m"].as<double>();
  std::map<int, YAML::Node> worlds;
  for (const auto& wd : plan["worlds"]) worlds[wd["index"].as<int>()] = YAML::Node(wd);

  std::vector<Row> rows;
  std::vector<std::string> summary_cols;
  std::set<std::string> seen_cols;
  for (const auto& m : read_plan_missions(dir)) {
    Row r;
    r.m = m;
    const YAML::Node wd = worlds[m.index];
    r.seed = wd["seed"].as<std::uint64_t>();
    for (const auto& kv : wd["parameters"]) {
      const std::string v = kv.second.IsNull() ? "" : kv.second.as<std::string>();
      r.params.emplace_back(kv.first.as<std::string>(), to_double(v));
    }
    const fs::path run = dir / "runs" / m.id;
    r.state = mission_state(run);
    if (r.state.finished && fs::exists(run / "summary.json")) {
      try {
        std::vector<std::pair<std::string, std::string>> flat;
        flatten(YAML::LoadFile((run / "summary.json").string()), "", flat);
        for (const auto& [k, v] : flat) {
          r.summary[k] = v;
          if (seen_cols.insert(k).second) summary_cols.push_back(k);
        }
        r.has_summary = true;
      } catch (const std::exception& e) {
        std::cerr << "[campaign] " << (run / "summary.json").string() << ": unreadable (" << e.what() << ")\n";
      }
    }
    if (!r.state.finished) {
      r.klass = "pending";
      r.why = r.state.verdict.empty() ? "not run" : "running or interrupted";
    } else if (!r.state.completed) {
      r.klass = "failed";
      r.why = r.state.verdict;
    } else if (!r.has_summary) {
      r.klass = "failed";
      r.why = "no summary.json";
    } else {
      std::string why;
      auto add = [&](const std::string& s) { why += (why.empty() ? "" : ", ") + s; };
      if (r.get("safety.collisions") > 0) add(num(r.get("safety.collisions")) + " collisions");
      if (r.get("safety.clearance_warnings") > 0) add(num(r.get("safety.clearance_warnings")) + " clearance warnings");
      if (r.get("safety.box_exits") > 0) add(num(r.get("safety.box_exits")) + " box exits");
      if (!why.empty()) {
        r.klass = "unsafe";
      } else {
        if (r.get("safety.min_ridge_value") < nm_ridge) add("min ridge value " + num(r.get("safety.min_ridge_value")));
        if (r.get("safety.min_ice_clearance_m") < nm_clear)
          add("min ice clearance " + num(r.get("safety.min_ice_clearance_m")) + " m");
        r.klass = why.empty() ? "ok" : "near_miss";
      }
      r.why = why;
    }
    rows.push_back(std::move(r));
  }

  // campaign.csv
  {
    std::ostringstream csv;
    csv << "mission,index,planner,seed,class,verdict,wall_time_s";
    if (!rows.empty())
      for (const auto& p : rows.front().params) csv << "," << p.first;
    for (const auto& c : summary_cols) csv << "," << c;
    csv << "\n";
    for (const auto& r : rows) {
      csv << r.m.id << "," << r.m.index << "," << r.m.planner << "," << r.seed << "," << r.klass << ","
          << csv_field(r.state.verdict) << "," << num(r.state.wall_time_s);
      for (const auto& p : r.params) csv << "," << num(p.second);
      for (const auto& c : summary_cols) {
        const auto it = r.summary.find(c);
        csv << "," << (it == r.summary.end() ? "" : csv_field(it->second));
      }
      csv << "\n";
    }
    write_text(dir / "campaign.csv", csv.str());
  }

  // failures.txt: one replay command per failed, unsafe or near-miss mission.
  std::ostringstream fails;
  long listed = 0;
  for (const auto& r : rows) {
    if (r.klass != "failed" && r.klass != "unsafe" && r.klass != "near_miss") continue;
    ++listed;
    const fs::path cfg = fs::absolute(dir / "runs" / r.m.id / "config.yaml").lexically_normal();
    fails << r.m.id << "  " << r.klass << ": " << r.why << "\n  " << netns_run() << " " << self_exe() << " launch "
          << cfg.string() << " --out replay-" << r.m.id << "\n";
  }
  write_text(dir / "failures.txt", fails.str());

  // campaign.json
  {
    floe::core::JsonWriter w(true);
    w.begin_object();
    w.field("spec", plan["spec"].as<std::string>());
    w.field("seed", plan["seed"].as<std::string>());
    w.field("runs", plan["runs"].as<long>());
    w.field("interval_method",
            std::string("rates: Wilson score interval, two-sided 95 %; upper95_clopper_pearson: exact one-sided 95 % bound"));
    w.key("near_miss").begin_object();
    w.field("ridge_value_below", nm_ridge).field("ice_clearance_below_m", nm_clear);
    w.end_object();
    long accepted = 0;
    for (const auto& [i, wd] : worlds) accepted += wd["accepted"].as<bool>() ? 1 : 0;
    w.key("worlds").begin_object();
    w.field("drawn", static_cast<long>(worlds.size())).field("accepted", accepted);
    w.field("rejected_draws", plan["rejections"]["attempts"].as<long>());
    w.key("rejected_by_rule").begin_object();
    for (const auto& kv : plan["rejections"]["by_rule"]) w.field(kv.first.as<std::string>(), kv.second.as<long>());
    w.end_object();
    w.field("runs_without_world", plan["rejections"]["runs_without_world"].as<long>());
    w.end_object();
    std::map<std::string, long> classes;
    for (const auto& r : rows) ++classes[r.klass];
    w.key("classes").begin_object();
    for (const auto& [k, v] : classes) w.field(k, v);
    w.end_object();
    std::vector<const Row*> all;
    std::map<std::string, std::vector<const Row*>> by_planner;
    for (const auto& r : rows) all.push_back(&r), by_planner[r.m.planner].push_back(&r);
    w.key("all").begin_object();
    write_group(w, all);
    w.end_object();
    w.key("planners").begin_object();
    for (const auto& [p, v] : by_planner) {
      w.key(p).begin_object();
      write_group(w, v);
      w.end_object();
    }
    w.end_object();
    w.field("listed_in_failures_txt", listed);
    w.end_object();
    write_text(dir / "campaign.json", w.str() + "\n");
  }
  std::cout << "[campaign] " << rows.size() << " missions: ";
  bool first = true;
  for (const auto& c : {"ok", "near_miss", "unsafe", "failed", "pending"}) {
    long n = 0;
    for (const auto& r : rows) n += r.klass == c;
    std::cout << (first ? "" : ", ") << n << " " << c;
    first = false;
  }
  std::cout << "; " << (dir / "campaign.csv").string() << ", campaign.json, failures.txt\n";
  if (listed) std::cout << "failed, unsafe and near-miss missions, each with its replay command:\n" << fails.str();

  if (figures) {
    const std::string py = FLOE_PYTHON;
    const auto [code, out] = capture({py, "-c", "import matplotlib"});
    if (py.empty() || code != 0)
      std::cerr << "[campaign] no figures: python3 with matplotlib is missing\n";
    else {
      const auto [fc, fout] = capture({py, FLOE_CAMPAIGN_FIGURES, dir.string()});
      std::cout << fout;
      if (fc != 0) std::cerr << "[campaign] the figures failed (exit " << fc << ")\n";
    }
  }
  return 0;
}

int run_campaign_command(const std::vector<std::string>& argv) {
  const std::string usage =
      "usage: floe campaign run|status|report ...   (floe campaign <verb> --help)\n"
      "  run SPEC.yaml --out DIR ...   draw the worlds and fly them (GNU parallel or Slurm), resumable\n"
      "  status DIR                    missions completed / failed / running / pending\n"
      "  report DIR                    campaign.csv, campaign.json, failures.txt, figures\n";
  if (argv.empty() || argv[0] == "--help" || argv[0] == "-h") {
    (argv.empty() ? std::cerr : std::cout) << usage;
    return argv.empty() ? floe::core::kExitUsage : 0;
  }
  const std::vector<std::string> rest(argv.begin() + 1, argv.end());
  if (argv[0] == "run") return run_campaign(rest);
  if (argv[0] == "status") return run_status(rest);
  if (argv[0] == "report") return run_report(rest);
  throw UsageError("expected run, status or report, got '" + argv[0] + "'");
}

}  // namespace

FLOE_COMMAND("campaign", "randomized worlds on GNU parallel or Slurm: run, status, report", run_campaign_command);
