// A calling thread plus a fixed set of persistent helper threads that split
// one short, repeated piece of work between them (e.g. the GP predictions of
// one Ipopt evaluation, ~20-1000 us each, called thousands of times per
// solve). Starting a thread per call would cost more than it saves; a pool
// with a queue would be more than this needs.
//
//   TaskTeam team(1);                         // one helper: two parts at once
//   team.run(2, [&](int part) { ... });       // part 0 here, part 1 on the helper
//
// run() returns once every part has finished. Parts must not throw (a throw
// on a helper terminates). Between calls a helper spins briefly (the next
// call usually comes within microseconds), then sleeps on a condition
// variable, so an idle team costs no CPU. One caller at a time per team: a
// team belongs to the thread that created it (see `for_this_thread`).
// No clock is read; which thread computes which part never changes a result
// as long as each part's work does not depend on the thread it runs on.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace floe::core {

class TaskTeam {
 public:
  explicit TaskTeam(int helpers);
  ~TaskTeam();
  TaskTeam(const TaskTeam&) = delete;
  TaskTeam& operator=(const TaskTeam&) = delete;

  int helpers() const { return static_cast<int>(threads_.size()); }

  // task(0) on the calling thread, task(i) on helper i - 1, for i < parts;
  // parts is clamped to [1, helpers() + 1].
  void run(int parts, const std::function<void(int)>& task);

  // The calling thread's own team with at least `helpers` helpers (created on
  // first use, kept for the thread's lifetime, grown if a caller asks more).
  static TaskTeam& for_this_thread(int helpers);

 private:
  void helper_loop(int index);

  std::vector<std::thread> threads_;
  const std::function<void(int)>* task_ = nullptr;
  int parts_ = 0;
  std::atomic<std::uint64_t> epoch_{0};  // incremented per run(); helpers start on a change
  std::atomic<int> pending_{0};          // helpers yet to finish (or pass on) the current run
  std::atomic<bool> stop_{false};
  std::atomic<int> sleepers_{0};
  std::mutex mutex_;
  std::condition_variable wake_;
};

}  // namespace floe::core
