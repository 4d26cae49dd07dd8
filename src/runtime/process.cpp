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
      loss_(run_.faults, run_.seed, name_) {
  if (lockstep()) {
    ledger_ = std::make_unique<PublicationLedger>();
    receipts_ = std::make_unique<ReceiptTracker>();
    for (auto* s : {lcm_->subscribe(channels::kResendRequest.name, &Process::on_resend_request, this),
                    lcm_->subscribe(channels::kResend.name, &Process::on_resend, this)}) {
      s->setQueueCapacity(0);
      lcm_subscriptions_.push_back(s);
    }
  }
  // FLOE_STATUS is timed by the wall clock: never announced (runtime/delivery.hpp).
  publications_.push_back({channels::kStatus.name, floe_msgs::process_status_t::getTypeName()});
  status_out_ = Publisher<floe_msgs::process_status_t>(lcm_, channels::kStatus.name);
  event_out_ = publishes(channels::kMissionEvent);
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
  event_out_.publish(e);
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

bool Process::drop_injected(const std::string& key, const std::string& channel, std::int64_t utime) {
  if (!loss_.drop(key, channel, utime)) return false;
  if (loss_.dropped() == 1)
    warn("fault injection: dropping received messages (faults.receive_loss; first on " + channel + ")");
  return true;
}

void Process::enqueue(std::int64_t utime, const std::string& channel, std::function<void()> deliver, bool tracked) {
  const std::uint64_t arrival = arrivals_++;
  pending_.push_back(Pending{utime, channel, arrival, std::move(deliver)});
  if (tracked && receipts_) receipts_->arrive(channel, arrival);
}

// ---- lockstep delivery (runtime/delivery.hpp) ---------------------------------

void Process::tick_seen(std::int64_t seq) {
  if (receipts_) receipts_->tick_seen(seq);
}

std::vector<Announcement> Process::close_publications(std::int64_t seq) {
  return ledger_ ? ledger_->close(seq, name_) : std::vector<Announcement>{};
}

ReceiptTracker::Check Process::check_delivery(std::int64_t seq, const std::vector<Announcement>& manifest) {
  return receipts_ ? receipts_->check(seq, manifest, name_) : ReceiptTracker::Check{};
}

void Process::request_resend(std::int64_t seq, std::int64_t utime, const std::string& channel) {
  floe_msgs::resend_request_t r{};
  r.utime = utime;
  r.seq = seq;
  r.requester = name_;
  r.channel = channel;
  lcm_->publish(channels::kResendRequest.name, &r);
}

void Process::delivery_complete(std::int64_t seq) {
  if (receipts_) receipts_->forget_through(seq);
}

// A publisher answers a request for its announced messages of (seq, channel),
// at most once per 2 ms wall for the same pair: several receivers missing
// the same set ask at once, and one broadcast answer serves them all.
void Process::on_resend_request(const lcm::ReceiveBuffer*, const std::string&, const floe_msgs::resend_request_t* r) {
  if (!ledger_ || r->requester == name_) return;
  const auto* messages = ledger_->find(r->seq, r->channel);
  if (!messages) return;
  const double now_wall = wall_seconds();
  double& last = last_resent_wall_[{r->seq, r->channel}];
  if (last > 0 && now_wall - last < 0.002) return;
  last = now_wall;
  while (last_resent_wall_.size() > 64) last_resent_wall_.erase(last_resent_wall_.begin());
  floe_msgs::resend_t m{};
  m.utime = r->utime;
  m.seq = r->seq;
  m.publisher = name_;
  m.channel = r->channel;
  m.count = static_cast<std::int32_t>(messages->size());
  for (std::size_t i = 0; i < messages->size(); ++i) {
    m.index = static_cast<std::int32_t>(i);
    m.data = (*messages)[i];
    m.size = static_cast<std::int32_t>(m.data.size());
    lcm_->publish(channels::kResend.name, &m);
  }
}

void Process::on_resend(const lcm::ReceiveBuffer*, const std::string&, const floe_msgs::resend_t* m) {
  if (!receipts_ || m->publisher == name_ || !resent_delivery_.count(m->channel)) return;
  // A message sent again can be lost too (faults.receive_loss of its channel).
  if (drop_injected(std::string(channels::kResend.name) + "/" + m->channel, m->channel, m->utime)) return;
  if (receipts_->accept_resend(m->seq, m->publisher, m->channel, m->index, m->count, m->data)) apply_replacements();
}

// A window's channel complete again from resends: what had arrived of it is
// dropped, and the announced set is queued in publication order.
void Process::apply_replacements() {
  for (auto& r : receipts_->take_replacements()) {
    const std::set<std::uint64_t> discard(r.discard.begin(), r.discard.end());
    pending_.erase(std::remove_if(pending_.begin(), pending_.end(),
                                  [&](const Pending& p) { return p.channel == r.channel && discard.count(p.arrival); }),
                   pending_.end());
    const auto& deliver = resent_delivery_.at(r.channel);
    for (const auto& bytes : r.messages) deliver(bytes);
  }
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
  status_out_.publish(s);
  last_status_wall_ = wall_seconds();
}

void Process::heartbeat() {
  if (wall_seconds() - last_status_wall_ >= 1.0) publish_status(state_);
}

bool Process::wait_for_mail(double timeout_s) {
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

void Process::on_time_started() { publish_status(floe_msgs::process_status_t::RUNNING); }

void Process::publish_end_of_mission(std::int64_t utime, const std::string& text) {
  now_ = utime;
  publish_event(floe_msgs::mission_event_t::END_OF_MISSION, floe_msgs::mission_event_t::SEV_INFO, text);
}

// The driver subscribes to the clock protocol before READY goes out, so no
// answer to it is missed.
template <class Driver>
ClockOutcome Process::run_clock() {
  Driver driver(*this, run_);
  publish_status(floe_msgs::process_status_t::READY);
  on_ready();
  return driver.run();
}

int Process::run() {
  install_stop_signal_handlers();
  try {
    const ClockOutcome outcome = !lockstep()   ? run_clock<RealtimeLoop>()
                                 : is_master() ? run_clock<LockstepMaster>()
                                               : run_clock<LockstepParticipant>();
    return finish(0, outcome.normal_end, "");
  } catch (const std::exception& e) {
    return finish(1, false, e.what());
  }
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
