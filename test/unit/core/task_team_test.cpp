// floe::core::TaskTeam: every part finishes once per run and the winner's
// outputs stand, run() returns without waiting for a stalled helper (the
// caller runs the parts nobody started, and overtakes a part a helper is
// stuck in), a job stays alive while a helper still uses it, and the helpers
// run the parts of a stalled caller.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <thread>
#include <vector>

#include "floe/core/task_team.hpp"

namespace {

using floe::core::TaskTeam;

// out[thread][part] = value(part); counts every run of a part; an optional
// stall inside a helper's part.
struct RecordJob final : TaskTeam::Job {
  explicit RecordJob(int threads, int max_parts)
      : out(static_cast<std::size_t>(threads), std::vector<long>(static_cast<std::size_t>(max_parts), -1)),
        runs(static_cast<std::size_t>(max_parts)) {}
  static long value(int part, long salt) { return 1000 * salt + part * part; }
  void run_part(int part, int thread) override {
    if (inside_helper && thread > 0) inside_helper(thread);
    volatile double x = 0;  // uneven work: the threads finish in varying order
    for (int i = 0; i < 40 * (part + 1); ++i) x = x + i;
    out[static_cast<std::size_t>(thread)][static_cast<std::size_t>(part)] = value(part, salt);
    runs[static_cast<std::size_t>(part)].fetch_add(1);
  }
  long result(int part) const {
    return out[static_cast<std::size_t>(winner(part))][static_cast<std::size_t>(part)];
  }
  void reset(long s) {
    salt = s;
    for (auto& r : runs) r = 0;
  }
  std::vector<std::vector<long>> out;
  std::vector<std::atomic<int>> runs;
  long salt = 0;
  void (*inside_helper)(int thread) = nullptr;
};

TEST(TaskTeam, EveryPartFinishedAndTheWinnersOutputsStand) {
  TaskTeam team(3);
  EXPECT_EQ(team.helpers(), 3);
  auto job = std::make_shared<RecordJob>(4, 9);
  for (int round = 0; round < 2000; ++round) {
    const int parts = 1 + round % 9;  // fewer and more parts than threads
    job->reset(round);
    team.run(parts, job);
    for (int p = 0; p < parts; ++p) {
      ASSERT_GE(job->winner(p), 0) << "round " << round << " part " << p;
      ASSERT_LE(job->winner(p), 3);
      ASSERT_EQ(job->result(p), RecordJob::value(p, round)) << "round " << round << " part " << p;
      ASSERT_GE(job->runs[static_cast<std::size_t>(p)].load(), 1);
    }
    // A part overtaken by the caller may still be running on a helper: the
    // job is reused only once the team has let go of it.
    if (job.use_count() > 1) job = std::make_shared<RecordJob>(4, 9);
  }
  team.run(0, job);  // no part: nothing runs
}

TEST(TaskTeam, NoHelpersRunsEverythingOnTheCaller) {
  TaskTeam team(0);
  auto job = std::make_shared<RecordJob>(1, 4);
  team.run(4, job);
  for (int p = 0; p < 4; ++p) {
    EXPECT_EQ(job->winner(p), 0);
    EXPECT_EQ(job->result(p), RecordJob::value(p, 0));
  }
}

// The helpers stop before every claim until released: the caller runs every
// part and returns without them.
std::atomic<bool> g_helpers_released{false};
void stall_helpers(int thread, int part) {
  if (thread == 0 || part >= 0) return;
  while (!g_helpers_released.load()) std::this_thread::yield();
}

TEST(TaskTeam, CallerRunsThePartsAStalledHelperHasNotStarted) {
  TaskTeam team(2);
  g_helpers_released = false;
  team.set_claim_hook(stall_helpers);
  auto job = std::make_shared<RecordJob>(3, 7);
  team.run(7, job);
  for (int p = 0; p < 7; ++p) {
    EXPECT_EQ(job->winner(p), 0);
    EXPECT_EQ(job->result(p), RecordJob::value(p, 0));
    EXPECT_EQ(job->runs[static_cast<std::size_t>(p)].load(), 1);
  }
  EXPECT_EQ(team.parts_won_by_helpers(), 0u);
  EXPECT_EQ(team.parts_overtaken(), 0u);
  g_helpers_released = true;
  team.set_claim_hook(nullptr);
}

// A helper stuck inside its part (descheduled while computing): the caller
// waits before its first claim until a helper is inside one, then claims the
// rest and runs the stuck part itself; run() returns while the helper is
// still stuck, and the job stays alive until the helper lets go of it.
std::atomic<bool> g_helper_inside{false};
std::atomic<bool> g_helper_released{false};
void stuck_inside(int) {
  g_helper_inside = true;
  while (!g_helper_released.load()) std::this_thread::yield();
}
void caller_waits_for_a_stuck_helper(int thread, int part) {
  if (thread != 0 || part >= 0) return;
  while (!g_helper_inside.load()) std::this_thread::yield();
}

TEST(TaskTeam, CallerOvertakesThePartAStuckHelperIsIn) {
  TaskTeam team(1);
  g_helper_inside = false;
  g_helper_released = false;
  auto job = std::make_shared<RecordJob>(2, 5);
  job->inside_helper = stuck_inside;
  team.set_claim_hook(caller_waits_for_a_stuck_helper);
  team.run(5, job);
  team.set_claim_hook(nullptr);
  for (int p = 0; p < 5; ++p) {
    EXPECT_EQ(job->winner(p), 0) << p;
    EXPECT_EQ(job->result(p), RecordJob::value(p, 0)) << p;
  }
  EXPECT_EQ(team.parts_overtaken(), 1u);
  EXPECT_EQ(team.parts_won_by_helpers(), 0u);
  EXPECT_GT(job.use_count(), 1);  // the team keeps it for the stuck helper
  const std::weak_ptr<RecordJob> weak = job;
  job->inside_helper = nullptr;  // a plain field the stuck helper no longer reads
  job.reset();
  EXPECT_FALSE(weak.expired());
  g_helper_released = true;
  // Runs of other jobs let the old one go once the helper has finished it
  // (a run releases the jobs no helper uses any more).
  auto other = std::make_shared<RecordJob>(2, 2);
  for (long i = 0; !weak.expired() && i < 10000000; ++i) {
    team.run(2, other);
    if (other.use_count() > 1) other = std::make_shared<RecordJob>(2, 2);
    std::this_thread::yield();
  }
  EXPECT_TRUE(weak.expired());
}

// The caller stops before its first claim until every part has finished:
// then the helpers ran all of them.
std::atomic<RecordJob*> g_watched{nullptr};
void stall_caller(int thread, int part) {
  if (thread != 0 || part >= 0) return;
  const RecordJob* job = g_watched.load();
  for (;;) {
    int finished = 0;
    for (const auto& r : job->runs) finished += r.load();
    if (finished == job->parts()) return;
    std::this_thread::yield();
  }
}

TEST(TaskTeam, HelpersRunThePartsAStalledCallerHasNotStarted) {
  TaskTeam team(2);
  team.set_claim_hook(stall_caller);
  auto job = std::make_shared<RecordJob>(3, 6);
  for (int round = 0; round < 20; ++round) {
    // Sleep now and then, so that the helpers are woken from sleep too.
    if (round % 5 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    job->reset(round);
    g_watched = job.get();
    const std::uint64_t before = team.parts_won_by_helpers();
    team.run(6, job);
    for (int p = 0; p < 6; ++p) {
      EXPECT_GT(job->winner(p), 0) << "round " << round;
      EXPECT_EQ(job->result(p), RecordJob::value(p, round));
    }
    EXPECT_EQ(team.parts_won_by_helpers() - before, 6u);
    if (job.use_count() > 1) job = std::make_shared<RecordJob>(3, 6);  // a helper has not let go yet
  }
  team.set_claim_hook(nullptr);
}

// Runs in which the helpers finished nothing make helpers_available() say
// no for 1, 3, 7, ... calls; a run with help resets it.
TEST(TaskTeam, HelpersAvailableBacksOffAfterRunsWithoutHelp) {
  TaskTeam team(1);
  team.set_scheduler_probe(nullptr);  // this machine's load plays no part here
  EXPECT_TRUE(team.helpers_available());
  EXPECT_FALSE(TaskTeam(0).helpers_available());
  g_helpers_released = false;
  team.set_claim_hook(stall_helpers);
  auto job = std::make_shared<RecordJob>(2, 3);
  const auto run = [&] {
    if (job.use_count() > 1) job = std::make_shared<RecordJob>(2, 3);  // a stalled helper holds it
    team.run(3, job);
  };
  const auto skips = [&] {
    int n = 0;
    while (!team.helpers_available()) ++n;
    return n;
  };
  run();
  EXPECT_EQ(skips(), 1);
  run();
  EXPECT_EQ(skips(), 3);
  run();
  EXPECT_EQ(skips(), 7);
  for (int i = 0; i < 10; ++i) run();
  EXPECT_EQ(skips(), TaskTeam::kMaxSkips);
  g_helpers_released = true;
  // The caller waits before its claims until a helper has finished a part.
  team.set_claim_hook(stall_caller);
  if (job.use_count() > 1) job = std::make_shared<RecordJob>(2, 3);
  job->reset(0);
  g_watched = job.get();
  team.run(3, job);
  team.set_claim_hook(nullptr);
  EXPECT_GT(job->winner(0), 0);
  EXPECT_TRUE(team.helpers_available());
  team.set_claim_hook(stall_helpers);
  g_helpers_released = false;
  run();  // without help again: from 1
  EXPECT_EQ(skips(), 1);
  g_helpers_released = true;
  team.set_claim_hook(nullptr);
}

// A caller that waits for a core more than kBusyWait of the time it runs
// (a fake scheduler probe: 1 ms on a core per call, and 0.5 ms or 0 waiting)
// gets no split for the next window; a window without waiting gives it back.
double g_run_ns = 0, g_wait_ns = 0, g_wait_per_call = 0;
bool fake_probe(double& run_ns, double& wait_ns) {
  run_ns = g_run_ns;
  wait_ns = g_wait_ns;
  return true;
}

TEST(TaskTeam, HelpersAvailableIsFalseWhileTheCallerWaitsForACore) {
  TaskTeam team(1);
  team.set_scheduler_probe(fake_probe);
  const auto window = [&] {  // one window of calls; how many said yes
    int yes = 0;
    for (int i = 0; i < TaskTeam::kBusyWindow; ++i) {
      g_run_ns += 1e6;
      g_wait_ns += g_wait_per_call;
      yes += team.helpers_available() ? 1 : 0;
    }
    return yes;
  };
  g_wait_per_call = 0.5e6;
  EXPECT_EQ(window(), TaskTeam::kBusyWindow);      // the first window only reads the times
  EXPECT_EQ(window(), TaskTeam::kBusyWindow - 1);  // 50 % waiting: busy from its last call on
  EXPECT_EQ(window(), 0);
  g_wait_per_call = 0.05e6;  // 5 % waiting: not busy, from the last call of the window on
  EXPECT_EQ(window(), 1);
  EXPECT_EQ(window(), TaskTeam::kBusyWindow);
  EXPECT_FALSE(TaskTeam(0).helpers_available());
}

// Threads stalled at random points (a yield or a short sleep before some
// claims and while holding some parts, as a loaded machine deschedules
// them): every part's standing output is right in every run.
std::atomic<unsigned> g_tick{0};
void stall_randomly(int thread, int part) {
  const unsigned t = g_tick.fetch_add(1) * 2654435761u + static_cast<unsigned>(thread + 7 * part);
  if ((t >> 28) == 0)
    std::this_thread::sleep_for(std::chrono::microseconds(50));
  else if ((t >> 29) == 1)
    std::this_thread::yield();
}

TEST(TaskTeam, RandomStallsLoseNoPart) {
  TaskTeam team(3);
  team.set_claim_hook(stall_randomly);
  auto job = std::make_shared<RecordJob>(4, 11);
  for (int round = 0; round < 1500; ++round) {
    const int parts = 1 + round % 11;
    if (job.use_count() > 1) job = std::make_shared<RecordJob>(4, 11);
    job->reset(round);
    team.run(parts, job);
    for (int p = 0; p < parts; ++p)
      ASSERT_EQ(job->result(p), RecordJob::value(p, round)) << "round " << round << " part " << p;
  }
  team.set_claim_hook(nullptr);
}

TEST(TaskTeam, OnePerThreadGrowsOnDemand) {
  TaskTeam& a = TaskTeam::for_this_thread(1);
  EXPECT_GE(a.helpers(), 1);
  TaskTeam& b = TaskTeam::for_this_thread(1);
  EXPECT_EQ(&a, &b);
  EXPECT_GE(TaskTeam::for_this_thread(2).helpers(), 2);
  const TaskTeam* other = nullptr;
  std::thread([&] { other = &TaskTeam::for_this_thread(1); }).join();
  EXPECT_NE(other, &TaskTeam::for_this_thread(1));
}

}  // namespace
