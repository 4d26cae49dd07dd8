// The clock drivers against a fake node and a scripted peer on one memq://
// bus: the peer plays the other side of the clock protocol (the master for a
// participant, a participant for the master).
#include <gtest/gtest.h>

#include <lcm/lcm-cpp.hpp>

#include <functional>
#include <memory>
#include <stdexcept>
#include <vector>

#include "floe/runtime/clock_driver.hpp"

namespace fr = floe::runtime;

namespace {

// A node with one periodic task; records when it ran.
class FakeNode : public fr::ClockHost {
 public:
  FakeNode(std::string name, std::shared_ptr<lcm::LCM> bus, std::int64_t period_us)
      : name_(std::move(name)), bus_(std::move(bus)), schedule_(period_us) {}

  const std::string& node_name() const override { return name_; }
  lcm::LCM& bus() override { return *bus_; }
  void deliver_before(std::int64_t, bool) override {}
  void run_due_tasks(std::int64_t utime) override {
    if (!schedule_.due(utime)) return;
    runs.push_back(utime);
    schedule_.mark_run(utime);
  }
  std::int64_t next_due() const override { return schedule_.next_due(); }
  bool wait_for_mail(double timeout_s) override {
    const bool got = bus_->handleTimeout(static_cast<int>(timeout_s * 1000)) > 0;
    if (peer) peer();  // the scripted other side answers between messages
    return got;
  }
  void on_time_started() override { ++started; }
  void heartbeat() override {}
  bool stop_requested() const override { return false; }
  const std::string& stop_reason() const override { return reason_; }
  void count_tick() override { ++ticks; }
  void publish_end_of_mission(std::int64_t utime, const std::string& text) override {
    end_utime = utime;
    end_text = text;
  }

  std::function<void()> peer;
  std::vector<std::int64_t> runs;
  int started = 0;
  int ticks = 0;
  std::int64_t end_utime = -1;
  std::string end_text;

 private:
  std::string name_;
  std::shared_ptr<lcm::LCM> bus_;
  fr::PeriodicSchedule schedule_;
  std::string reason_;
};

fr::RunConfig two_processes(double end_time_s, double barrier_timeout_s = 5.0) {
  fr::RunConfig run;
  run.clock.tick_s = 0.05;
  run.clock.end_time_s = end_time_s;
  run.clock.barrier_timeout_s = barrier_timeout_s;
  run.clock.retry_interval_s = 0.02;
  run.clock.startup_timeout_s = 5.0;
  run.clock.master = "m";
  fr::ProcessEntry m, p;
  m.name = "m";
  p.name = "p";
  run.processes = {m, p};
  return run;
}

template <class Msg>
struct Inbox {
  std::vector<Msg> messages;
  void on(const lcm::ReceiveBuffer*, const std::string&, const Msg* m) { messages.push_back(*m); }
};

void say_ready(lcm::LCM& bus, const std::string& name) {
  floe_msgs::process_status_t s{};
  s.name = name;
  s.state = floe_msgs::process_status_t::READY;
  bus.publish(fr::kStatusChannel, &s);
}

}  // namespace

TEST(ClockMessages, BuiltInOnePlace) {
  const floe_msgs::tick_t t = fr::make_tick(7, 350000, true, 42);
  EXPECT_EQ(t.seq, 7);
  EXPECT_EQ(t.utime, 350000);
  EXPECT_TRUE(t.final_tick);
  EXPECT_EQ(t.realtime_epoch_us, 42);
  const floe_msgs::tick_done_t d = fr::make_tick_done(t, "stp", 400000);
  EXPECT_EQ(d.seq, 7);
  EXPECT_EQ(d.utime, 350000);
  EXPECT_EQ(d.name, "stp");
  EXPECT_EQ(d.next_due_utime, 400000);
  const std::vector<std::string> all{"gp", "ltp", "stp"};
  EXPECT_EQ(fr::missing_names(all, [](const std::string& n) { return n != "ltp"; }), "gp, stp");
  EXPECT_EQ(fr::missing_names(all, [](const std::string&) { return false; }), "");
}

TEST(LockstepParticipant, AnswersEveryTickOnceAndRepeatsAnswersOnRequest) {
  auto bus = std::make_shared<lcm::LCM>("memq://");
  const fr::RunConfig run = two_processes(1.0);
  FakeNode node("p", bus, 200000);
  fr::LockstepParticipant driver(node, run);
  Inbox<floe_msgs::tick_done_t> done;
  bus->subscribe(fr::kTickDoneChannel, &Inbox<floe_msgs::tick_done_t>::on, &done);
  // The scripted master: after each answer the next tick at the node's next due
  // time; the first tick is sent twice, as a master re-requesting a lost answer.
  std::size_t answered = 0;
  bool repeated = false;
  node.peer = [&] {
    if (done.messages.size() == answered) return;
    answered = done.messages.size();
    const floe_msgs::tick_done_t& last = done.messages.back();
    if (!repeated) {
      repeated = true;
      const floe_msgs::tick_t again = fr::make_tick(last.seq, last.utime, false);
      bus->publish(fr::kTickChannel, &again);
      return;
    }
    const std::int64_t next = std::min<std::int64_t>(last.next_due_utime, 1000000);
    const floe_msgs::tick_t tick = fr::make_tick(last.seq + 1, next, next >= 1000000);
    bus->publish(fr::kTickChannel, &tick);
  };
  const floe_msgs::tick_t first = fr::make_tick(0, 0, false);
  bus->publish(fr::kTickChannel, &first);
  const fr::ClockOutcome outcome = driver.run();
  while (bus->handleTimeout(0) > 0) {  // the answer to the final tick
  }
  EXPECT_TRUE(outcome.normal_end);
  EXPECT_EQ(node.started, 1);
  EXPECT_EQ(node.runs, (std::vector<std::int64_t>{0, 200000, 400000, 600000, 800000, 1000000}));
  std::string seqs;
  for (const auto& d : done.messages) seqs += std::to_string(d.seq) + "@" + std::to_string(d.utime) + " ";
  ASSERT_EQ(done.messages.size(), 7u) << "six ticks, the first answered twice: " << seqs;
  EXPECT_EQ(done.messages[0].seq, 0);
  EXPECT_EQ(done.messages[1].seq, 0) << "the repeated answer";
  EXPECT_EQ(done.messages[1].next_due_utime, done.messages[0].next_due_utime);
  EXPECT_EQ(done.messages[2].next_due_utime, 400000);
  EXPECT_EQ(node.ticks, 6) << "a re-sent tick runs nothing";
}

TEST(LockstepMaster, AdvancesToTheEarliestDueTimeOfAnyone) {
  auto bus = std::make_shared<lcm::LCM>("memq://");
  const fr::RunConfig run = two_processes(1.0);
  FakeNode node("m", bus, 250000);
  fr::LockstepMaster driver(node, run);
  Inbox<floe_msgs::tick_t> ticks;
  bus->subscribe(fr::kTickChannel, &Inbox<floe_msgs::tick_t>::on, &ticks);
  // The scripted participant: due every 0.3 s, answers every tick once.
  fr::PeriodicSchedule p_schedule(300000);
  std::size_t seen = 0;
  say_ready(*bus, "p");
  node.peer = [&] {
    for (; seen < ticks.messages.size(); ++seen) {
      const floe_msgs::tick_t& t = ticks.messages[seen];
      if (seen > 0 && t.seq == ticks.messages[seen - 1].seq) continue;
      if (p_schedule.due(t.utime)) p_schedule.mark_run(t.utime);
      const floe_msgs::tick_done_t d = fr::make_tick_done(t, "p", p_schedule.next_due());
      bus->publish(fr::kTickDoneChannel, &d);
    }
  };
  const fr::ClockOutcome outcome = driver.run();
  EXPECT_TRUE(outcome.normal_end);
  std::vector<std::int64_t> times;
  for (const auto& t : ticks.messages)
    if (times.empty() || times.back() != t.utime) times.push_back(t.utime);
  // Master due at 0.25 s steps, participant at 0.3 s steps (on the 0.05 s tick grid).
  EXPECT_EQ(times, (std::vector<std::int64_t>{0, 250000, 300000, 500000, 600000, 750000, 900000, 1000000}));
  EXPECT_TRUE(ticks.messages.back().final_tick);
  EXPECT_EQ(node.runs, (std::vector<std::int64_t>{0, 250000, 500000, 750000, 1000000}));
  EXPECT_EQ(node.end_utime, 1000000);
  EXPECT_EQ(node.end_text, "end of mission at 1.000000 s");
}

TEST(LockstepMaster, NamesTheParticipantThatFallsSilent) {
  auto bus = std::make_shared<lcm::LCM>("memq://");
  const fr::RunConfig run = two_processes(1.0, 0.3);
  FakeNode node("m", bus, 250000);
  fr::LockstepMaster driver(node, run);
  Inbox<floe_msgs::tick_t> ticks;
  bus->subscribe(fr::kTickChannel, &Inbox<floe_msgs::tick_t>::on, &ticks);
  say_ready(*bus, "p");  // ready, but never answers a tick
  try {
    driver.run();
    FAIL() << "expected the barrier to time out";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("silent for"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("at tick 0: p"), std::string::npos) << e.what();
  }
  EXPECT_GE(ticks.messages.size(), 2u) << "the unanswered tick is re-sent";
}

TEST(LockstepMaster, NamesParticipantsThatNeverGetReady) {
  auto bus = std::make_shared<lcm::LCM>("memq://");
  fr::RunConfig run = two_processes(1.0);
  run.clock.startup_timeout_s = 0.2;
  FakeNode node("m", bus, 250000);
  fr::LockstepMaster driver(node, run);
  EXPECT_THROW(
      {
        try {
          driver.run();
        } catch (const std::runtime_error& e) {
          EXPECT_NE(std::string(e.what()).find("not ready after"), std::string::npos) << e.what();
          EXPECT_NE(std::string(e.what()).find(": p"), std::string::npos) << e.what();
          throw;
        }
      },
      std::runtime_error);
  EXPECT_TRUE(node.runs.empty()) << "time never started";
}

TEST(RealtimeLoop, RunsTasksOnTheWarpedWallClockAndBeaconsTheEpoch) {
  auto bus = std::make_shared<lcm::LCM>("memq://");
  fr::RunConfig run = two_processes(2.0);
  run.clock.mode = fr::ClockMode::Realtime;
  run.clock.time_warp = 10.0;
  run.processes.resize(1);  // the master alone
  FakeNode node("m", bus, 500000);
  fr::RealtimeLoop driver(node, run);
  Inbox<floe_msgs::tick_t> beacons;
  bus->subscribe(fr::kTickChannel, &Inbox<floe_msgs::tick_t>::on, &beacons);
  node.peer = [&] {};
  const fr::ClockOutcome outcome = driver.run();
  while (bus->handleTimeout(0) > 0) {
  }
  EXPECT_TRUE(outcome.normal_end);
  ASSERT_GE(node.runs.size(), 2u);
  EXPECT_LT(node.runs.front(), 500000) << "the first run is due at 0";
  EXPECT_EQ(node.runs.back(), 2000000) << "the end of the mission runs what is due then";
  for (std::size_t i = 1; i < node.runs.size(); ++i) EXPECT_GT(node.runs[i], node.runs[i - 1]);
  ASSERT_FALSE(beacons.messages.empty());
  EXPECT_NE(beacons.messages.front().realtime_epoch_us, 0);
  EXPECT_TRUE(beacons.messages.back().final_tick);
  EXPECT_EQ(node.end_text, "end of mission at 2.000000 s");
}
