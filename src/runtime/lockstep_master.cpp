#include <stdexcept>

#include "floe/runtime/clock_driver.hpp"

namespace floe::runtime {

LockstepMaster::LockstepMaster(ClockHost& host, const RunConfig& run) : host_(host), run_(run), board_(host.bus()) {}

ClockOutcome LockstepMaster::run() {
  const auto participants = run_.participants();
  if (!wait_for_participants(host_, board_, run_)) return ClockOutcome{false};
  host_.on_time_started();
  const ClockConfig& clock = run_.clock;
  const std::int64_t tick = clock.tick_us();
  const std::int64_t end = clock.end_utime();
  std::int64_t t = 0;
  for (std::int64_t seq = 0;; ++seq) {
    host_.deliver_before(t, false);
    host_.run_due_tasks(t);
    const bool final_tick = t >= end || host_.stop_requested() || stop_signalled();
    const floe_msgs::tick_t msg = make_tick(seq, t, final_tick);
    host_.bus().publish(channels::kTick.name, &msg);
    double sent_at = steady_wall_seconds();
    const double first_sent = sent_at;
    while (true) {
      const auto unanswered = [&](const std::string& p) { return !board_.answered(p, seq); };
      const std::string missing = missing_names(participants, unanswered);
      if (missing.empty()) break;
      for (const auto& p : participants)
        if (board_.failed(p)) throw std::runtime_error("lockstep participant '" + p + "' failed");
      const double now_wall = steady_wall_seconds();
      if (now_wall - first_sent > clock.barrier_timeout_s)
        throw std::runtime_error("lockstep participant(s) silent for " + std::to_string(clock.barrier_timeout_s) +
                                 " s at tick " + std::to_string(seq) + ": " + missing);
      if (now_wall - sent_at > clock.retry_interval_s) {
        host_.bus().publish(channels::kTick.name, &msg);  // re-request: a lost tick or tick_done
        sent_at = now_wall;
      }
      host_.wait_for_mail(clock.retry_interval_s);
      host_.heartbeat();
    }
    host_.count_tick();
    host_.heartbeat();
    if (final_tick) break;
    std::int64_t next = t + tick;
    if (clock.event_driven) {
      next = host_.next_due();
      for (const auto& p : participants) next = std::min(next, board_.next_due(p));
      next = std::max(next, t + tick);
      next = ((next + tick - 1) / tick) * tick;  // stay on the tick grid
    }
    t = std::min(next, end);
  }
  // Deliver what the last tick produced, so the node's finish sees everything.
  host_.deliver_before(0, true);
  const bool signalled = stop_signalled();
  if (!signalled)
    host_.publish_end_of_mission(
        t, (host_.stop_requested() ? "mission ended early: " + host_.stop_reason() : std::string("end of mission")) +
               " at " + std::to_string(utime_to_seconds(t)) + " s");
  return ClockOutcome{!signalled};
}

}  // namespace floe::runtime
