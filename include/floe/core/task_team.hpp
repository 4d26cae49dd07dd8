// A calling thread plus a fixed set of persistent helper threads that share
// one short, repeated piece of work cut into parts (e.g. the GP predictions
// of one Ipopt evaluation, ~20-3000 us each, called thousands of times per
// solve). Starting a thread per call would cost more than it saves; a pool
// with a queue would be more than this needs.
//
// The rule that keeps a run at worst as slow as the caller alone, however
// busy the cores are: the caller never waits for a helper.
//  - Parts are claimed one at a time from a shared counter, by the caller as
//    well as by the helpers; a helper that is descheduled claims nothing, and
//    the caller runs the parts nobody has started.
//  - When no part is left to claim, the caller runs itself every part that a
//    helper has claimed and not yet finished (the most recently claimed
//    first), rather than wait for it: a part may run twice, on two threads,
//    and the first to finish it stands (Job::winner). So each part writes
//    into outputs of its own thread, and depends on nothing but its index:
//    the result is then the same bits for any team size, any load and any
//    winner.
//  - A helper may still be running an overtaken part when run() returns, so
//    a Job owns everything its parts read and write (copies of the inputs,
//    a share of any model), and the team keeps the job alive until that
//    helper has let go of it. A job can be run again once it is not in use
//    (use_count() == 1 of the caller's shared_ptr after run()).
//
//   struct Squares : floe::core::TaskTeam::Job {
//     std::vector<double> in, out[2];                    // out per thread
//     void run_part(int p, int t) override { out[t][p] = in[p] * in[p]; }
//   };
//   auto job = std::make_shared<Squares>(...);
//   team.run(4, job);                                    // then out[job->winner(p)][p]
//
// Helpers wait for the next run by spinning for a bounded count (yielding
// the core at every round to any other runnable thread), as the next run
// usually comes within microseconds, then sleep on a condition variable: an
// idle team costs no CPU. The caller never sleeps in run(). No clock is read
// (helpers_available() reads the kernel's scheduler statistics).
// Parts must not throw (a throw on a helper terminates). One caller at a time
// per team: a team belongs to the thread that created it (`for_this_thread`).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace floe::core {

class TaskTeam {
 public:
  // One run's work: run_part(part, thread) computes part `part` on thread
  // `thread` (0 the caller, i helper i) into that thread's own outputs.
  class Job {
   public:
    virtual ~Job() = default;
    virtual void run_part(int part, int thread) = 0;
    // After run(): the thread whose outputs of `part` stand.
    int winner(int part) const { return winner_[static_cast<std::size_t>(part)].load(std::memory_order_acquire); }
    int parts() const { return parts_; }

   private:
    friend class TaskTeam;
    void begin(int parts);
    int parts_ = 0;
    std::size_t capacity_ = 0;
    alignas(64) std::atomic<int> next_{0};  // next part to claim
    std::unique_ptr<std::atomic<int>[]> winner_;  // -1 until a thread finished the part
  };

  explicit TaskTeam(int helpers);
  ~TaskTeam();
  TaskTeam(const TaskTeam&) = delete;
  TaskTeam& operator=(const TaskTeam&) = delete;

  int helpers() const { return static_cast<int>(threads_.size()); }

  // Every part in [0, parts) finished once (see above); parts >= 0.
  void run(int parts, const std::shared_ptr<Job>& job);

  // Whether the next run is likely to get help, to decide whether to cut the
  // work at all (a split has a price of its own). False
  //  - while the cores are busy: over the last kBusyWindow calls the calling
  //    thread waited, runnable, for a core more than kBusyWait of the time
  //    it ran (Linux /proc/thread-self/schedstat, read once a window). A
  //    busy machine gives a process no more CPU for having more threads
  //    (autogroup and cgroup scheduling share the CPU out per session or
  //    service), so there a split only costs;
  //  - for a while after a run in which the helpers finished no part (they
  //    are descheduled, or the parts are too short to wake them for): for
  //    1, 3, 7, ... kMaxSkips calls after 1, 2, 3, ... such runs in a row.
  bool helpers_available();
  static constexpr int kMaxSkips = 63;
  static constexpr int kBusyWindow = 64;
  static constexpr double kBusyWait = 0.1;

  // The probe helpers_available() reads the caller's scheduler times with
  // (ns on a core, ns runnable waiting for one; false: unknown). Default:
  // thread_schedstat. Tests set a fake, or nullptr: never busy.
  using SchedulerProbe = bool (*)(double& run_ns, double& wait_ns);
  void set_scheduler_probe(SchedulerProbe probe);
  // The calling thread's times from /proc/thread-self/schedstat (Linux).
  static bool thread_schedstat(double& run_ns, double& wait_ns);

  // Parts finished first by a helper (not by the caller) in all runs, and
  // parts the caller ran again because a helper had not finished them.
  std::uint64_t parts_won_by_helpers() const;
  std::uint64_t parts_overtaken() const { return overtaken_; }

  // Test hook: called with the thread's number (0 the caller, i helper i)
  // and part -1 before every claim, and with the part claimed right after a
  // claim (before running it), e.g. to stall a helper before it claims or
  // while it holds a part, and check that the caller finishes the run.
  // nullptr: none. May be set at any time.
  void set_claim_hook(void (*hook)(int thread, int part));

  // The calling thread's own team with at least `helpers` helpers (created on
  // first use, kept for the thread's lifetime, grown if a caller asks more).
  static TaskTeam& for_this_thread(int helpers);

 private:
  struct alignas(64) HelperState {
    std::atomic<Job*> hazard{nullptr};  // the job this helper is using, if any
    std::atomic<std::uint64_t> won{0};
  };

  void helper_loop(int index);
  void claim_and_run(Job& job, int thread);
  bool in_use(const Job* job) const;

  std::vector<std::thread> threads_;
  std::unique_ptr<HelperState[]> helper_;
  alignas(64) std::atomic<Job*> current_{nullptr};  // the job of the run in progress
  std::atomic<std::uint64_t> epoch_{0};             // runs started
  std::vector<std::shared_ptr<Job>> retired_;       // finished runs' jobs a helper still uses
  std::uint64_t overtaken_ = 0;
  int skips_ = 0;    // helpers_available() calls still to answer false
  int backoff_ = 0;  // skips after the next run without help
  int calls_ = 0;    // helpers_available() calls in the current busy window
  bool busy_ = false;
  SchedulerProbe probe_;
  double last_run_ns_ = -1, last_wait_ns_ = -1;  // the caller's schedstat at the window's start
  std::atomic<void (*)(int, int)> hook_{nullptr};
  std::atomic<bool> stop_{false};
  std::atomic<int> sleepers_{0};  // helpers asleep (or about to sleep) on wake_
  std::mutex mutex_;
  std::condition_variable wake_;
};

}  // namespace floe::core
