#include <algorithm>
#include <chrono>
#include <memory>
#include <stdexcept>

#include "floe/runtime/clock_driver.hpp"

namespace floe::runtime {

namespace {

std::int64_t system_now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

RealtimeLoop::RealtimeLoop(ClockHost& host, const RunConfig& run)
    : host_(host), run_(run), master_(run.clock.master == host.node_name()) {
  if (master_) {
    board_ = std::make_unique<ParticipantBoard>(host_.bus());
  } else {
    subscription_ = host_.bus().subscribe(channels::kTick.name, &RealtimeLoop::on_tick, this);
    subscription_->setQueueCapacity(0);
  }
}

RealtimeLoop::~RealtimeLoop() {
  if (subscription_) host_.bus().unsubscribe(subscription_);
}

void RealtimeLoop::on_tick(const lcm::ReceiveBuffer*, const std::string&, const floe_msgs::tick_t* t) {
  if (!have_beacon_ || t->seq >= latest_seq_) {
    latest_seq_ = t->seq;
    have_beacon_ = true;
    master_final_ = t->final_tick;
  }
  if (t->realtime_epoch_us != 0) epoch_us_ = t->realtime_epoch_us;
}

ClockOutcome RealtimeLoop::run() {
  const ClockConfig& clock = run_.clock;
  const bool has_master = run_.find(clock.master) != nullptr;
  std::int64_t epoch = 0;
  std::int64_t beacon_seq = 0;
  if (master_ || !has_master) {
    if (master_ && !wait_for_participants(host_, *board_, run_)) return ClockOutcome{false};
    epoch = system_now_us();
  } else {
    const double deadline = steady_wall_seconds() + clock.startup_timeout_s + clock.barrier_timeout_s;
    while (epoch_us_ == 0) {
      if (stop_signalled()) return ClockOutcome{false};
      if (steady_wall_seconds() > deadline)
        throw std::runtime_error("no clock epoch from the time master '" + clock.master + "'");
      host_.wait_for_mail(0.05);
      host_.heartbeat();
    }
    epoch = epoch_us_;
  }
  host_.on_time_started();
  const std::int64_t end = clock.end_utime();
  double last_beacon_wall = -1e9;
  auto mission_now = [&]() {
    const double elapsed_us = static_cast<double>(system_now_us() - epoch) * clock.time_warp;
    return std::max<std::int64_t>(0, static_cast<std::int64_t>(elapsed_us));
  };
  std::int64_t t = 0;
  while (true) {
    if (stop_signalled() || host_.stop_requested()) return ClockOutcome{false};
    t = std::min(mission_now(), end);
    if (master_ && steady_wall_seconds() - last_beacon_wall >= 0.5) {
      const floe_msgs::tick_t beacon = make_tick(beacon_seq++, t, t >= end, epoch);
      host_.bus().publish(channels::kTick.name, &beacon);
      last_beacon_wall = steady_wall_seconds();
    }
    host_.deliver_before(0, true);
    host_.run_due_tasks(t);
    host_.count_tick();
    if (t >= end && master_) {
      const floe_msgs::tick_t last = make_tick(beacon_seq++, t, true, epoch);
      host_.bus().publish(channels::kTick.name, &last);
    }
    if (t >= end || master_final_) break;
    // Sleep on the bus until the next deadline (in wall time).
    const std::int64_t next = std::min(host_.next_due(), end);
    const double wait_s = static_cast<double>(next - mission_now()) * 1e-6 / clock.time_warp;
    const double capped = std::min(wait_s, 0.2);
    if (capped > 0) host_.wait_for_mail(capped);
    while (host_.wait_for_mail(0.0)) {
    }
    host_.heartbeat();
  }
  host_.deliver_before(0, true);
  if (master_) host_.publish_end_of_mission(t, "end of mission at " + std::to_string(utime_to_seconds(t)) + " s");
  return ClockOutcome{true};
}

}  // namespace floe::runtime
