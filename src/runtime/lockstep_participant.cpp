#include <stdexcept>

#include "floe/runtime/clock_driver.hpp"

namespace floe::runtime {

LockstepParticipant::LockstepParticipant(ClockHost& host, const RunConfig& run) : host_(host), run_(run) {
  subscription_ = host_.bus().subscribe(channels::kTick.name, &LockstepParticipant::on_tick, this);
  subscription_->setQueueCapacity(0);
}

LockstepParticipant::~LockstepParticipant() { host_.bus().unsubscribe(subscription_); }

void LockstepParticipant::on_tick(const lcm::ReceiveBuffer*, const std::string&, const floe_msgs::tick_t* t) {
  if (!have_tick_ || t->seq >= tick_.seq) {
    tick_ = *t;
    have_tick_ = true;
  }
  if (t->seq == last_done_seq_) resend_done_ = true;
}

ClockOutcome LockstepParticipant::run() {
  const ClockConfig& clock = run_.clock;
  double last_tick_wall = steady_wall_seconds();
  const double startup_deadline = steady_wall_seconds() + clock.startup_timeout_s + clock.barrier_timeout_s;
  bool running = false;
  floe_msgs::tick_done_t last_done{};
  while (true) {
    if (stop_signalled()) return ClockOutcome{false};
    host_.wait_for_mail(clock.retry_interval_s);
    if (have_tick_ && tick_.seq > last_done_seq_) {
      if (!running) {
        host_.on_time_started();
        running = true;
      }
      const floe_msgs::tick_t tick = tick_;
      host_.deliver_before(tick.utime, false);
      host_.run_due_tasks(tick.utime);
      host_.count_tick();
      last_done = make_tick_done(tick, host_.node_name(), host_.next_due());
      host_.bus().publish(channels::kTickDone.name, &last_done);
      last_done_seq_ = tick.seq;
      last_tick_wall = steady_wall_seconds();
      if (tick.final_tick) {
        host_.deliver_before(0, true);
        return ClockOutcome{true};
      }
    }
    if (resend_done_) {
      // The master re-requested a tick already answered: answer it again.
      resend_done_ = false;
      host_.bus().publish(channels::kTickDone.name, &last_done);
      last_tick_wall = steady_wall_seconds();
    }
    const double now_wall = steady_wall_seconds();
    if (!running && now_wall > startup_deadline)
      throw std::runtime_error("no tick from the time master '" + clock.master + "' within " +
                               std::to_string(clock.startup_timeout_s + clock.barrier_timeout_s) + " s");
    if (running && now_wall - last_tick_wall > clock.barrier_timeout_s)
      throw std::runtime_error("no tick from the time master '" + clock.master + "' for " +
                               std::to_string(clock.barrier_timeout_s) + " s");
    host_.heartbeat();
  }
}

}  // namespace floe::runtime
