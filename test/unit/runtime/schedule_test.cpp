#include <gtest/gtest.h>

#include <lcm/lcm-cpp.hpp>
#include <map>

#include "floe/runtime/process.hpp"
#include "floe/runtime/schedule.hpp"

using floe::runtime::PeriodicSchedule;

TEST(PeriodicSchedule, AbsoluteDeadlinesSkipMissedRuns) {
  PeriodicSchedule s(100, 0);
  EXPECT_TRUE(s.due(0));
  EXPECT_EQ(s.mark_run(0), 0);
  EXPECT_EQ(s.next_due(), 100);
  EXPECT_FALSE(s.due(99));
  // A run 2.5 periods late skips two deadlines and stays on the grid.
  EXPECT_EQ(s.mark_run(350), 2);
  EXPECT_EQ(s.next_due(), 400);
}

namespace {

class CountingProcess : public floe::runtime::Process {
 public:
  explicit CountingProcess(const floe::runtime::ProcessContext& ctx) : Process(ctx) {
    auto r = section();
    for (const std::string key : {"a", "b", "c", "d"}) {
      double rate = 1.0;
      r.optional(key, rate, floe::core::positive());
      add_task(key, rate, floe::runtime::period_for_rate(r, key, rate, run_config().clock),
               [this, key](std::int64_t) { ++runs[key]; });
    }
    r.finish();
  }
  std::map<std::string, int> runs;
};

}  // namespace

// Tasks at 50, 20, 5 and 0.5 Hz over 10 s of mission time, stepped on the
// lockstep grid (tick 0.01 s) as the master would step them.
TEST(RateScheduling, TasksFireTheRightNumberOfTimes) {
  auto doc = floe::core::ConfigDocument::from_string(
      "clock: {tick: 0.01, end_time: 10, master: p}\nprocesses: {p: {exec: x}}\np: {a: 50, b: 20, c: 5, d: 0.5}",
      "rates.yaml");
  auto lcm = std::make_shared<lcm::LCM>("memq://");
  floe::runtime::ProcessContext ctx(doc, "p", lcm);
  CountingProcess p(ctx);
  const std::int64_t end = 10'000'000;
  // Event-driven stepping: jump to the next due time each step.
  for (std::int64_t t = 0; t <= end;) t = std::min(p.step_to(t), end + 1);
  // t = 0 and t = 10 s both count: 10 s * rate + 1.
  EXPECT_EQ(p.runs["a"], 501);
  EXPECT_EQ(p.runs["b"], 201);
  EXPECT_EQ(p.runs["c"], 51);
  EXPECT_EQ(p.runs["d"], 6);
  // Stepping every tick gives the same counts.
  CountingProcess q(ctx);
  for (std::int64_t t = 0; t <= end; t += 10'000) q.step_to(t);
  EXPECT_EQ(q.runs, p.runs);
}
