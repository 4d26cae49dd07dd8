#include "floe/runtime/launcher.hpp"

#include <fcntl.h>
#include <floe_msgs/mission_event_t.hpp>
#include <floe_msgs/process_status_t.hpp>
#include <floe_msgs/resend_request_t.hpp>
#include <floe_msgs/resend_t.hpp>
#include <floe_msgs/tick_t.hpp>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <atomic>
#include <thread>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "floe/core/config.hpp"
#include "floe/core/json.hpp"
#include "floe/runtime/process.hpp"
#include "floe/runtime/run_config.hpp"
#include "floe/runtime/supervision.hpp"

namespace fs = std::filesystem;

namespace floe::runtime {

namespace {

volatile sig_atomic_t g_launcher_signal = 0;
extern "C" void on_launcher_signal(int sig) { g_launcher_signal = sig; }

double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string iso_now() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

std::string stamp_now() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", std::localtime(&t));
  return buf;
}

void write_file_atomic(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
  }
  fs::rename(tmp, path);
}

struct ExitInfo {
  bool exited = false;
  int code = 0;
  int signal = 0;
  std::string describe() const {
    if (signal) return std::string("killed by signal ") + std::to_string(signal) + " (" + strsignal(signal) + ")";
    return "exited with code " + std::to_string(code);
  }
};

ExitInfo decode_status(int status) {
  ExitInfo e;
  e.exited = true;
  if (WIFEXITED(status)) e.code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) e.signal = WTERMSIG(status);
  return e;
}

// In a forked child: replaces it with argv[0] (a path), or exits 127 saying why.
[[noreturn]] void exec_or_die(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  execv(args[0], args.data());
  std::fprintf(stderr, "cannot execute %s: %s\n", args[0], std::strerror(errno));
  _exit(127);
}

// A file descriptor with one owner: closed when the owner is done with it.
class UniqueFd {
 public:
  UniqueFd() = default;
  explicit UniqueFd(int fd) : fd_(fd) {}
  UniqueFd(UniqueFd&& o) noexcept : fd_(o.release()) {}
  UniqueFd& operator=(UniqueFd&& o) noexcept {
    if (this != &o) reset(o.release());
    return *this;
  }
  UniqueFd(const UniqueFd&) = delete;
  UniqueFd& operator=(const UniqueFd&) = delete;
  ~UniqueFd() { reset(); }
  int get() const { return fd_; }
  bool valid() const { return fd_ >= 0; }
  int release() {
    const int fd = fd_;
    fd_ = -1;
    return fd;
  }
  void reset(int fd = -1) {
    if (fd_ >= 0) close(fd_);
    fd_ = fd;
  }

 private:
  int fd_ = -1;
};

struct Pipe {
  UniqueFd read, write;
};

// A new pipe; throws (nothing leaks: a pipe made before a failure closes itself).
Pipe make_pipe() {
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error(std::string("pipe failed: ") + std::strerror(errno));
  return Pipe{UniqueFd(fds[0]), UniqueFd(fds[1])};
}

// Runs a command to completion, capturing stdout and stderr.
int run_capture(const std::vector<std::string>& argv, std::string& out, std::string& err) {
  Pipe out_pipe = make_pipe();
  Pipe err_pipe = make_pipe();
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(out_pipe.write.get(), 1);
    dup2(err_pipe.write.get(), 2);
    out_pipe.read.reset();
    err_pipe.read.reset();
    exec_or_die(argv);
  }
  out_pipe.write.reset();
  err_pipe.write.reset();
  UniqueFd* readers[2] = {&out_pipe.read, &err_pipe.read};
  pollfd fds[2] = {{out_pipe.read.get(), POLLIN, 0}, {err_pipe.read.get(), POLLIN, 0}};
  int open_fds = 2;
  char buf[4096];
  while (open_fds > 0) {
    if (poll(fds, 2, -1) < 0 && errno != EINTR) break;
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP))) continue;
      const ssize_t n = read(fds[i].fd, buf, sizeof buf);
      if (n <= 0) {
        readers[i]->reset();
        fds[i].fd = -1;
        --open_fds;
      } else {
        (i == 0 ? out : err).append(buf, static_cast<std::size_t>(n));
      }
    }
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string first_line(const std::string& s) {
  const auto end = s.find('\n');
  return end == std::string::npos ? s : s.substr(0, end);
}

// One child of the run.
struct Child {
  ProcessEntry entry;
  std::string path;
  pid_t pid = -1;
  UniqueFd out_fd, err_fd;        // the read ends of its stdout and stderr
  std::string out_partial, err_partial;
  std::ofstream log;
  bool ready = false;
  bool running = false;
  bool finished = false;          // published FINISHED: it ran to the end of the mission
  int restarts = 0;
  double restart_at = -1;         // steady time of a pending restart
  ExitInfo last_exit;
  double exit_seen_at = 0;        // steady time the exit was reaped
  double last_status_at = 0;      // steady time of its last FLOE_STATUS (the heartbeat)
  bool stopped = false;           // SIGSTOPped by an injected fault
  bool hang_recorded = false;     // killed as hung: the fault is already named
  std::string reason;
};

// A fault of the run: a child that died or hung, or one injected by `faults:`.
struct Fault {
  double mission_time_s = 0;
  std::string process;
  std::string what;
};

// Channel the supervisor publishes once every child has exited; a recording is
// complete when it holds this marker. On loopback multicast whatever the
// children sent is queued at the recorder's socket ahead of it, so waiting for
// the marker (rather than for a quiet socket) loses no tail of the run even
// when LCM's receive thread lags on a loaded machine.


// Records every message on the run's bus into an LCM log file (the format
// lcm-logger writes). Its own LCM instance and thread; the subscription has
// no queue limit, so nothing is dropped when the machine is busy (Debian's
// lcm-logger 1.3.1 keeps LCM's default queue of 30 messages and silently
// drops bursts of a lockstep run).
// The built-in recording of the bus into run.lcmlog. In lockstep it also
// repairs itself (runtime/delivery.hpp): it checks each tick's window
// against the tick's manifest like a participant, asks for what it missed,
// and writes the messages it did not have from the resends (the recording
// holds every announced message once, in arrival order, with repairs
// appended where they came in). It never holds the run up: what is still
// missing after `give_up_s` is counted, and the launcher names it.
class Recorder {
 public:
  Recorder(const std::string& url, const std::string& path, bool repair, double give_up_s, const RunConfig& rc)
      : lcm_(url), log_(path, "w"), repair_(repair), give_up_s_(give_up_s), loss_(rc.faults, rc.seed, kRecordingReceiver) {
    if (!lcm_.good()) throw std::runtime_error("recorder: cannot open LCM URL " + url);
    if (!log_.good()) throw std::runtime_error("recorder: cannot write " + path);
    lcm::Subscription* s = lcm_.subscribe(".*", &Recorder::on_message, this);
    s->setQueueCapacity(0);
    thread_ = std::thread([this] {
      while (!end_seen_ && !abandon_) {
        lcm_.handleTimeout(repair_ && !awaiting_.empty() ? 5 : 20);
        if (repair_) request_missing();
      }
      unrepaired_ += static_cast<std::int64_t>(awaiting_.size());
    });
  }
  // Stops recording now, whether or not the end marker arrived; closes the file.
  ~Recorder() { finish(); }
  void finish() {
    abandon_ = true;
    if (thread_.joinable()) thread_.join();
  }
  std::int64_t count() const { return count_; }
  bool end_seen() const { return end_seen_; }
  // After finish(): messages written from resends, and (channel, tick) sets
  // never completed.
  std::int64_t repaired() const { return repaired_; }
  std::int64_t unrepaired() const { return unrepaired_; }

 private:
  void write(const std::string& channel, std::int64_t utime, const void* data, std::size_t size) {
    lcm::LogEvent e;
    e.eventnum = count_;
    e.timestamp = utime;
    e.channel = channel;
    e.datalen = static_cast<int32_t>(size);
    e.data = const_cast<void*>(data);
    log_.writeEvent(&e);
    ++count_;
  }

  void on_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    if (dropped(rbuf, channel)) return;
    write(channel, rbuf->recv_utime, rbuf->data, rbuf->data_size);
    if (channel == kLoggerEndChannel) end_seen_ = true;
    if (repair_) track(rbuf, channel);
  }

  // faults.receive_loss with process: recording drops data messages (and
  // resends of them) here, by the same hash rule as in the processes.
  bool dropped(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    if (protocol(channel) || channel == channels::kTick.name || rbuf->data_size < 16) return false;
    const auto* b = static_cast<const std::uint8_t*>(rbuf->data);
    std::int64_t utime = 0;  // every floe message starts with int64 utime, after the 8-byte type hash
    for (int i = 8; i < 16; ++i) utime = static_cast<std::int64_t>((static_cast<std::uint64_t>(utime) << 8) | b[i]);
    if (channel == channels::kResend.name) {
      floe_msgs::resend_t m;
      if (m.decode(rbuf->data, 0, static_cast<int>(rbuf->data_size)) < 0) return false;
      return loss_.drop(channel + "/" + m.channel, m.channel, utime);
    }
    return loss_.drop(channel, channel, utime);
  }

  static bool protocol(const std::string& c) {
    return c == channels::kTickDone.name || c == channels::kStatus.name || c == channels::kResendRequest.name ||
           c == kLoggerProbeChannel || c == kLoggerEndChannel;
  }

  void track(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    if (channel == channels::kTick.name) {
      floe_msgs::tick_t t;
      if (t.decode(rbuf->data, 0, static_cast<int>(rbuf->data_size)) < 0) return;
      if (t.seq <= last_checked_) return;  // a re-sent tick
      last_checked_ = t.seq;
      check(t.seq, t.utime, announcements_of(t));
      if (!t.end_of_run) {
        receipts_.tick_seen(t.seq);
        window_first_id_[t.seq + 1] = next_id_;
      }
    } else if (channel == channels::kResend.name) {
      floe_msgs::resend_t m;
      if (m.decode(rbuf->data, 0, static_cast<int>(rbuf->data_size)) < 0) return;
      if (receipts_.accept_resend(m.seq, m.publisher, m.channel, m.index, m.count, m.data))
        for (const auto& r : receipts_.take_replacements()) write_missing(m.seq, r);
    } else if (!protocol(channel)) {
      receipts_.subscribe(channel);
      const std::uint8_t* p = static_cast<const std::uint8_t*>(rbuf->data);
      bytes_.emplace(next_id_, std::vector<std::uint8_t>(p, p + rbuf->data_size));
      receipts_.arrive(channel, next_id_++);
    }
  }

  void check(std::int64_t seq, std::int64_t utime, const std::vector<Announcement>& manifest) {
    for (const auto& a : manifest) receipts_.subscribe(a.channel);
    const auto c = receipts_.check(seq, manifest, "");
    const double now = wall_now();
    for (const auto& channel : c.incomplete) awaiting_.emplace(std::make_pair(seq, channel), Awaiting{utime, now, -1.0});
    // Keep 64 windows back for late repairs; older bytes are done with.
    const std::int64_t old = seq - 64;
    bool busy = false;
    for (const auto& [key, w] : awaiting_) busy = busy || key.first <= old;
    if (!busy && window_first_id_.count(old + 1)) {
      receipts_.forget_through(old);
      bytes_.erase(bytes_.begin(), bytes_.lower_bound(window_first_id_[old + 1]));
      window_first_id_.erase(window_first_id_.begin(), window_first_id_.upper_bound(old + 1));
    }
  }

  // Writes the resent messages this recording did not already have.
  void write_missing(std::int64_t seq, const ReceiptTracker::Replacement& r) {
    std::multiset<std::vector<std::uint8_t>> had;
    for (const auto id : r.discard)
      if (auto b = bytes_.find(id); b != bytes_.end()) had.insert(b->second);
    const std::int64_t now_us = static_cast<std::int64_t>(wall_now() * 1e6);
    for (const auto& m : r.messages) {
      if (auto h = had.find(m); h != had.end()) {
        had.erase(h);
        continue;
      }
      write(r.channel, now_us, m.data(), m.size());
      ++repaired_;
    }
    awaiting_.erase(std::make_pair(seq, r.channel));
  }

  void request_missing() {
    const double now = wall_now();
    for (auto it = awaiting_.begin(); it != awaiting_.end();) {
      Awaiting& w = it->second;
      if (now - w.since > give_up_s_) {
        ++unrepaired_;
        it = awaiting_.erase(it);
        continue;
      }
      if (now - w.asked >= 0.005) {
        floe_msgs::resend_request_t q{};
        q.utime = w.utime;
        q.seq = it->first.first;
        q.requester = "launch (recording)";
        q.channel = it->first.second;
        lcm_.publish(channels::kResendRequest.name, &q);
        w.asked = now;
      }
      ++it;
    }
  }

  static double wall_now() {
    return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  }

  struct Awaiting {
    std::int64_t utime;
    double since, asked;  // wall s
  };
  lcm::LCM lcm_;
  lcm::LogFile log_;
  const bool repair_;
  const double give_up_s_;
  LossDraws loss_;  // faults.receive_loss with process: recording
  std::thread thread_;
  std::atomic<bool> end_seen_{false};
  std::atomic<bool> abandon_{false};
  std::atomic<std::int64_t> count_{0};
  // Repair state: the recorder thread's alone.
  ReceiptTracker receipts_;
  std::int64_t last_checked_ = -1;
  std::uint64_t next_id_ = 0;
  std::map<std::uint64_t, std::vector<std::uint8_t>> bytes_;  // arrival -> payload, for the windows kept
  std::map<std::int64_t, std::uint64_t> window_first_id_;     // window -> its first arrival
  std::map<std::pair<std::int64_t, std::string>, Awaiting> awaiting_;
  std::int64_t repaired_ = 0, unrepaired_ = 0;
};

class Supervisor {
 public:
  Supervisor(const LaunchOptions& options, const floe::core::ConfigDocument& doc, const RunConfig& rc,
             const fs::path& dir)
      : options_(options), doc_(doc), rc_(rc), dir_(dir), lcm_(rc.lcm_url) {}

  int run();

 private:
  void start_logger();
  void stop_logger();
  void start_child(Child& c);
  bool wait_ready(Child& c);
  void pump(double timeout_s);
  void drain_output(Child& c, bool final_read);
  void emit_line(Child& c, const std::string& line, bool is_err);
  void reap();
  void stop_all(const std::string& why);
  void progress(bool force);
  void write_run_json(const std::string& verdict, int exit_code);
  void on_status(const lcm::ReceiveBuffer*, const std::string&, const floe_msgs::process_status_t* s);
  void on_tick(const lcm::ReceiveBuffer*, const std::string&, const floe_msgs::tick_t* t);
  void on_event(const lcm::ReceiveBuffer*, const std::string&, const floe_msgs::mission_event_t* e);
  void record_fault(const std::string& process, const std::string& what);
  void watch_heartbeats();
  void inject_faults();

  const LaunchOptions& options_;
  const floe::core::ConfigDocument& doc_;
  const RunConfig& rc_;
  fs::path dir_;
  lcm::LCM lcm_;
  std::vector<Child> children_;
  pid_t logger_pid_ = -1;
  std::unique_ptr<Recorder> recorder_;
  std::int64_t recording_repaired_ = 0, recording_unrepaired_ = 0;  // the recorder's lockstep repairs
  std::string start_iso_;
  double start_wall_ = 0;
  double mission_start_wall_ = -1;
  double mission_time_s_ = 0;
  bool mission_ended_ = false;
  std::int64_t ticks_seen_ = 0;
  double last_progress_ = -1e9;
  bool tty_ = false;
  std::vector<Fault> faults_;
  std::vector<bool> stop_done_, kill_done_;  // per faults.stop / faults.kill entry
  std::vector<double> cont_at_;              // steady time to SIGCONT, per faults.stop entry (< 0: none)
  std::int64_t fault_seq_ = 0;
  bool loss_named_ = false;
};

// Named in run.json, and on MISSION_EVENT (kind FAULT, source "launch") so the
// recorded log, and so summary.json, has it too.
void Supervisor::record_fault(const std::string& process, const std::string& what) {
  faults_.push_back(Fault{mission_time_s_, process, what});
  std::cerr << (tty_ ? "\r\033[K" : "") << "[launch] fault at t=" << mission_time_s_ << " s: " << process << ": "
            << what << std::endl;
  floe_msgs::mission_event_t e{};
  e.utime = seconds_to_utime(mission_time_s_);
  e.seq = fault_seq_++;
  e.source = "launch";
  e.kind = floe_msgs::mission_event_t::FAULT;
  e.severity = floe_msgs::mission_event_t::SEV_ERROR;
  e.ridge = -1;
  e.text = process + ": " + what;
  lcm_.publish(kEventChannel, &e);
}

// A running child whose FLOE_STATUS heartbeat stopped for heartbeat_timeout is
// hung: it is killed (SIGKILL also ends a stopped process) and its on_exit
// applies once the exit is reaped.
void Supervisor::watch_heartbeats() {
  const double now = steady_seconds();
  for (auto& c : children_) {
    if (!c.running || !c.ready || c.entry.heartbeat_timeout_s <= 0) continue;
    const double silent = now - c.last_status_at;
    if (silent <= c.entry.heartbeat_timeout_s) continue;
    char what[128];
    std::snprintf(what, sizeof what, "hung: no FLOE_STATUS for %.1f s (heartbeat_timeout %.1f s); killed", silent,
                  c.entry.heartbeat_timeout_s);
    c.reason = what;
    c.hang_recorded = true;
    record_fault(c.entry.name, what);
    c.log << "# " << what << "\n";
    kill(-c.pid, SIGKILL);
    c.last_status_at = now;  // once
  }
}

// faults.stop / faults.kill at their mission times.
void Supervisor::inject_faults() {
  const FaultConfig& f = rc_.faults;
  if (!loss_named_ && !f.receive_loss.empty() && ticks_seen_ > 0) {
    loss_named_ = true;  // the processes drop the messages themselves; the run names the fault once
    for (const auto& l : f.receive_loss) {
      char what[160];
      std::snprintf(what, sizeof what, "injected: receive loss %g on channel %s", l.probability, l.channel.c_str());
      record_fault(l.process, what);
    }
  }
  stop_done_.resize(f.stop.size(), false);
  kill_done_.resize(f.kill.size(), false);
  cont_at_.resize(f.stop.size(), -1.0);
  const auto child = [&](const std::string& name) -> Child* {
    for (auto& c : children_)
      if (c.entry.name == name && c.running) return &c;
    return nullptr;
  };
  for (std::size_t i = 0; i < f.stop.size(); ++i) {
    Child* c = child(f.stop[i].process);
    if (!stop_done_[i] && c && mission_time_s_ >= f.stop[i].at_s) {
      stop_done_[i] = true;
      kill(-c->pid, SIGSTOP);
      c->stopped = true;
      cont_at_[i] = steady_seconds() + f.stop[i].duration_s;
      char what[96];
      std::snprintf(what, sizeof what, "injected: stopped (SIGSTOP) for %g s", f.stop[i].duration_s);
      record_fault(c->entry.name, what);
    }
    if (cont_at_[i] >= 0 && steady_seconds() >= cont_at_[i]) {
      cont_at_[i] = -1.0;
      if (c && c->stopped) {
        kill(-c->pid, SIGCONT);
        c->stopped = false;
        c->last_status_at = steady_seconds();
        c->log << "# injected fault over: SIGCONT\n";
      }
    }
  }
  for (std::size_t i = 0; i < f.kill.size(); ++i) {
    Child* c = child(f.kill[i].process);
    if (!kill_done_[i] && c && mission_time_s_ >= f.kill[i].at_s) {
      kill_done_[i] = true;
      record_fault(c->entry.name, "injected: killed (SIGKILL)");
      kill(-c->pid, SIGKILL);
    }
  }
}


void Supervisor::on_status(const lcm::ReceiveBuffer*, const std::string&, const floe_msgs::process_status_t* s) {
  for (auto& c : children_) {
    if (c.entry.name != s->name || c.pid != s->pid) continue;
    c.last_status_at = steady_seconds();
    if (s->state == floe_msgs::process_status_t::READY || s->state == floe_msgs::process_status_t::RUNNING)
      c.ready = true;
    if (s->state == floe_msgs::process_status_t::FINISHED) c.finished = true;
    if (s->state == floe_msgs::process_status_t::FAILED && !s->error.empty()) c.reason = s->error;
  }
}

void Supervisor::on_tick(const lcm::ReceiveBuffer*, const std::string&, const floe_msgs::tick_t* t) {
  if (t->end_of_run) return;
  if (mission_start_wall_ < 0) mission_start_wall_ = steady_seconds();
  mission_time_s_ = std::max(mission_time_s_, utime_to_seconds(t->utime));
  ++ticks_seen_;
}

void Supervisor::on_event(const lcm::ReceiveBuffer*, const std::string&, const floe_msgs::mission_event_t* e) {
  mission_time_s_ = std::max(mission_time_s_, utime_to_seconds(e->utime));
  if (e->kind == floe_msgs::mission_event_t::END_OF_MISSION) mission_ended_ = true;
  // A fault a process reports (the failsafe or the watchdog engaging, a sensor
  // fault, a stale input) is a fault of the run as much as the launcher's own.
  if (e->kind == floe_msgs::mission_event_t::FAULT && e->source != "launch")
    faults_.push_back(Fault{utime_to_seconds(e->utime), e->source, e->text});
  if (e->severity >= floe_msgs::mission_event_t::SEV_WARNING && e->source != "launch") {  // its own are printed
    if (tty_ && options_.progress) std::cerr << "\r\033[K";
    std::cerr << "[" << e->source << "] t=" << utime_to_seconds(e->utime) << " s: " << e->text << std::endl;
  }
}

void Supervisor::emit_line(Child& c, const std::string& line, bool is_err) {
  c.log << (is_err ? "E " : "  ") << line << "\n";
  if (is_err) {
    if (tty_ && options_.progress) std::cerr << "\r\033[K";
    std::cerr << "[" << c.entry.name << "] " << line << std::endl;
  }
}

void Supervisor::drain_output(Child& c, bool final_read) {
  char buf[8192];
  for (int which = 0; which < 2; ++which) {
    UniqueFd& fd = which == 0 ? c.out_fd : c.err_fd;
    std::string& partial = which == 0 ? c.out_partial : c.err_partial;
    while (fd.valid()) {
      const ssize_t n = read(fd.get(), buf, sizeof buf);
      if (n > 0) {
        partial.append(buf, static_cast<std::size_t>(n));
        std::size_t pos;
        while ((pos = partial.find('\n')) != std::string::npos) {
          emit_line(c, partial.substr(0, pos), which == 1);
          partial.erase(0, pos + 1);
        }
        continue;
      }
      if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) fd.reset();
      break;
    }
    if (final_read && !partial.empty()) {
      emit_line(c, partial, which == 1);
      partial.clear();
    }
  }
  c.log.flush();
}

void Supervisor::pump(double timeout_s) {
  std::vector<pollfd> fds;
  fds.push_back({lcm_.getFileno(), POLLIN, 0});
  for (auto& c : children_) {
    if (c.out_fd.valid()) fds.push_back({c.out_fd.get(), POLLIN, 0});
    if (c.err_fd.valid()) fds.push_back({c.err_fd.get(), POLLIN, 0});
  }
  const int r = poll(fds.data(), fds.size(), static_cast<int>(timeout_s * 1000));
  if (r > 0) {
    if (fds[0].revents & POLLIN) {
      // Handle everything queued, without blocking.
      for (int i = 0; i < 1000 && lcm_.handleTimeout(0) > 0; ++i) {
      }
    }
    for (auto& c : children_) drain_output(c, false);
  }
}

void Supervisor::start_logger() {
  const std::string log_path = (dir_ / "run.lcmlog").string();
  std::function<bool()> recording;
  std::string what;
  if (!options_.use_lcm_logger) {
    recorder_ = std::make_unique<Recorder>(rc_.lcm_url, log_path, rc_.clock.mode == ClockMode::Lockstep,
                                           rc_.clock.barrier_timeout_s, rc_);
    recording = [this] { return recorder_->count() > 0; };
    what = "the recorder";
  } else {
    logger_pid_ = fork();
    if (logger_pid_ == 0) {
      setpgid(0, 0);
      const int devnull = open("/dev/null", O_WRONLY);
      const int log_fd = open((dir_ / "lcm-logger.log").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(devnull, 0);
      dup2(log_fd, 1);
      dup2(log_fd, 2);
      const std::string url = "--lcm-url=" + rc_.lcm_url;
      execlp("lcm-logger", "lcm-logger", "--force", "--flush-interval=50", url.c_str(), log_path.c_str(),
             static_cast<char*>(nullptr));
      _exit(127);
    }
    setpgid(logger_pid_, logger_pid_);
    recording = [this, log_path] {
      int status = 0;
      if (waitpid(logger_pid_, &status, WNOHANG) == logger_pid_) {
        logger_pid_ = -1;
        throw std::runtime_error("lcm-logger exited at start (see " + (dir_ / "lcm-logger.log").string() + ")");
      }
      std::error_code ec;
      return fs::exists(log_path, ec) && fs::file_size(log_path, ec) > 0;
    };
    what = "lcm-logger";
  }
  // Probe until the log holds something: the recorder is then subscribed.
  const double deadline = steady_seconds() + 10.0;
  while (!recording()) {
    if (steady_seconds() > deadline) throw std::runtime_error(what + " recorded nothing within 10 s");
    const std::string probe = "probe";
    lcm_.publish(kLoggerProbeChannel, probe.data(), static_cast<unsigned>(probe.size()));
    pump(0.02);
  }
}

// Called when no child runs any more: publishes the end marker until the
// recording holds it (5 s at most), then closes the recording.
void Supervisor::stop_logger() {
  const std::string log_path = (dir_ / "run.lcmlog").string();
  const auto log_holds_marker = [&log_path] {
    // lcm-logger flushes every 50 ms; the marker is within the file's last event.
    std::ifstream in(log_path, std::ios::binary | std::ios::ate);
    const std::streamoff size = in.tellg();
    if (size <= 0) return false;
    const std::streamoff tail = std::min<std::streamoff>(size, 256);
    std::string bytes(static_cast<std::size_t>(tail), '\0');
    in.seekg(size - tail);
    in.read(bytes.data(), tail);
    return bytes.find(kLoggerEndChannel) != std::string::npos;
  };
  const auto recorded = [&] { return recorder_ ? recorder_->end_seen() : log_holds_marker(); };
  if (recorder_ || logger_pid_ > 0) {
    const double deadline = steady_seconds() + 5.0;
    bool complete = false;
    while (!(complete = recorded()) && steady_seconds() < deadline) {
      const char marker[] = "end";
      lcm_.publish(kLoggerEndChannel, marker, sizeof marker - 1);
      for (int i = 0; i < 10 && !(complete = recorded()); ++i) usleep(10000);
      if (complete) break;
    }
    if (!complete)
      std::cerr << "[launch] warning: the recording did not receive its end marker within 5 s; "
                << log_path << " may lack the run's last messages" << std::endl;
  }
  if (recorder_) {
    recorder_->finish();
    recording_repaired_ = recorder_->repaired();
    recording_unrepaired_ = recorder_->unrepaired();
  }
  recorder_.reset();  // closes (flushes) the log file
  if (logger_pid_ <= 0) return;
  kill(logger_pid_, SIGINT);
  const double deadline = steady_seconds() + 5.0;
  int status = 0;
  while (steady_seconds() < deadline) {
    if (waitpid(logger_pid_, &status, WNOHANG) == logger_pid_) {
      logger_pid_ = -1;
      return;
    }
    usleep(10000);
  }
  kill(logger_pid_, SIGKILL);
  waitpid(logger_pid_, &status, 0);
  logger_pid_ = -1;
}

void Supervisor::start_child(Child& c) {
  Pipe out_pipe = make_pipe();
  Pipe err_pipe = make_pipe();
  std::vector<std::string> argv{c.path, "--config", rc_.file, "--name", c.entry.name};
  for (const auto& s : options_.sets) {
    argv.push_back("--set");
    argv.push_back(s);
  }
  for (const auto& a : c.entry.args) argv.push_back(a);
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);  // Ctrl-C reaches the launcher only; it stops the children in order
    dup2(out_pipe.write.get(), 1);
    dup2(err_pipe.write.get(), 2);
    out_pipe.read.reset();
    err_pipe.read.reset();
    const int devnull = open("/dev/null", O_RDONLY);
    dup2(devnull, 0);
    setenv("FLOE_RESTARTS", std::to_string(c.restarts).c_str(), 1);
    exec_or_die(argv);
  }
  setpgid(pid, pid);
  fcntl(out_pipe.read.get(), F_SETFL, O_NONBLOCK);
  fcntl(err_pipe.read.get(), F_SETFL, O_NONBLOCK);
  c.pid = pid;
  c.out_fd = std::move(out_pipe.read);
  c.err_fd = std::move(err_pipe.read);
  c.ready = false;
  c.running = true;
  c.finished = false;
  if (!c.log.is_open()) c.log.open(dir_ / (c.entry.name + ".log"), std::ios::app);
  c.log << "# started pid " << pid << " (restart " << c.restarts << "):";
  for (const auto& a : argv) c.log << " " << a;
  c.log << "\n";
  c.log.flush();
}

bool Supervisor::wait_ready(Child& c) {
  const double deadline = steady_seconds() + c.entry.ready_timeout_s;
  while (!c.ready) {
    if (g_launcher_signal) return false;
    pump(0.02);
    reap();
    if (!c.running) {
      c.reason = "exited before it was ready: " + c.last_exit.describe() + (c.reason.empty() ? "" : " (" + c.reason + ")");
      return false;
    }
    if (steady_seconds() > deadline) {
      c.reason = "not ready within " + std::to_string(c.entry.ready_timeout_s) + " s";
      return false;
    }
  }
  return true;
}

void Supervisor::reap() {
  int status = 0;
  pid_t pid;
  while ((pid = waitpid(-1, &status, WNOHANG)) > 0) {
    for (auto& c : children_) {
      if (c.pid != pid) continue;
      drain_output(c, true);
      c.running = false;
      c.last_exit = decode_status(status);
      c.exit_seen_at = steady_seconds();
      c.log << "# " << c.last_exit.describe() << "\n";
      c.log.flush();
    }
    if (pid == logger_pid_) logger_pid_ = -1;
  }
}

void Supervisor::stop_all(const std::string& why) {
  for (auto& c : children_)
    if (c.running) {
      c.log << "# stopping: " << why << "\n";
      kill(-c.pid, SIGTERM);
    }
  const double deadline = steady_seconds() + options_.stop_timeout_s;
  while (steady_seconds() < deadline) {
    bool any = false;
    for (auto& c : children_) any = any || c.running;
    if (!any) break;
    pump(0.02);
    reap();
  }
  for (auto& c : children_)
    if (c.running) {
      c.log << "# no exit within " << options_.stop_timeout_s << " s of SIGTERM: SIGKILL\n";
      kill(-c.pid, SIGKILL);
    }
  while (true) {
    bool any = false;
    for (auto& c : children_) any = any || c.running;
    if (!any) break;
    pump(0.02);
    reap();
  }
}

void Supervisor::progress(bool force) {
  if (!options_.progress) return;
  const double now = steady_seconds();
  const double min_interval = tty_ ? 0.2 : 10.0;
  if (!force && now - last_progress_ < min_interval) return;
  last_progress_ = now;
  const double wall = mission_start_wall_ < 0 ? 0.0 : now - mission_start_wall_;
  char line[256];
  std::snprintf(line, sizeof line, "t %.1f/%.0f s  wall %.1f s  RTF %.1fx", mission_time_s_, rc_.clock.end_time_s,
                wall, wall > 0 ? mission_time_s_ / wall : 0.0);
  std::string text = line;
  if (options_.observer) text += options_.observer->progress_text();
  if (tty_)
    std::cerr << "\r\033[K" << text << std::flush;
  else
    std::cerr << text << std::endl;
}

void Supervisor::write_run_json(const std::string& verdict, int exit_code) {
  floe::core::JsonWriter w(true);
  w.begin_object();
  w.field("config_file", fs::absolute(rc_.file).string());
  w.key("overrides").begin_array();
  for (const auto& s : options_.sets) w.value(s);
  w.end_array();
  w.field("lcm_url", rc_.lcm_url);
  w.field("clock_mode", std::string(rc_.clock.mode == ClockMode::Lockstep ? "lockstep" : "realtime"));
  w.field("seed", static_cast<std::int64_t>(rc_.seed));
  w.field("start", start_iso_);
  w.field("end", exit_code < 0 ? std::string() : iso_now());
  w.field("wall_time_s", steady_seconds() - start_wall_);
  w.field("mission_end_time_s", rc_.clock.end_time_s);
  w.field("mission_time_reached_s", mission_time_s_);
  w.field("mission_ended", mission_ended_);
  w.field("ticks_seen", ticks_seen_);
  w.field("log", std::string("run.lcmlog"));
  w.key("processes").begin_object();
  for (const auto& c : children_) {
    w.key(c.entry.name).begin_object();
    w.field("exec", c.path);
    w.field("restarts", c.restarts);
    w.field("running", c.running);
    if (c.last_exit.exited) {
      w.field("exit_code", c.last_exit.code);
      w.field("exit_signal", c.last_exit.signal);
      w.field("exit", c.last_exit.describe());
    }
    w.field("reason", c.reason);
    w.end_object();
  }
  w.end_object();
  w.key("faults").begin_array();
  for (const auto& f : faults_) {
    w.begin_object();
    w.field("t", f.mission_time_s).field("process", f.process).field("what", f.what);
    w.end_object();
  }
  w.end_array();
  w.field("verdict", verdict);
  if (exit_code >= 0) w.field("exit_code", exit_code);
  w.end_object();
  write_file_atomic(dir_ / "run.json", w.str() + "\n");
}

int Supervisor::run() {
  tty_ = isatty(2);
  start_iso_ = iso_now();
  start_wall_ = steady_seconds();
  struct sigaction sa {};
  sa.sa_handler = on_launcher_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);

  if (!lcm_.good()) throw std::runtime_error("cannot open LCM URL " + rc_.lcm_url);
  lcm_.subscribe(kStatusChannel, &Supervisor::on_status, this)->setQueueCapacity(0);
  lcm_.subscribe(kTickChannel, &Supervisor::on_tick, this);  // progress only: dropping some is harmless
  lcm_.subscribe(kEventChannel, &Supervisor::on_event, this)->setQueueCapacity(0);
  if (options_.observer) options_.observer->attach(lcm_);

  for (const auto& e : rc_.processes) {
    Child c;
    c.entry = e;
    c.path = resolve_executable(e.exec, options_.bin_dir);
    children_.push_back(std::move(c));
  }
  write_run_json("running", -1);

  int exit_code = 0;
  std::string verdict;
  try {
    start_logger();
    for (auto& c : children_) {
      start_child(c);
      if (!wait_ready(c)) {
        if (g_launcher_signal) {
          verdict = std::string("interrupted by ") + strsignal(g_launcher_signal) + " during start";
          exit_code = 128 + g_launcher_signal;
        } else {
          verdict = "aborted: process '" + c.entry.name + "' " + c.reason;
          exit_code = 1;
        }
        break;
      }
    }
    // Supervise.
    while (exit_code == 0 && verdict.empty()) {
      pump(0.05);
      inject_faults();
      watch_heartbeats();
      reap();
      progress(false);
      if (g_launcher_signal) {
        verdict = std::string("interrupted by ") + strsignal(g_launcher_signal);
        exit_code = 128 + g_launcher_signal;
        break;
      }
      bool all_done = true;
      for (auto& c : children_) {
        ChildExitState state;
        state.running = c.running;
        state.restart_pending = c.restart_at > 0;
        state.exited_normally = c.last_exit.code == 0 && c.last_exit.signal == 0;
        state.finished = c.finished;
        state.seconds_since_exit = steady_seconds() - c.exit_seen_at;
        state.on_exit = c.entry.on_exit;
        state.restarts = c.restarts;
        state.max_restarts = c.entry.max_restarts;
        const ChildDecision decision = decide_child(state, mission_ended_);
        if (decision == ChildDecision::Ended) continue;
        all_done = false;
        if (decision == ChildDecision::Restarting && steady_seconds() >= c.restart_at) {
          c.restart_at = -1;
          ++c.restarts;
          std::cerr << (tty_ ? "\r\033[K" : "") << "[launch] restarting '" << c.entry.name << "' (restart "
                    << c.restarts << ")" << std::endl;
          start_child(c);
        }
        if (decision != ChildDecision::Restart && decision != ChildDecision::Abort) continue;
        // It died before the mission ended.
        const std::string what = c.last_exit.describe() + (c.reason.empty() ? "" : " (" + c.reason + ")");
        // A hung child was named when it was killed; its death is that same fault.
        if (!c.hang_recorded) record_fault(c.entry.name, what + (decision == ChildDecision::Restart ? "; restarted" : ""));
        c.hang_recorded = false;
        if (decision == ChildDecision::Restart) {
          const double backoff = restart_backoff_s(c.restarts);
          std::cerr << (tty_ ? "\r\033[K" : "") << "[launch] process '" << c.entry.name << "' " << what
                    << "; restart in " << backoff << " s" << std::endl;
          c.restart_at = steady_seconds() + backoff;
          c.reason.clear();
          continue;
        }
        verdict = "aborted: process '" + c.entry.name + "' " + what;
        exit_code = 1;
        break;
      }
      if (verdict.empty() && all_done) {
        verdict = mission_ended_ ? "completed" : "stopped: every process exited before the end of the mission";
        exit_code = mission_ended_ ? 0 : 1;
        if (mission_ended_ && !faults_.empty()) {
          verdict = "completed with " + std::to_string(faults_.size()) + " fault" + (faults_.size() > 1 ? "s" : "");
          exit_code = kExitCompletedWithFaults;
        }
      }
    }
  } catch (const std::exception& e) {
    verdict = std::string("aborted: ") + e.what();
    exit_code = 1;
  }
  stop_all(verdict);
  progress(true);
  if (tty_ && options_.progress) std::cerr << "\n";
  stop_logger();
  if (recording_unrepaired_ > 0) {
    // The recording lacks announced messages: the run's products are built from it.
    record_fault("launch", "recording: " + std::to_string(recording_unrepaired_) +
                               " announced message set(s) never received by the recorder");
    if (exit_code == 0 || exit_code == kExitCompletedWithFaults) {
      verdict = "completed with " + std::to_string(faults_.size()) + " fault" + (faults_.size() > 1 ? "s" : "");
      exit_code = kExitCompletedWithFaults;
    }
  }
  if (recording_repaired_ > 0)
    std::cerr << "[launch] recording: " << recording_repaired_ << " lost message(s) recorded from resends" << std::endl;
  for (auto& c : children_) drain_output(c, true);
  write_run_json(verdict, exit_code);
  std::cerr << "[launch] " << verdict << "; run folder " << dir_.string() << std::endl;
  return exit_code;
}

}  // namespace

std::string executable_dir() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  buf[n] = 0;
  return fs::path(buf).parent_path().string();
}

std::string resolve_executable(const std::string& exec, const std::string& bin_dir) {
  if (exec.find('/') != std::string::npos) return fs::absolute(exec).string();
  const std::string dir = bin_dir.empty() ? executable_dir() : bin_dir;
  const fs::path next_to = fs::path(dir) / exec;
  if (access(next_to.c_str(), X_OK) == 0) return next_to.string();
  if (const char* path = getenv("PATH")) {
    std::stringstream ss(path);
    for (std::string d; std::getline(ss, d, ':');) {
      const fs::path p = fs::path(d) / exec;
      if (!d.empty() && access(p.c_str(), X_OK) == 0) return p.string();
    }
  }
  return "";
}

namespace {

// Validates everything a launch would start; throws ConfigError with one line.
void validate(const floe::core::ConfigDocument& doc, const RunConfig& rc, const std::vector<std::string>& sets,
              const std::string& bin_dir) {
  if (rc.processes.empty())
    throw floe::core::ConfigError(rc.file + ": processes: expected at least one process, got none");
  const ProcessEntry* master = rc.find(rc.clock.master);
  if (rc.clock.mode == ClockMode::Lockstep && master && master->on_exit == OnExit::Restart)
    throw floe::core::ConfigError(rc.file + ": processes." + master->name +
                                  ".on_exit: expected abort for the time master, got restart");
  std::set<std::string> known(run_level_keys().begin(), run_level_keys().end());
  for (const auto& p : rc.processes) {
    known.insert(p.name);
    const std::string path = resolve_executable(p.exec, bin_dir);
    if (path.empty())
      throw floe::core::ConfigError(rc.file + ": processes." + p.name + ".exec: expected an executable in " +
                                    (bin_dir.empty() ? executable_dir() : bin_dir) + " or on PATH, got '" + p.exec + "'");
    std::vector<std::string> argv{path, "--config", rc.file, "--name", p.name, "--check"};
    for (const auto& s : sets) {
      argv.push_back("--set");
      argv.push_back(s);
    }
    std::string out, err;
    const int code = run_capture(argv, out, err);
    if (code != 0) {
      std::string line = first_line(err);
      const std::string prefix = fs::path(path).filename().string() + ": ";
      if (line.rfind(prefix, 0) == 0) line = line.substr(prefix.size());
      throw floe::core::ConfigError(line.empty() ? rc.file + ": processes." + p.name + ": --check failed with code " +
                                                       std::to_string(code)
                                                 : line);
    }
    const auto pos = out.find("reads:");
    if (pos != std::string::npos) {
      std::stringstream ss(first_line(out.substr(pos + 6)));
      for (std::string key; ss >> key;) known.insert(key);
    }
  }
  for (const auto& kv : doc.root()) {
    const std::string key = kv.first.as<std::string>();
    if (!known.count(key))
      throw floe::core::ConfigError(rc.file + ": " + key + ": expected a known key here (" +
                                    "run settings, a process block or a block a process reads), got an unknown key");
  }
}

}  // namespace

int check_config(const std::string& config_file, const std::vector<std::string>& sets, const std::string& bin_dir) {
  try {
    auto doc = floe::core::ConfigDocument::load_file(config_file);
    for (const auto& s : sets) doc.apply_override(s);
    const RunConfig rc = load_run_config(doc);
    validate(doc, rc, sets, bin_dir);
    std::cout << config_file << ": ok (" << rc.processes.size() << " processes)\n";
    return 0;
  } catch (const floe::core::InputError& e) {
    std::cerr << e.what() << "\n";
    return floe::core::kExitUsage;
  }
}

int launch(const LaunchOptions& options, const PostRunHook& post_run) {
  floe::core::ConfigDocument doc;
  RunConfig rc;
  try {
    doc = floe::core::ConfigDocument::load_file(options.config_file);
    for (const auto& s : options.sets) doc.apply_override(s);
    rc = load_run_config(doc);
    validate(doc, rc, options.sets, options.bin_dir);
  } catch (const floe::core::InputError& e) {
    std::cerr << e.what() << "\n";
    return floe::core::kExitUsage;
  }
  fs::path dir = options.out_dir.empty()
                     ? fs::path("runs") / (fs::path(options.config_file).stem().string() + "-" + stamp_now())
                     : fs::path(options.out_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    std::cerr << dir.string() << ": cannot create the run folder: " << ec.message() << "\n";
    return floe::core::kExitUsage;
  }
  write_file_atomic(dir / "config.yaml", "# effective configuration of this run (overrides applied)\n" + doc.dump() + "\n");
  Supervisor sup(options, doc, rc, dir);
  int code = 1;
  try {
    code = sup.run();
  } catch (const std::exception& e) {
    std::cerr << "[launch] error: " << e.what() << "\n";
  }
  if (post_run) {
    try {
      post_run(dir.string());
    } catch (const std::exception& e) {
      std::cerr << "[launch] post-run step failed: " << e.what() << "\n";
    }
  }
  return code;
}

}  // namespace floe::runtime
