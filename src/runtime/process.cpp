#include "floe/runtime/process.hpp"

#include <floe_msgs/mission_event_t.hpp>
#include <floe_msgs/process_status_t.hpp>
#include <floe_msgs/tick_done_t.hpp>
#include <floe_msgs/tick_t.hpp>
#include <sys/select.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "floe/core/args.hpp"

namespace floe::runtime {

namespace {

volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void on_stop_signal(int sig) { g_stop_signal = sig; }

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a blocking select() returns EINTR at once
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool stop_signalled() { return g_stop_signal != 0; }

std::int64_t system_now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

// ---- lockstep bookkeeping --------------------------------------------------

struct Process::Lockstep {
  // participant side
  bool have_tick = false;
  floe_msgs::tick_t tick{};
  std::int64_t last_done_seq = -1;
  std::int64_t last_done_next_due = kNever;
  bool resend_done = false;
  std::int64_t realtime_epoch_us = 0;
  // master side
  std::map<std::string, std::int64_t> done_seq;      // participant -> highest seq answered
  std::map<std::string, std::int64_t> next_due;      // participant -> its next due time
  std::set<std::string> ready;                       // participants seen READY/RUNNING
  std::set<std::string> failed;                      // participants that reported FAILED
};

// ---- ProcessContext --------------------------------------------------------

ProcessContext::ProcessContext(floe::core::ConfigDocument document, std::string name, std::shared_ptr<lcm::LCM> lcm)
    : document_(std::move(document)), run_(load_run_config(document_)), name_(std::move(name)), lcm_(std::move(lcm)) {}

// ---- Process -----------------------------------------------------------------

Process::Process(const ProcessContext& context)
    : name_(context.name()),
      document_(context.document()),
      run_(context.run()),
      lcm_(context.lcm_ptr()),
      wall_start_(std::chrono::steady_clock::now()),
      lockstep_(std::make_unique<Lockstep>()) {
  publishes<floe_msgs::process_status_t>(kStatusChannel);
  publishes<floe_msgs::mission_event_t>(kEventChannel);
}

Process::~Process() {
  for (auto* s : lcm_subscriptions_) lcm_->unsubscribe(s);
}

floe::core::ConfigReader Process::section() const { return document_.optional_section(name_); }

bool Process::is_master() const { return run_.clock.master == name_; }

void Process::add_task(const std::string& name, double rate_hz, std::int64_t period_us,
                       std::function<void(std::int64_t)> fn) {
  tasks_.push_back(Task{name, PeriodicSchedule(period_us), std::move(fn)});
  TaskStats s;
  s.name = name;
  s.rate_hz = rate_hz;
  stats_.push_back(s);
}

void Process::add_task_from_config(floe::core::ConfigReader& r, const std::string& key, double default_rate_hz,
                                   const std::string& name, std::function<void(std::int64_t)> fn) {
  double rate = default_rate_hz;
  const std::int64_t period = read_rate(r, key, rate, run_.clock);
  add_task(name, rate, period, std::move(fn));
}

void Process::warn(const std::string& text) {
  ++warnings_;
  last_warning_ = text;
  std::cerr << name_ << ": warning: " << text << std::endl;
}

void Process::publish_event(std::int8_t kind, std::int8_t severity, const std::string& text, double value,
                            const double* position, int ridge) {
  floe_msgs::mission_event_t e{};
  e.utime = now_;
  e.seq = event_seq_++;
  e.source = name_;
  e.kind = kind;
  e.severity = severity;
  e.ridge = ridge;
  for (int i = 0; i < 3; ++i) e.position[i] = position ? position[i] : 0.0;
  e.value = value;
  e.text = text;
  publish(kEventChannel, e);
}

void Process::request_stop(const std::string& reason) {
  stop_requested_ = true;
  stop_reason_ = reason;
}

std::string Process::interface_text() const {
  std::ostringstream out;
  out << name_ << " publishes:\n";
  for (const auto& p : publications_) out << "  " << p.channel << "  " << p.type << "\n";
  out << name_ << " subscribes:\n";
  for (const auto& s : subscriptions_) out << "  " << s.channel << "  " << s.type << "\n";
  out << name_ << " tasks:\n";
  for (const auto& t : stats_) out << "  " << t.name << "  " << t.rate_hz << " Hz\n";
  return out.str();
}

void Process::enqueue(std::int64_t utime, const std::string& channel, std::function<void()> deliver) {
  pending_.push_back(Pending{utime, channel, arrivals_++, std::move(deliver)});
}

void Process::deliver_before(std::int64_t utime, bool everything) {
  if (pending_.empty()) return;
  std::vector<Pending> now, later;
  for (auto& p : pending_) (everything || p.utime < utime ? now : later).push_back(std::move(p));
  pending_ = std::move(later);
  std::sort(now.begin(), now.end(), [](const Pending& a, const Pending& b) {
    if (a.utime != b.utime) return a.utime < b.utime;
    if (a.channel != b.channel) return a.channel < b.channel;
    return a.arrival < b.arrival;
  });
  for (auto& p : now) p.deliver();
}

void Process::run_due_tasks(std::int64_t utime) {
  now_ = utime;
  for (std::size_t i = 0; i < tasks_.size(); ++i) {
    Task& task = tasks_[i];
    if (!task.schedule.due(utime)) continue;
    const auto t0 = std::chrono::steady_clock::now();
    task.fn(utime);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    task.schedule.mark_run(utime);
    TaskStats& s = stats_[i];
    ++s.runs;
    s.last_duration_s = dt;
    s.max_duration_s = std::max(s.max_duration_s, dt);
    if (!lockstep()) {
      // Realtime: did the run end after this task's next deadline?
      const double end_mission_s = utime_to_seconds(utime) + dt * run_.clock.time_warp;
      if (end_mission_s > utime_to_seconds(task.schedule.next_due())) ++s.overruns;
    }
  }
}

std::int64_t Process::next_due() const {
  std::int64_t next = kNever;
  for (const auto& t : tasks_) next = std::min(next, t.schedule.next_due());
  return next;
}

std::int64_t Process::step_to(std::int64_t utime) {
  deliver_before(utime, false);
  run_due_tasks(utime);
  return next_due();
}

double Process::wall_seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
}

void Process::publish_status(std::int8_t state, const std::string& error) {
  state_ = state;
  floe_msgs::process_status_t s{};
  s.utime = now_;
  s.name = name_;
  s.pid = static_cast<std::int32_t>(::getpid());
  s.state = state;
  s.wall_time_s = wall_seconds();
  s.ticks = ticks_;
  s.num_tasks = static_cast<std::int32_t>(stats_.size());
  for (const auto& t : stats_) {
    s.task_name.push_back(t.name);
    s.task_rate_hz.push_back(t.rate_hz);
    s.task_runs.push_back(t.runs);
    s.task_last_duration_s.push_back(t.last_duration_s);
    s.task_max_duration_s.push_back(t.max_duration_s);
    s.task_overruns.push_back(t.overruns);
  }
  s.num_warnings = static_cast<std::int32_t>(warnings_);
  s.last_warning = last_warning_;
  s.error = error;
  publish(kStatusChannel, s);
  last_status_wall_ = wall_seconds();
}

void Process::maybe_publish_status() {
  if (wall_seconds() - last_status_wall_ >= 1.0) publish_status(state_);
}

bool Process::handle_mail(double timeout_s) {
  const int fd = lcm_->getFileno();
  fd_set fds;
  FD_ZERO(&fds);
  FD_SET(fd, &fds);
  timeval tv{};
  timeout_s = std::max(0.0, timeout_s);
  tv.tv_sec = static_cast<long>(timeout_s);
  tv.tv_usec = static_cast<long>((timeout_s - static_cast<double>(tv.tv_sec)) * 1e6);
  const int r = ::select(fd + 1, &fds, nullptr, nullptr, &tv);
  if (r > 0 && FD_ISSET(fd, &fds)) {
    lcm_->handle();
    return true;
  }
  return false;
}

int Process::finish(int code, bool normal_end, const std::string& error) {
  try {
    on_finish(normal_end);
  } catch (const std::exception& e) {
    std::cerr << name_ << ": error while finishing: " << e.what() << std::endl;
    if (code == 0) code = 1;
  }
  publish_status(code != 0      ? floe_msgs::process_status_t::FAILED
                 : normal_end ? floe_msgs::process_status_t::FINISHED
                              : floe_msgs::process_status_t::STOPPED,
                 error);
  if (!error.empty()) std::cerr << name_ << ": error: " << error << std::endl;
  return code;
}

int Process::run() {
  install_signal_handlers();
  // Raw (undelayed) handlers for the clock protocol.
  struct ClockHandlers {
    Process* self;
    void on_tick(const lcm::ReceiveBuffer*, const std::string&, const floe_msgs::tick_t* t) {
      auto& ls = *self->lockstep_;
      if (!ls.have_tick || t->seq >= ls.tick.seq) {
        ls.tick = *t;
        ls.have_tick = true;
      }
      if (t->seq == ls.last_done_seq) ls.resend_done = true;
      if (t->realtime_epoch_us != 0) ls.realtime_epoch_us = t->realtime_epoch_us;
    }
    void on_done(const lcm::ReceiveBuffer*, const std::string&, const floe_msgs::tick_done_t* d) {
      auto& ls = *self->lockstep_;
      auto it = ls.done_seq.find(d->name);
      if (it == ls.done_seq.end() || d->seq > it->second) {
        ls.done_seq[d->name] = d->seq;
        ls.next_due[d->name] = d->next_due_utime;
      }
    }
    void on_status(const lcm::ReceiveBuffer*, const std::string&, const floe_msgs::process_status_t* s) {
      auto& ls = *self->lockstep_;
      if (s->state == floe_msgs::process_status_t::READY || s->state == floe_msgs::process_status_t::RUNNING)
        ls.ready.insert(s->name);
      if (s->state == floe_msgs::process_status_t::FAILED) ls.failed.insert(s->name);
    }
  } handlers{this};
  std::vector<lcm::Subscription*> clock_subs;
  if (is_master()) {
    clock_subs.push_back(lcm_->subscribe(kTickDoneChannel, &ClockHandlers::on_done, &handlers));
    clock_subs.push_back(lcm_->subscribe(kStatusChannel, &ClockHandlers::on_status, &handlers));
  } else {
    clock_subs.push_back(lcm_->subscribe(kTickChannel, &ClockHandlers::on_tick, &handlers));
  }
  for (auto* s : clock_subs) s->setQueueCapacity(0);

  int code = 0;
  try {
    publish_status(floe_msgs::process_status_t::READY);
    on_ready();
    if (!lockstep())
      code = run_realtime();
    else if (is_master())
      code = run_lockstep_master();
    else
      code = run_lockstep_participant();
  } catch (const std::exception& e) {
    for (auto* s : clock_subs) lcm_->unsubscribe(s);
    return finish(1, false, e.what());
  }
  for (auto* s : clock_subs) lcm_->unsubscribe(s);
  return code;
}

bool Process::wait_for_participants_ready() {
  const auto participants = run_.participants();
  const double deadline = wall_seconds() + run_.clock.startup_timeout_s;
  while (true) {
    bool all = true;
    for (const auto& p : participants) all = all && lockstep_->ready.count(p);
    if (all) return true;
    if (stop_signalled()) return false;
    if (wall_seconds() > deadline) {
      std::string missing;
      for (const auto& p : participants)
        if (!lockstep_->ready.count(p)) missing += (missing.empty() ? "" : ", ") + p;
      throw std::runtime_error("participants not ready after " + std::to_string(run_.clock.startup_timeout_s) +
                               " s: " + missing);
    }
    handle_mail(0.05);
    maybe_publish_status();
  }
}

int Process::run_lockstep_master() {
  const auto participants = run_.participants();
  if (!wait_for_participants_ready()) return finish(0, false, "");
  publish_status(floe_msgs::process_status_t::RUNNING);
  const ClockConfig& clock = run_.clock;
  const std::int64_t tick = clock.tick_us();
  const std::int64_t end = clock.end_utime();
  std::int64_t t = 0;
  for (std::int64_t seq = 0;; ++seq) {
    deliver_before(t, false);
    run_due_tasks(t);
    const bool final_tick = t >= end || stop_requested_ || stop_signalled();
    floe_msgs::tick_t msg{};
    msg.utime = t;
    msg.seq = seq;
    msg.final_tick = final_tick;
    msg.realtime_epoch_us = 0;
    publish(kTickChannel, msg);
    double sent_at = wall_seconds();
    const double first_sent = sent_at;
    while (true) {
      bool all = true;
      for (const auto& p : participants) {
        auto it = lockstep_->done_seq.find(p);
        all = all && it != lockstep_->done_seq.end() && it->second >= seq;
      }
      if (all) break;
      for (const auto& p : participants)
        if (lockstep_->failed.count(p)) throw std::runtime_error("lockstep participant '" + p + "' failed");
      const double now_wall = wall_seconds();
      if (now_wall - first_sent > clock.barrier_timeout_s) {
        std::string missing;
        for (const auto& p : participants) {
          auto it = lockstep_->done_seq.find(p);
          if (it == lockstep_->done_seq.end() || it->second < seq) missing += (missing.empty() ? "" : ", ") + p;
        }
        throw std::runtime_error("lockstep participant(s) silent for " + std::to_string(clock.barrier_timeout_s) +
                                 " s at tick " + std::to_string(seq) + ": " + missing);
      }
      if (now_wall - sent_at > clock.retry_interval_s) {
        publish(kTickChannel, msg);  // re-request: a lost tick or tick_done
        sent_at = now_wall;
      }
      handle_mail(clock.retry_interval_s);
      maybe_publish_status();
    }
    ++ticks_;
    maybe_publish_status();
    if (final_tick) break;
    std::int64_t next = t + tick;
    if (clock.event_driven) {
      next = next_due();
      for (const auto& p : participants) next = std::min(next, lockstep_->next_due[p]);
      next = std::max(next, t + tick);
      next = ((next + tick - 1) / tick) * tick;  // stay on the tick grid
    }
    t = std::min(next, end);
  }
  now_ = t;
  // Deliver what the last tick produced, so on_finish sees everything.
  deliver_before(0, true);
  const bool signalled = stop_signalled();
  if (!signalled)
    publish_event(floe_msgs::mission_event_t::END_OF_MISSION, floe_msgs::mission_event_t::SEV_INFO,
                  (stop_requested_ ? "mission ended early: " + stop_reason_ : std::string("end of mission")) + " at " +
                      std::to_string(utime_to_seconds(t)) + " s");
  return finish(0, !signalled, "");
}

int Process::run_lockstep_participant() {
  const ClockConfig& clock = run_.clock;
  auto& ls = *lockstep_;
  double last_tick_wall = wall_seconds();
  double startup_deadline = wall_seconds() + clock.startup_timeout_s + clock.barrier_timeout_s;
  bool running = false;
  while (true) {
    if (stop_signalled()) return finish(0, false, "");
    handle_mail(clock.retry_interval_s);
    if (ls.have_tick && ls.tick.seq > ls.last_done_seq) {
      if (!running) {
        publish_status(floe_msgs::process_status_t::RUNNING);
        running = true;
      }
      const floe_msgs::tick_t tick = ls.tick;
      deliver_before(tick.utime, false);
      run_due_tasks(tick.utime);
      ++ticks_;
      floe_msgs::tick_done_t done{};
      done.utime = tick.utime;
      done.seq = tick.seq;
      done.name = name_;
      done.next_due_utime = next_due();
      publish(kTickDoneChannel, done);
      ls.last_done_seq = tick.seq;
      ls.last_done_next_due = done.next_due_utime;
      last_tick_wall = wall_seconds();
      if (tick.final_tick) {
        deliver_before(0, true);
        return finish(0, true, "");
      }
    }
    if (ls.resend_done) {
      // The master re-requested a tick we already answered: answer again.
      ls.resend_done = false;
      floe_msgs::tick_done_t done{};
      done.utime = ls.tick.utime;
      done.seq = ls.last_done_seq;
      done.name = name_;
      done.next_due_utime = ls.last_done_next_due;
      publish(kTickDoneChannel, done);
      last_tick_wall = wall_seconds();
    }
    const double now_wall = wall_seconds();
    if (!running && now_wall > startup_deadline)
      throw std::runtime_error("no tick from the time master '" + clock.master + "' within " +
                               std::to_string(clock.startup_timeout_s + clock.barrier_timeout_s) + " s");
    if (running && now_wall - last_tick_wall > clock.barrier_timeout_s)
      throw std::runtime_error("no tick from the time master '" + clock.master + "' for " +
                               std::to_string(clock.barrier_timeout_s) + " s");
    maybe_publish_status();
  }
}

int Process::run_realtime() {
  const ClockConfig& clock = run_.clock;
  auto& ls = *lockstep_;
  const bool has_master = run_.find(clock.master) != nullptr;
  std::int64_t epoch = 0;
  std::int64_t beacon_seq = 0;
  if (is_master() || !has_master) {
    if (is_master() && !wait_for_participants_ready()) return finish(0, false, "");
    epoch = system_now_us();
  } else {
    const double deadline = wall_seconds() + clock.startup_timeout_s + clock.barrier_timeout_s;
    while (ls.realtime_epoch_us == 0) {
      if (stop_signalled()) return finish(0, false, "");
      if (wall_seconds() > deadline)
        throw std::runtime_error("no clock epoch from the time master '" + clock.master + "'");
      handle_mail(0.05);
      maybe_publish_status();
    }
    epoch = ls.realtime_epoch_us;
  }
  publish_status(floe_msgs::process_status_t::RUNNING);
  const std::int64_t end = clock.end_utime();
  double last_beacon_wall = -1e9;
  auto mission_now = [&]() {
    const double elapsed_us = static_cast<double>(system_now_us() - epoch) * clock.time_warp;
    return std::max<std::int64_t>(0, static_cast<std::int64_t>(elapsed_us));
  };
  while (true) {
    if (stop_signalled() || stop_requested_) return finish(0, false, "");
    std::int64_t t = std::min(mission_now(), end);
    if (is_master() && wall_seconds() - last_beacon_wall >= 0.5) {
      floe_msgs::tick_t beacon{};
      beacon.utime = t;
      beacon.seq = beacon_seq++;
      beacon.final_tick = t >= end;
      beacon.realtime_epoch_us = epoch;
      publish(kTickChannel, beacon);
      last_beacon_wall = wall_seconds();
    }
    deliver_before(0, true);
    run_due_tasks(t);
    ++ticks_;
    if (t >= end && is_master()) {
      floe_msgs::tick_t last{};
      last.utime = t;
      last.seq = beacon_seq++;
      last.final_tick = true;
      last.realtime_epoch_us = epoch;
      publish(kTickChannel, last);
    }
    if (t >= end || (ls.have_tick && ls.tick.final_tick)) break;
    // Sleep on the bus until the next deadline (in wall time).
    const std::int64_t next = std::min(next_due(), end);
    const double wait_s = static_cast<double>(next - mission_now()) * 1e-6 / clock.time_warp;
    const double capped = std::min(wait_s, 0.2);
    if (capped > 0) handle_mail(capped);
    while (handle_mail(0.0)) {
    }
    maybe_publish_status();
  }
  deliver_before(0, true);
  if (is_master())
    publish_event(floe_msgs::mission_event_t::END_OF_MISSION, floe_msgs::mission_event_t::SEV_INFO,
                  "end of mission at " + std::to_string(utime_to_seconds(now_)) + " s");
  return finish(0, true, "");
}

double wall_clock_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// ---- process_main ------------------------------------------------------------

int process_main(int argc, char** argv, const std::string& program, const std::string& description,
                 const ProcessFactory& factory) {
  const std::string usage = program +
                            " --config FILE.yaml --name SECTION [--set key.path=value ...] [--lcm-url URL] "
                            "[--check] [--interface] [--help]";
  try {
    floe::core::Args args(std::vector<std::string>(argv + 1, argv + argc), usage);
    if (args.help_requested()) {
      std::cout << "usage: " << usage << "\n\n" << description << "\n\n"
                << "  --config FILE     the run's YAML file\n"
                << "  --name SECTION    this process's name: its block in the file and its name on the bus\n"
                << "  --set k.p=v       override a config value (repeatable)\n"
                << "  --lcm-url URL     override lcm_url\n"
                << "  --check           validate the configuration and exit (0 when valid, 2 otherwise)\n"
                << "  --interface       print the channels published and subscribed, and the tasks\n";
      return 0;
    }
    const auto config = args.option("--config");
    const auto name = args.option("--name");
    const auto sets = args.options("--set");
    const auto url = args.option("--lcm-url");
    const bool check = args.flag("--check");
    const bool interface = args.flag("--interface");
    args.positionals(0, 0);
    if (!config) throw floe::core::UsageError("--config: expected a file, got nothing\nusage: " + usage);
    if (!name) throw floe::core::UsageError("--name: expected a section name, got nothing\nusage: " + usage);
    auto doc = floe::core::ConfigDocument::load_file(*config);
    for (const auto& s : sets) doc.apply_override(s);
    const RunConfig rc = load_run_config(doc);
    const std::string lcm_url = (check || interface) ? std::string("memq://") : url.value_or(rc.lcm_url);
    auto lcm = std::make_shared<lcm::LCM>(lcm_url);
    if (!lcm->good()) {
      std::cerr << program << ": " << *config << ": lcm_url: expected a working LCM URL, got '" << lcm_url << "'\n";
      return floe::core::kExitUsage;
    }
    ProcessContext ctx(doc, *name, lcm);
    std::unique_ptr<Process> process = factory(ctx);
    if (check) {
      std::cout << program << ": " << *name << ": configuration ok; reads:";
      for (const auto& s : doc.used_sections()) std::cout << " " << s;
      std::cout << "\n";
      return 0;
    }
    if (interface) {
      std::cout << process->interface_text();
      return 0;
    }
    return process->run();
  } catch (const floe::core::InputError& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return floe::core::kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << program << ": error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace floe::runtime
