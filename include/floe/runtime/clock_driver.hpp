// The three clocks a floe process can run on, each a class of its own. The
// node they drive (a Process, or a fake in the tests) is seen only through
// ClockHost: deliver mail, run the tasks due, say when work is due next.
//
//   LockstepMaster       the time master (clock.master) in lockstep: publishes
//                        FLOE_TICK {seq, utime, manifest}, waits until every
//                        participant has answered FLOE_TICK_DONE for that seq
//                        (re-sending the tick every retry_interval: a lost tick
//                        or answer), then advances to the earliest time anyone
//                        has work due (event_driven) or by one tick. A
//                        participant silent for barrier_timeout, or one that
//                        reports FAILED, fails the run, named. After the final
//                        tick it confirms the end (end_of_run), so that no
//                        participant exits before its last answer was heard.
//   LockstepParticipant  answers each new tick: waits until it holds every
//                        message the tick announces (runtime/delivery.hpp),
//                        delivers its mail stamped before the tick, runs the
//                        tasks due, publishes TICK_DONE with its next due time
//                        and what it published; a re-sent tick it already
//                        answered is answered again without running anything.
//   RealtimeLoop         mission time = (wall clock - epoch) * time_warp; the
//                        master (or a process without one) chooses the epoch and
//                        beacons it in FLOE_TICK twice per wall second, the
//                        others take it from there. Mail is delivered as it comes.
//
// Every driver returns how the run ended, or throws std::runtime_error (one
// line) when the clock protocol fails; Process::run turns both into the final
// status and the exit code.
#pragma once

#include <floe_msgs/tick_done_t.hpp>
#include <floe_msgs/tick_t.hpp>

#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "floe/runtime/channels.hpp"
#include "floe/runtime/delivery.hpp"
#include "floe/runtime/run_config.hpp"
#include "floe/runtime/schedule.hpp"

namespace floe::runtime {

// What a clock driver needs of the node it drives.
class ClockHost {
 public:
  virtual ~ClockHost() = default;
  virtual const std::string& node_name() const = 0;
  virtual lcm::LCM& bus() = 0;
  // Delivers the mail stamped before `utime` (all of it with `everything`).
  virtual void deliver_before(std::int64_t utime, bool everything) = 0;
  // Runs every task due at or before `utime`; mission time is then `utime`.
  virtual void run_due_tasks(std::int64_t utime) = 0;
  // The next mission time this node has work due (kNever: none).
  virtual std::int64_t next_due() const = 0;
  // Waits up to timeout_s (wall) for one message on the bus and handles it.
  virtual bool wait_for_mail(double timeout_s) = 0;
  // Status: RUNNING once time has started; a heartbeat once per wall second.
  virtual void on_time_started() = 0;
  virtual void heartbeat() = 0;
  // A task asked to end the run (Process::request_stop), and why.
  virtual bool stop_requested() const = 0;
  virtual const std::string& stop_reason() const = 0;
  // One tick processed (for the status's tick count).
  virtual void count_tick() = 0;
  // The master's END_OF_MISSION event, stamped `utime`.
  virtual void publish_end_of_mission(std::int64_t utime, const std::string& text) = 0;

  // Lockstep delivery (runtime/delivery.hpp). The defaults are a node that
  // publishes and subscribes nothing.
  // A tick with this seq was seen (participant) or sent (master).
  virtual void tick_seen(std::int64_t /*seq*/) {}
  // What this node published since the last call, announced under `seq`.
  virtual std::vector<Announcement> close_publications(std::int64_t /*seq*/) { return {}; }
  // Window `seq` against its manifest; what is still missing.
  virtual ReceiptTracker::Check check_delivery(std::int64_t /*seq*/, const std::vector<Announcement>& /*manifest*/) {
    return {};
  }
  // Asks the publishers of `channel` for their messages announced under `seq`.
  virtual void request_resend(std::int64_t /*seq*/, std::int64_t /*utime*/, const std::string& /*channel*/) {}
  // Window `seq` and older are delivered.
  virtual void delivery_complete(std::int64_t /*seq*/) {}
};

// SIGINT/SIGTERM: a driver finishes the current tick and ends (not a normal end).
void install_stop_signal_handlers();
bool stop_signalled();
// Wall clock for the clock protocol's timeouts (s, steady, arbitrary origin).
double steady_wall_seconds();

// The clock protocol's messages, built in one place.
floe_msgs::tick_t make_tick(std::int64_t seq, std::int64_t utime, bool final_tick, std::int64_t realtime_epoch_us = 0,
                            const std::vector<Announcement>& manifest = {});
floe_msgs::tick_done_t make_tick_done(const floe_msgs::tick_t& tick, const std::string& name, std::int64_t next_due,
                                      const std::vector<Announcement>& published = {});
// The manifest a tick carries, and what an answer announces.
std::vector<Announcement> announcements_of(const floe_msgs::tick_t& tick);
std::vector<Announcement> announcements_of(const floe_msgs::tick_done_t& done);

// Lockstep delivery, step 3 (runtime/delivery.hpp): returns once the node
// holds every message `manifest` announces under `seq` on the channels it
// subscribes to, asking again for what is missing (at once, then every
// resend interval: retry_interval / 10, at most 5 ms). Throws, naming the
// channels, after barrier_timeout; returns early on a stop signal.
void await_delivery(ClockHost& host, const RunConfig& run, std::int64_t seq, std::int64_t utime,
                    const std::vector<Announcement>& manifest);
// "a, b" of the names in `all` for which `missing` holds.
std::string missing_names(const std::vector<std::string>& all, const std::function<bool(const std::string&)>& missing);

struct ClockOutcome {
  bool normal_end = false;  // the mission ran to its end (or a task ended it); false: stopped by a signal
};

// What the master hears from its participants.
class ParticipantBoard {
 public:
  explicit ParticipantBoard(lcm::LCM& bus);
  ~ParticipantBoard();
  ParticipantBoard(const ParticipantBoard&) = delete;
  ParticipantBoard& operator=(const ParticipantBoard&) = delete;
  bool ready(const std::string& name) const { return ready_.count(name) > 0; }
  bool failed(const std::string& name) const { return failed_.count(name) > 0; }
  bool answered(const std::string& name, std::int64_t seq) const;
  std::int64_t next_due(const std::string& name) const;
  // What `name` announced in its answer to tick `seq` (empty when not answered).
  std::vector<Announcement> announced(const std::string& name, std::int64_t seq) const;

 private:
  void on_done(const lcm::ReceiveBuffer*, const std::string&, const floe_msgs::tick_done_t* d);
  void on_status(const lcm::ReceiveBuffer*, const std::string&, const floe_msgs::process_status_t* s);
  lcm::LCM& bus_;
  std::vector<lcm::Subscription*> subscriptions_;
  std::map<std::string, std::int64_t> done_seq_;  // participant -> highest seq answered
  std::map<std::string, std::int64_t> next_due_;  // participant -> its next due time
  std::map<std::string, std::vector<Announcement>> announced_;  // participant -> its latest answer's
  std::set<std::string> ready_, failed_;
};

// Waits (up to clock.startup_timeout) until every participant has said READY
// or RUNNING. False when a stop signal came first; throws naming the missing.
bool wait_for_participants(ClockHost& host, const ParticipantBoard& board, const RunConfig& run);

class LockstepMaster {
 public:
  LockstepMaster(ClockHost& host, const RunConfig& run);
  ClockOutcome run();

 private:
  void confirm_end(const std::vector<std::string>& participants, std::int64_t end_seq, std::int64_t utime,
                   const std::vector<Announcement>& final_announced);
  ClockHost& host_;
  const RunConfig& run_;
  ParticipantBoard board_;
};

class LockstepParticipant {
 public:
  LockstepParticipant(ClockHost& host, const RunConfig& run);
  ~LockstepParticipant();
  LockstepParticipant(const LockstepParticipant&) = delete;
  LockstepParticipant& operator=(const LockstepParticipant&) = delete;
  ClockOutcome run();

 private:
  void on_tick(const lcm::ReceiveBuffer*, const std::string&, const floe_msgs::tick_t* t);
  ClockHost& host_;
  const RunConfig& run_;
  lcm::Subscription* subscription_ = nullptr;
  bool have_tick_ = false;
  floe_msgs::tick_t tick_{};
  std::int64_t last_done_seq_ = -1;
  bool resend_done_ = false;
  int end_of_run_ = 0;  // end_of_run ticks seen: the master confirmed the end
  void acknowledge_end();
};

class RealtimeLoop {
 public:
  RealtimeLoop(ClockHost& host, const RunConfig& run);
  ~RealtimeLoop();
  RealtimeLoop(const RealtimeLoop&) = delete;
  RealtimeLoop& operator=(const RealtimeLoop&) = delete;
  ClockOutcome run();

 private:
  void on_tick(const lcm::ReceiveBuffer*, const std::string&, const floe_msgs::tick_t* t);
  ClockHost& host_;
  const RunConfig& run_;
  bool master_;
  std::unique_ptr<ParticipantBoard> board_;  // the master's
  lcm::Subscription* subscription_ = nullptr;
  std::int64_t epoch_us_ = 0;     // from the master's beacon
  bool have_beacon_ = false;
  std::int64_t latest_seq_ = 0;
  bool master_final_ = false;     // the master's latest beacon is its final one
};

}  // namespace floe::runtime
