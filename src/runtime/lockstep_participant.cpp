#include <stdexcept>

#include "floe/runtime/clock_driver.hpp"

namespace floe::runtime {

LockstepParticipant::LockstepParticipant(ClockHost& host, const RunConfig& run) : host_(host), run_(run) {
  subscription_ = host_.bus().subscribe(channels::kTick.name, &LockstepParticipant::on_tick, this);
  subscription_->setQueueCapacity(0);
}

LockstepParticipant::~LockstepParticipant() { host_.bus().unsubscribe(subscription_); }

// Called in the bus's order, so data taken off the bus after this belongs to
// the next tick's window (runtime/delivery.hpp).
void LockstepParticipant::on_tick(const lcm::ReceiveBuffer*, const std::string&, const floe_msgs::tick_t* t) {
  if (t->end_of_run) {
    ++end_of_run_;
    return;
  }
  host_.tick_seen(t->seq);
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
  bool finished = false;  // the final tick is answered; waiting for the master's end_of_run
  floe_msgs::tick_done_t last_done{};
  while (true) {
    if (stop_signalled()) return ClockOutcome{false};
    host_.wait_for_mail(clock.retry_interval_s);
    if (!finished && have_tick_ && tick_.seq > last_done_seq_) {
      if (!running) {
        host_.on_time_started();
        running = true;
      }
      const floe_msgs::tick_t tick = tick_;
      await_delivery(host_, run_, tick.seq, tick.utime, announcements_of(tick));
      if (stop_signalled()) return ClockOutcome{false};
      host_.deliver_before(tick.utime, false);
      host_.run_due_tasks(tick.utime);
      host_.count_tick();
      last_done = make_tick_done(tick, host_.node_name(), host_.next_due(), host_.close_publications(tick.seq + 1));
      host_.bus().publish(channels::kTickDone.name, &last_done);
      last_done_seq_ = tick.seq;
      last_tick_wall = steady_wall_seconds();
      finished = tick.final_tick;
    }
    if (resend_done_) {
      // The master re-requested a tick already answered: answer it again.
      resend_done_ = false;
      host_.bus().publish(channels::kTickDone.name, &last_done);
      last_tick_wall = steady_wall_seconds();
    }
    if (finished && end_of_run_ > 0) {
      acknowledge_end();
      host_.deliver_before(0, true);
      return ClockOutcome{true};
    }
    const double now_wall = steady_wall_seconds();
    if (!running && now_wall > startup_deadline)
      throw std::runtime_error("no tick from the time master '" + clock.master + "' within " +
                               std::to_string(clock.startup_timeout_s + clock.barrier_timeout_s) + " s");
    if (finished && now_wall - last_tick_wall > clock.barrier_timeout_s) {
      // The master heard the final answer but its end_of_run never arrived:
      // the mission itself is complete.
      host_.deliver_before(0, true);
      return ClockOutcome{true};
    }
    if (running && now_wall - last_tick_wall > clock.barrier_timeout_s)
      throw std::runtime_error("no tick from the time master '" + clock.master + "' for " +
                               std::to_string(clock.barrier_timeout_s) + " s");
    host_.heartbeat();
  }
}

// Acknowledges the master's end_of_run, again each time it is repeated (the
// master repeats it while an acknowledgement is missing), until it has been
// quiet for three retry intervals.
void LockstepParticipant::acknowledge_end() {
  floe_msgs::tick_t end = tick_;
  end.seq = last_done_seq_ + 1;
  const floe_msgs::tick_done_t ack = make_tick_done(end, host_.node_name(), kNever);
  int answered = 0;
  double quiet_since = steady_wall_seconds();
  while (!stop_signalled() && steady_wall_seconds() - quiet_since < 3 * run_.clock.retry_interval_s) {
    if (end_of_run_ > answered) {
      answered = end_of_run_;
      host_.bus().publish(channels::kTickDone.name, &ack);
      quiet_since = steady_wall_seconds();
    }
    host_.wait_for_mail(run_.clock.retry_interval_s);
  }
}

}  // namespace floe::runtime
