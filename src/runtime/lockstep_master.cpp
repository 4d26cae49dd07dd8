#include <algorithm>
#include <stdexcept>

#include "floe/runtime/clock_driver.hpp"

namespace floe::runtime {

LockstepMaster::LockstepMaster(ClockHost& host, const RunConfig& run) : host_(host), run_(run), board_(host.bus()) {}

namespace {

// Every participant's announcement in its answer to tick `seq`, in name order.
std::vector<Announcement> answers_announced(const ParticipantBoard& board, const std::vector<std::string>& participants,
                                            std::int64_t seq) {
  std::vector<std::string> names = participants;
  std::sort(names.begin(), names.end());
  std::vector<Announcement> out;
  for (const auto& p : names)
    for (auto& a : board.announced(p, seq)) out.push_back(std::move(a));
  return out;
}

}  // namespace

ClockOutcome LockstepMaster::run() {
  const auto participants = run_.participants();
  if (!wait_for_participants(host_, board_, run_)) return ClockOutcome{false};
  host_.on_time_started();
  const ClockConfig& clock = run_.clock;
  const std::int64_t tick = clock.tick_us();
  const std::int64_t end = clock.end_utime();
  std::int64_t t = 0;
  std::int64_t seq = 0;
  // What the participants published answering the previous tick: announced
  // by this one, and needed here before this tick's mail is delivered.
  std::vector<Announcement> answered_announced;
  for (;; ++seq) {
    await_delivery(host_, run_, seq, t, answered_announced);
    host_.deliver_before(t, false);
    host_.run_due_tasks(t);
    const bool final_tick = t >= end || host_.stop_requested() || stop_signalled();
    std::vector<Announcement> manifest = answered_announced;
    for (auto& a : host_.close_publications(seq)) manifest.push_back(std::move(a));
    const floe_msgs::tick_t msg = make_tick(seq, t, final_tick, 0, manifest);
    host_.bus().publish(channels::kTick.name, &msg);
    host_.tick_seen(seq);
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
    answered_announced = answers_announced(board_, participants, seq);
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
  // What the last tick produced, complete, so that the node's finish sees everything.
  await_delivery(host_, run_, seq + 1, t, answered_announced);
  host_.deliver_before(0, true);
  confirm_end(participants, seq + 1, t, answered_announced);
  const bool signalled = stop_signalled();
  if (!signalled)
    host_.publish_end_of_mission(
        t, (host_.stop_requested() ? "mission ended early: " + host_.stop_reason() : std::string("end of mission")) +
               " at " + std::to_string(utime_to_seconds(t)) + " s");
  return ClockOutcome{!signalled};
}

// Every participant has answered the final tick; tell them, so that they
// exit. Each acknowledges (an answer to seq `end_seq`); an acknowledgement
// can be lost, so the confirmation is repeated until every participant has
// acknowledged or barrier_timeout has passed (the run is complete either way:
// only the participants' exits wait on it).
// The confirmation carries the final answers' announcements, for the
// recording's own check (participants do not check it).
void LockstepMaster::confirm_end(const std::vector<std::string>& participants, std::int64_t end_seq,
                                 std::int64_t utime, const std::vector<Announcement>& final_announced) {
  floe_msgs::tick_t msg = make_tick(end_seq, utime, true, 0, final_announced);
  msg.end_of_run = true;
  const double first_sent = steady_wall_seconds();
  double sent_at = -1e9;
  while (!stop_signalled()) {
    const auto unacknowledged = [&](const std::string& p) { return !board_.answered(p, end_seq); };
    if (missing_names(participants, unacknowledged).empty()) return;
    const double now_wall = steady_wall_seconds();
    if (now_wall - first_sent > run_.clock.barrier_timeout_s) return;
    if (now_wall - sent_at > run_.clock.retry_interval_s) {
      host_.bus().publish(channels::kTick.name, &msg);
      sent_at = now_wall;
    }
    host_.wait_for_mail(run_.clock.retry_interval_s);
    host_.heartbeat();
  }
}

}  // namespace floe::runtime
