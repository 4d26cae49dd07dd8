// One pattern for every floe daemon.
//
// A process declares, in its constructor, with the channels of channels.hpp:
//   - typed handlers:   subscribe(channels::kVehicleState, [this](const floe_msgs::vehicle_state_t& m) { state_ = m; });
//     Handlers only store. They run in the process's own thread, just before
//     the tasks of a tick, never while a task runs.
//   - periodic tasks:   add_task("control", rate_hz, period_us, [this](std::int64_t utime) { ... });
//     Each task has its own rate; all tasks due at a tick see the same time
//     stamp `utime` (mission time, us). Deadlines are absolute.
//   - publications:     command_out_ = publishes(channels::kActuatorCommand);  ...  command_out_.publish(m);
//     A Publisher<Msg> publishes only its channel's type; the declaration
//     also lists the channel for --interface.
// A misspelt channel or a wrong message type does not compile.
//
// Clocks (clock.mode in the run config): lockstep (a master and
// participants) or realtime, driven by the classes of clock_driver.hpp, which
// see the process only as a ClockHost. In lockstep the visibility rule makes
// runs deterministic: a message stamped utime = t is delivered to tasks
// running at mission time > t, never at t itself, so every output of tick k
// is seen in tick k+1 by everyone, whatever order the network delivered it
// in; within one delivery batch messages are ordered by (utime, channel,
// arrival). In realtime mail is delivered as it comes; a task that ends after
// its next deadline counts an overrun, and late runs are not queued.
//
// Status: FLOE_STATUS (process_status_t) on every state change and once per
// wall second. SIGINT/SIGTERM: the current task finishes, a final STOPPED
// status goes out, exit 0. A fatal error: FAILED status, one line on stderr,
// exit 1. Configuration errors: one line, exit 2, before anything starts.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "floe/core/config.hpp"
#include "floe/core/random.hpp"
#include "floe/runtime/channels.hpp"
#include "floe/runtime/clock_driver.hpp"
#include "floe/runtime/run_config.hpp"
#include "floe/runtime/schedule.hpp"

namespace floe::runtime {

// What a process is given: the parsed run file, its own name, the bus.
class ProcessContext {
 public:
  ProcessContext(floe::core::ConfigDocument document, std::string name, std::shared_ptr<lcm::LCM> lcm);

  const floe::core::ConfigDocument& document() const { return document_; }
  const RunConfig& run() const { return run_; }
  const std::string& name() const { return name_; }
  lcm::LCM& lcm() const { return *lcm_; }
  std::shared_ptr<lcm::LCM> lcm_ptr() const { return lcm_; }

 private:
  floe::core::ConfigDocument document_;
  RunConfig run_;
  std::string name_;
  std::shared_ptr<lcm::LCM> lcm_;
};

struct TaskStats {
  std::string name;
  double rate_hz = 0;
  std::int64_t runs = 0;
  double last_duration_s = 0;
  double max_duration_s = 0;
  std::int64_t overruns = 0;
};

// Publishes messages of one type on one channel (Process::publishes). In
// lockstep each message is also recorded in the node's PublicationLedger, to
// be announced with the tick and sent again when a receiver misses it.
template <class Msg>
class Publisher {
 public:
  Publisher() = default;
  Publisher(std::shared_ptr<lcm::LCM> bus, std::string channel, PublicationLedger* ledger = nullptr)
      : bus_(std::move(bus)), channel_(std::move(channel)), ledger_(ledger) {}
  void publish(const Msg& msg) const {
    if (!ledger_) {
      bus_->publish(channel_, &msg);
      return;
    }
    const int size = msg.getEncodedSize();
    std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
    msg.encode(bytes.data(), 0, size);
    ledger_->record(channel_, bytes.data(), bytes.size());
    bus_->publish(channel_, bytes.data(), static_cast<unsigned>(size));
  }
  const std::string& channel() const { return channel_; }

 private:
  std::shared_ptr<lcm::LCM> bus_;
  std::string channel_;
  PublicationLedger* ledger_ = nullptr;
};

class Process : private ClockHost {
 public:
  explicit Process(const ProcessContext& context);
  virtual ~Process();
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  const std::string& name() const { return name_; }
  const RunConfig& run_config() const { return run_; }
  const floe::core::ConfigDocument& document() const { return document_; }
  // This process's block (the top-level key equal to its name); an empty map when absent.
  floe::core::ConfigReader section() const;
  bool is_master() const;
  bool lockstep() const { return run_.clock.mode == ClockMode::Lockstep; }
  // Mission time of the tick being processed (us).
  std::int64_t now() const { return now_; }
  // A seed for one random stream of this process, fixed by the run seed (floe::core::derive_seed).
  std::uint64_t seed(const std::string& purpose) const { return floe::core::derive_seed(run_.seed, name_ + "/" + purpose); }

  // ---- declarations (constructor of the derived class) ----
  template <class Msg>
  void subscribe(const Channel<Msg>& channel, std::function<void(const typename Channel<Msg>::Message&)> handler);
  template <class Msg>
  Publisher<Msg> publishes(const Channel<Msg>& channel) {
    publications_.push_back({channel.name, Msg::getTypeName()});
    return Publisher<Msg>(lcm_, channel.name, ledger_.get());
  }
  // rate_hz for the status message; period_us from period_for_rate() (schedule.hpp).
  void add_task(const std::string& name, double rate_hz, std::int64_t period_us, std::function<void(std::int64_t)> fn);

  // ---- while running ----
  void warn(const std::string& text);
  // A mission event on MISSION_EVENT (kind: floe_msgs::mission_event_t constants).
  void publish_event(std::int8_t kind, std::int8_t severity, const std::string& text, double value = 0.0,
                     const double* position = nullptr, int ridge = -1);
  // Ends the run early from inside a task (the master ends the mission).
  void request_stop(const std::string& reason);

  // Hooks for derived classes.
  virtual void on_ready() {}                      // after the first READY status, before time starts
  virtual void on_finish(bool /*normal_end*/) {}  // after the last tick or on a stop: write files, final messages

  // Runs until the mission ends or a stop signal. Returns the exit code.
  int run();

  // --interface: channels published and subscribed.
  std::string interface_text() const;

  // ---- for in-process tests: drive several processes on one memq:// bus ----
  // Delivers mail stamped before `utime` and runs every task due at or before
  // it. Returns the next time this process has work due.
  std::int64_t step_to(std::int64_t utime);
  std::int64_t next_due() const override;

 private:
  struct Task {
    std::string name;
    PeriodicSchedule schedule;
    std::function<void(std::int64_t)> fn;
  };
  struct Pending {
    std::int64_t utime;
    std::string channel;
    std::uint64_t arrival;
    std::function<void()> deliver;
  };
  struct Endpoint {
    std::string channel;
    std::string type;
  };

  template <class Msg>
  struct Subscription {
    Process* owner;
    std::string channel;
    std::function<void(const Msg&)> handler;
    void on_raw(const lcm::ReceiveBuffer* rbuf, const std::string& chan);
    // A message sent again (lockstep delivery): queued like one received, not counted as an arrival.
    void on_resent(const std::vector<std::uint8_t>& bytes);
  };

  // Queues a received message for delivery; `tracked`: filed as an arrival
  // for the lockstep delivery check.
  void enqueue(std::int64_t utime, const std::string& channel, std::function<void()> deliver, bool tracked = true);
  // faults.receive_loss: true when this message is to be dropped (counted).
  // `key` names the stream for the draw, `channel` the entry that applies.
  bool drop_injected(const std::string& key, const std::string& channel, std::int64_t utime);
  // Lockstep delivery: a receiver asks for, or a publisher sends again, announced messages.
  void on_resend_request(const lcm::ReceiveBuffer*, const std::string&, const floe_msgs::resend_request_t* r);
  void on_resend(const lcm::ReceiveBuffer*, const std::string&, const floe_msgs::resend_t* m);
  void apply_replacements();
  void publish_status(std::int8_t state, const std::string& error = "");
  double wall_seconds() const;
  int finish(int code, bool normal_end, const std::string& error);
  template <class Driver>
  ClockOutcome run_clock();

  // ClockHost: what the clock drivers see of this process.
  const std::string& node_name() const override { return name_; }
  lcm::LCM& bus() override { return *lcm_; }
  void deliver_before(std::int64_t utime, bool everything) override;
  void run_due_tasks(std::int64_t utime) override;
  bool wait_for_mail(double timeout_s) override;
  void on_time_started() override;
  void heartbeat() override;
  bool stop_requested() const override { return stop_requested_; }
  const std::string& stop_reason() const override { return stop_reason_; }
  void count_tick() override { ++ticks_; }
  void publish_end_of_mission(std::int64_t utime, const std::string& text) override;
  void tick_seen(std::int64_t seq) override;
  std::vector<Announcement> close_publications(std::int64_t seq) override;
  ReceiptTracker::Check check_delivery(std::int64_t seq, const std::vector<Announcement>& manifest) override;
  void request_resend(std::int64_t seq, std::int64_t utime, const std::string& channel) override;
  void delivery_complete(std::int64_t seq) override;

  std::string name_;
  floe::core::ConfigDocument document_;
  RunConfig run_;
  std::shared_ptr<lcm::LCM> lcm_;
  std::vector<Task> tasks_;
  std::vector<TaskStats> stats_;
  std::vector<Pending> pending_;
  std::uint64_t arrivals_ = 0;
  std::vector<Endpoint> publications_;
  Publisher<floe_msgs::process_status_t> status_out_;
  Publisher<floe_msgs::mission_event_t> event_out_;
  std::vector<Endpoint> subscriptions_;
  std::vector<std::shared_ptr<void>> subscription_objects_;
  std::vector<lcm::Subscription*> lcm_subscriptions_;
  std::int64_t now_ = 0;
  std::int64_t ticks_ = 0;
  std::int64_t warnings_ = 0;
  std::string last_warning_;
  std::int64_t event_seq_ = 0;
  std::int8_t state_ = 0;
  std::chrono::steady_clock::time_point wall_start_;
  double last_status_wall_ = -1e9;
  bool stop_requested_ = false;
  std::string stop_reason_;
  LossDraws loss_;  // faults.receive_loss on what this process receives
  // Lockstep delivery (runtime/delivery.hpp); null in realtime.
  std::unique_ptr<PublicationLedger> ledger_;
  std::unique_ptr<ReceiptTracker> receipts_;
  std::map<std::string, std::function<void(const std::vector<std::uint8_t>&)>> resent_delivery_;  // per channel
  std::map<std::pair<std::int64_t, std::string>, double> last_resent_wall_;  // (seq, channel) -> wall s
};

template <class Msg>
void Process::Subscription<Msg>::on_raw(const lcm::ReceiveBuffer* rbuf, const std::string& chan) {
  auto msg = std::make_shared<Msg>();
  if (msg->decode(rbuf->data, 0, rbuf->data_size) < 0) {
    owner->warn("cannot decode a message on " + chan + " as " + Msg::getTypeName());
    return;
  }
  if (owner->drop_injected(chan, chan, msg->utime)) return;  // faults.receive_loss
  auto h = handler;
  owner->enqueue(msg->utime, chan, [h, msg]() { h(*msg); });
}

template <class Msg>
void Process::Subscription<Msg>::on_resent(const std::vector<std::uint8_t>& bytes) {
  auto msg = std::make_shared<Msg>();
  if (msg->decode(bytes.data(), 0, static_cast<int>(bytes.size())) < 0) {
    owner->warn("cannot decode a message sent again on " + channel + " as " + Msg::getTypeName());
    return;
  }
  auto h = handler;
  owner->enqueue(msg->utime, channel, [h, msg]() { h(*msg); }, false);
}

template <class Msg>
void Process::subscribe(const Channel<Msg>& channel, std::function<void(const typename Channel<Msg>::Message&)> handler) {
  auto sub = std::make_shared<Subscription<Msg>>(Subscription<Msg>{this, channel.name, std::move(handler)});
  lcm::Subscription* raw = lcm_->subscribe(channel.name, &Subscription<Msg>::on_raw, sub.get());
  raw->setQueueCapacity(0);  // LCM's default (30 messages) silently drops bursts; a lockstep run must lose nothing
  lcm_subscriptions_.push_back(raw);
  if (receipts_) {
    receipts_->subscribe(channel.name);
    Subscription<Msg>* target = sub.get();
    resent_delivery_[channel.name] = [target](const std::vector<std::uint8_t>& bytes) { target->on_resent(bytes); };
  }
  subscription_objects_.push_back(sub);
  subscriptions_.push_back({channel.name, Msg::getTypeName()});
}

// Monotonic wall clock in seconds (arbitrary origin): for measuring and
// bounding solve times in the process layer. Algorithms never call it; they
// get it passed in (e.g. planning::SolverOptions::clock).
double wall_clock_seconds();

// Standard main for a floe daemon:
//   int main(int argc, char** argv) {
//     return floe::runtime::process_main<SimProcess>(argc, argv, "floe-sim", "REMUS-100 simulator ...");
//   }
// Options: --config FILE --name SECTION [--set key.path=value ...] [--lcm-url URL]
//          [--check] [--interface] [--help]
using ProcessFactory = std::function<std::unique_ptr<Process>(const ProcessContext&)>;
int process_main(int argc, char** argv, const std::string& program, const std::string& description,
                 const ProcessFactory& factory);

template <class P>
int process_main(int argc, char** argv, const std::string& program, const std::string& description) {
  return process_main(argc, argv, program, description,
                      [](const ProcessContext& ctx) { return std::make_unique<P>(ctx); });
}

}  // namespace floe::runtime
