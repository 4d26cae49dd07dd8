// floe::core::TaskTeam: every part runs exactly once per run, on distinct
// threads, and run() returns only when all have finished.
#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <thread>
#include <vector>

#include "floe/core/task_team.hpp"

namespace {

using floe::core::TaskTeam;

TEST(TaskTeam, EveryPartOnceAndAllDoneOnReturn) {
  TaskTeam team(3);
  EXPECT_EQ(team.helpers(), 3);
  std::vector<int> hits(4, 0);
  for (int round = 0; round < 2000; ++round) {
    const int parts = 1 + round % 4;
    std::vector<std::atomic<int>> seen(4);
    team.run(parts, [&](int part) {
      // Uneven work, so the caller often finishes first.
      volatile double x = 0;
      for (int i = 0; i < 50 * (part + 1); ++i) x = x + i;
      seen[static_cast<std::size_t>(part)].fetch_add(1);
    });
    for (int p = 0; p < 4; ++p) {
      ASSERT_EQ(seen[static_cast<std::size_t>(p)].load(), p < parts ? 1 : 0) << "round " << round << " part " << p;
      hits[static_cast<std::size_t>(p)] += seen[static_cast<std::size_t>(p)].load();
    }
  }
  EXPECT_EQ(hits[0], 2000);
  EXPECT_EQ(hits[3], 500);
}

TEST(TaskTeam, PartZeroOnTheCallerOthersOnDistinctHelpers) {
  TaskTeam team(2);
  std::vector<std::thread::id> ids(3);
  team.run(3, [&](int part) { ids[static_cast<std::size_t>(part)] = std::this_thread::get_id(); });
  EXPECT_EQ(ids[0], std::this_thread::get_id());
  EXPECT_EQ(std::set<std::thread::id>(ids.begin(), ids.end()).size(), 3u);
  // More parts than threads are clamped to the threads (run() documents it).
  std::atomic<int> ran{0};
  team.run(10, [&](int) { ran.fetch_add(1); });
  EXPECT_EQ(ran.load(), 3);
}

TEST(TaskTeam, SleepingHelpersWakeUp) {
  TaskTeam team(1);
  std::atomic<int> count{0};
  for (int i = 0; i < 3; ++i) {
    // Long enough for the helper to stop spinning and sleep.
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    team.run(2, [&](int) { count.fetch_add(1); });
  }
  EXPECT_EQ(count.load(), 6);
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
