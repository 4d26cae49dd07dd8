#include "floe/core/task_team.hpp"

#include <algorithm>
#include <cstdio>

#if defined(__linux__)
#include <fcntl.h>
#include <unistd.h>
#endif

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define FLOE_CPU_RELAX() _mm_pause()
#else
#define FLOE_CPU_RELAX() std::this_thread::yield()
#endif

namespace floe::core {

namespace {

// An idle helper checks for a new run kPausesPerRound times a round (a
// pause is ~40 ns on the machines floe is measured on) and yields the core at
// the end of every round (sched_yield: back at once when nothing else is
// runnable on the core, else the other thread runs first), for kSpinRounds
// rounds (~50 us on a free core), then sleeps. The GP calls of one Ipopt
// iteration come ~20-250 us apart: a helper catches the close ones awake and
// is woken (a futex call of the caller) for the others. Spinning longer
// costs more than it saves on a busy machine, where the helper's spinning
// takes CPU from its own process (processes of a session share one CPU
// share under autogroup scheduling), and the yields hand the core to
// whoever needs it.
constexpr int kPausesPerRound = 64;
constexpr int kSpinRounds = 16;

}  // namespace

bool TaskTeam::thread_schedstat(double& run_ns, double& wait_ns) {
#if defined(__linux__)
  const int fd = ::open("/proc/thread-self/schedstat", O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  char text[128];
  const ssize_t got = ::read(fd, text, sizeof text - 1);
  ::close(fd);
  if (got <= 0) return false;
  text[got] = '\0';
  unsigned long long run = 0, wait = 0;
  if (std::sscanf(text, "%llu %llu", &run, &wait) != 2) return false;
  run_ns = static_cast<double>(run);
  wait_ns = static_cast<double>(wait);
  return true;
#else
  (void)run_ns;
  (void)wait_ns;
  return false;
#endif
}

void TaskTeam::Job::begin(int parts) {
  const auto count = static_cast<std::size_t>(parts);
  if (capacity_ < count) {
    winner_ = std::make_unique<std::atomic<int>[]>(count);
    capacity_ = count;
  }
  for (std::size_t p = 0; p < count; ++p) winner_[p].store(-1, std::memory_order_relaxed);
  parts_ = parts;
  next_.store(0, std::memory_order_relaxed);
}

TaskTeam::TaskTeam(int helpers) : probe_(thread_schedstat) {
  const int count = std::max(0, helpers);
  helper_ = std::make_unique<HelperState[]>(static_cast<std::size_t>(std::max(1, count)));
  threads_.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) threads_.emplace_back([this, i] { helper_loop(i); });
}

TaskTeam::~TaskTeam() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_.store(true, std::memory_order_seq_cst);
  }
  wake_.notify_all();
  for (auto& t : threads_) t.join();
}

std::uint64_t TaskTeam::parts_won_by_helpers() const {
  std::uint64_t sum = 0;
  for (int i = 0; i < helpers(); ++i) sum += helper_[static_cast<std::size_t>(i)].won.load(std::memory_order_relaxed);
  return sum;
}

bool TaskTeam::helpers_available() {
  if (helpers() == 0) return false;
  if (++calls_ >= kBusyWindow) {
    calls_ = 0;
    double run = 0, wait = 0;
    if (probe_ && probe_(run, wait)) {
      if (last_run_ns_ >= 0) busy_ = wait - last_wait_ns_ > kBusyWait * (run - last_run_ns_);
      last_run_ns_ = run;
      last_wait_ns_ = wait;
    }
  }
  if (busy_) return false;
  if (skips_ == 0) return true;
  --skips_;
  return false;
}

void TaskTeam::set_scheduler_probe(SchedulerProbe probe) {
  probe_ = probe;
  busy_ = false;
  calls_ = 0;
  last_run_ns_ = last_wait_ns_ = -1;
}

void TaskTeam::set_claim_hook(void (*hook)(int thread, int part)) { hook_.store(hook, std::memory_order_release); }

bool TaskTeam::in_use(const Job* job) const {
  for (int i = 0; i < helpers(); ++i)
    if (helper_[static_cast<std::size_t>(i)].hazard.load(std::memory_order_seq_cst) == job) return true;
  return false;
}

void TaskTeam::claim_and_run(Job& job, int thread) {
  for (;;) {
    if (auto* hook = hook_.load(std::memory_order_acquire)) hook(thread, -1);
    const int part = job.next_.fetch_add(1, std::memory_order_acq_rel);
    if (part >= job.parts_) return;
    if (auto* hook = hook_.load(std::memory_order_acquire)) hook(thread, part);
    job.run_part(part, thread);
    int none = -1;
    // Release: the outputs are written before anyone reads this winner.
    if (job.winner_[static_cast<std::size_t>(part)].compare_exchange_strong(none, thread, std::memory_order_acq_rel) &&
        thread > 0)
      helper_[static_cast<std::size_t>(thread - 1)].won.fetch_add(1, std::memory_order_relaxed);
  }
}

void TaskTeam::run(int parts, const std::shared_ptr<Job>& job) {
  if (parts <= 0) return;
  Job& j = *job;
  // Jobs of earlier runs that no helper uses any more are let go.
  retired_.erase(std::remove_if(retired_.begin(), retired_.end(), [&](const auto& r) { return !in_use(r.get()); }),
                 retired_.end());
  j.begin(parts);
  if (parts == 1 || helpers() == 0) {
    claim_and_run(j, 0);
    return;
  }
  // The job first, then the epoch a helper waits on: a helper that sees the
  // new epoch finds the job. seq_cst against sleepers_: a helper about to
  // sleep either sees this epoch or is counted (it increments, then checks).
  current_.store(&j, std::memory_order_seq_cst);
  epoch_.fetch_add(1, std::memory_order_seq_cst);
  if (sleepers_.load(std::memory_order_seq_cst) > 0) {
    // Taking the lock orders the notify after a sleeper's check of epoch_.
    { std::lock_guard<std::mutex> lock(mutex_); }
    wake_.notify_all();
  }
  claim_and_run(j, 0);
  // Nothing left to claim: run every part a helper has not finished, the
  // most recently claimed (the least advanced) first, instead of waiting.
  for (int p = parts - 1; p >= 0; --p) {
    if (j.winner_[static_cast<std::size_t>(p)].load(std::memory_order_acquire) >= 0) continue;
    j.run_part(p, 0);
    int none = -1;
    if (j.winner_[static_cast<std::size_t>(p)].compare_exchange_strong(none, 0, std::memory_order_acq_rel))
      ++overtaken_;
  }
  current_.store(nullptr, std::memory_order_seq_cst);
  bool helped = false;
  for (int p = 0; p < parts && !helped; ++p) helped = j.winner_[static_cast<std::size_t>(p)].load(std::memory_order_relaxed) > 0;
  if (helped) {
    backoff_ = 0;
  } else {
    backoff_ = std::min(2 * backoff_ + 1, kMaxSkips);
    skips_ = backoff_;
  }
  // A helper that still runs an overtaken part holds the job (its hazard was
  // published before it re-read current_, so this check sees it).
  if (in_use(&j)) retired_.push_back(job);
}

void TaskTeam::helper_loop(int index) {
  HelperState& self = helper_[static_cast<std::size_t>(index)];
  std::uint64_t seen = 0;
  const auto news = [&] {
    return epoch_.load(std::memory_order_acquire) != seen || stop_.load(std::memory_order_acquire);
  };
  for (;;) {
    bool ready = false;
    for (int round = 0; round < kSpinRounds && !ready; ++round) {
      for (int i = 0; i < kPausesPerRound && !(ready = news()); ++i) FLOE_CPU_RELAX();
      if (!ready) std::this_thread::yield();
    }
    if (!ready) {
      std::unique_lock<std::mutex> lock(mutex_);
      sleepers_.fetch_add(1, std::memory_order_seq_cst);
      while (epoch_.load(std::memory_order_seq_cst) == seen && !stop_.load(std::memory_order_seq_cst)) wake_.wait(lock);
      sleepers_.fetch_sub(1, std::memory_order_relaxed);
    }
    if (stop_.load(std::memory_order_acquire)) return;
    seen = epoch_.load(std::memory_order_acquire);
    Job* job = current_.load(std::memory_order_seq_cst);
    if (job == nullptr) continue;  // that run is over already
    // Hazard first, then re-read: either the caller's end-of-run check sees
    // the hazard (and keeps the job alive), or this re-read sees the run over.
    self.hazard.store(job, std::memory_order_seq_cst);
    if (current_.load(std::memory_order_seq_cst) == job) claim_and_run(*job, index + 1);
    self.hazard.store(nullptr, std::memory_order_release);
  }
}

TaskTeam& TaskTeam::for_this_thread(int helpers) {
  thread_local std::unique_ptr<TaskTeam> team;
  if (!team || team->helpers() < helpers) {
    team.reset();
    team = std::make_unique<TaskTeam>(helpers);
  }
  return *team;
}

}  // namespace floe::core
