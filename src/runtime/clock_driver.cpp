#include "floe/runtime/clock_driver.hpp"

#include <floe_msgs/process_status_t.hpp>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <stdexcept>

namespace floe::runtime {

namespace {

volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void on_stop_signal(int sig) { g_stop_signal = sig; }

}  // namespace

void install_stop_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a blocking select() returns EINTR at once
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool stop_signalled() { return g_stop_signal != 0; }

double steady_wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

floe_msgs::tick_t make_tick(std::int64_t seq, std::int64_t utime, bool final_tick, std::int64_t realtime_epoch_us,
                            const std::vector<Announcement>& manifest) {
  floe_msgs::tick_t msg{};
  msg.utime = utime;
  msg.seq = seq;
  msg.final_tick = final_tick;
  msg.realtime_epoch_us = realtime_epoch_us;
  msg.end_of_run = false;
  for (const auto& a : manifest) {
    msg.announced_publisher.push_back(a.publisher);
    msg.announced_channel.push_back(a.channel);
    msg.announced_count.push_back(a.count);
  }
  msg.num_announced = static_cast<std::int32_t>(manifest.size());
  return msg;
}

floe_msgs::tick_done_t make_tick_done(const floe_msgs::tick_t& tick, const std::string& name, std::int64_t next_due,
                                      const std::vector<Announcement>& published) {
  floe_msgs::tick_done_t done{};
  done.utime = tick.utime;
  done.seq = tick.seq;
  done.name = name;
  done.next_due_utime = next_due;
  for (const auto& a : published) {
    done.announced_channel.push_back(a.channel);
    done.announced_count.push_back(a.count);
  }
  done.num_announced = static_cast<std::int32_t>(published.size());
  return done;
}

std::vector<Announcement> announcements_of(const floe_msgs::tick_t& tick) {
  std::vector<Announcement> out;
  for (std::int32_t i = 0; i < tick.num_announced; ++i)
    out.push_back(Announcement{tick.announced_publisher[i], tick.announced_channel[i], tick.announced_count[i]});
  return out;
}

std::vector<Announcement> announcements_of(const floe_msgs::tick_done_t& done) {
  std::vector<Announcement> out;
  for (std::int32_t i = 0; i < done.num_announced; ++i)
    out.push_back(Announcement{done.name, done.announced_channel[i], done.announced_count[i]});
  return out;
}

void await_delivery(ClockHost& host, const RunConfig& run, std::int64_t seq, std::int64_t utime,
                    const std::vector<Announcement>& manifest) {
  const double resend_interval = std::min(0.005, run.clock.retry_interval_s / 10.0);
  const double started = steady_wall_seconds();
  std::map<std::string, double> asked;  // channel -> wall time of the last request
  while (true) {
    const ReceiptTracker::Check c = host.check_delivery(seq, manifest);
    if (c.incomplete.empty()) {
      host.delivery_complete(seq);
      return;
    }
    const double now_wall = steady_wall_seconds();
    for (const auto& channel : c.incomplete) {
      auto it = asked.find(channel);
      if (it == asked.end() || now_wall - it->second >= resend_interval) {
        host.request_resend(seq, utime, channel);
        asked[channel] = now_wall;
      }
    }
    if (stop_signalled()) return;
    if (now_wall - started > run.clock.barrier_timeout_s) {
      std::string names;
      for (const auto& channel : c.incomplete) names += (names.empty() ? "" : ", ") + channel;
      throw std::runtime_error("lockstep delivery: messages announced by tick " + std::to_string(seq) +
                               " still missing after " + std::to_string(run.clock.barrier_timeout_s) +
                               " s of re-requests: " + names);
    }
    host.wait_for_mail(resend_interval);
    host.heartbeat();
  }
}

std::string missing_names(const std::vector<std::string>& all, const std::function<bool(const std::string&)>& missing) {
  std::string out;
  for (const auto& n : all)
    if (missing(n)) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// ---- ParticipantBoard ---------------------------------------------------------

ParticipantBoard::ParticipantBoard(lcm::LCM& bus) : bus_(bus) {
  subscriptions_.push_back(bus_.subscribe(kTickDoneChannel, &ParticipantBoard::on_done, this));
  subscriptions_.push_back(bus_.subscribe(kStatusChannel, &ParticipantBoard::on_status, this));
  for (auto* s : subscriptions_) s->setQueueCapacity(0);
}

ParticipantBoard::~ParticipantBoard() {
  for (auto* s : subscriptions_) bus_.unsubscribe(s);
}

bool ParticipantBoard::answered(const std::string& name, std::int64_t seq) const {
  auto it = done_seq_.find(name);
  return it != done_seq_.end() && it->second >= seq;
}

std::int64_t ParticipantBoard::next_due(const std::string& name) const {
  auto it = next_due_.find(name);
  return it == next_due_.end() ? 0 : it->second;
}

std::vector<Announcement> ParticipantBoard::announced(const std::string& name, std::int64_t seq) const {
  const auto it = done_seq_.find(name);
  if (it == done_seq_.end() || it->second != seq) return {};
  return announced_.at(name);
}

void ParticipantBoard::on_done(const lcm::ReceiveBuffer*, const std::string&, const floe_msgs::tick_done_t* d) {
  auto it = done_seq_.find(d->name);
  if (it == done_seq_.end() || d->seq > it->second) {
    done_seq_[d->name] = d->seq;
    next_due_[d->name] = d->next_due_utime;
    announced_[d->name] = announcements_of(*d);
  }
}

void ParticipantBoard::on_status(const lcm::ReceiveBuffer*, const std::string&, const floe_msgs::process_status_t* s) {
  if (s->state == floe_msgs::process_status_t::READY || s->state == floe_msgs::process_status_t::RUNNING)
    ready_.insert(s->name);
  if (s->state == floe_msgs::process_status_t::FAILED) failed_.insert(s->name);
}

bool wait_for_participants(ClockHost& host, const ParticipantBoard& board, const RunConfig& run) {
  const auto participants = run.participants();
  const double deadline = steady_wall_seconds() + run.clock.startup_timeout_s;
  while (true) {
    const auto not_ready = [&](const std::string& p) { return !board.ready(p); };
    const std::string missing = missing_names(participants, not_ready);
    if (missing.empty()) return true;
    if (stop_signalled()) return false;
    if (steady_wall_seconds() > deadline)
      throw std::runtime_error("participants not ready after " + std::to_string(run.clock.startup_timeout_s) +
                               " s: " + missing);
    host.wait_for_mail(0.05);
    host.heartbeat();
  }
}

}  // namespace floe::runtime
