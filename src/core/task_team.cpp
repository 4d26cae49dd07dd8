#include "floe/core/task_team.hpp"

#include <algorithm>
#include <memory>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define FLOE_CPU_RELAX() _mm_pause()
#else
#define FLOE_CPU_RELAX() std::this_thread::yield()
#endif

namespace floe::core {

namespace {
// Pauses a helper spins before it sleeps: 2^15 pauses is 0.1-1.5 ms (a
// pause is ~41 ns on the KVM machine floe is measured on), longer than the
// gap between the GP calls of one Ipopt iteration.
constexpr int kSpinsBeforeSleep = 1 << 15;
}  // namespace

TaskTeam::TaskTeam(int helpers) {
  threads_.reserve(static_cast<std::size_t>(std::max(0, helpers)));
  for (int i = 0; i < helpers; ++i) threads_.emplace_back([this, i] { helper_loop(i); });
}

TaskTeam::~TaskTeam() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_.store(true, std::memory_order_release);
  }
  wake_.notify_all();
  for (auto& t : threads_) t.join();
}

void TaskTeam::run(int parts, const std::function<void(int)>& task) {
  parts = std::clamp(parts, 1, helpers() + 1);
  if (parts == 1) {
    task(0);
    return;
  }
  task_ = &task;
  parts_ = parts;
  // Every helper acknowledges every run, even one with no part in it, so that
  // none still reads task_/parts_ when the next run() writes them.
  pending_.store(helpers(), std::memory_order_relaxed);
  {
    // The lock orders the epoch change against a helper that is about to
    // sleep (it re-checks the epoch under the same lock).
    std::lock_guard<std::mutex> lock(mutex_);
    epoch_.fetch_add(1, std::memory_order_release);
  }
  if (sleepers_.load(std::memory_order_acquire) > 0) wake_.notify_all();
  task(0);
  for (int spins = 0; pending_.load(std::memory_order_acquire) != 0; ++spins) {
    if (spins < kSpinsBeforeSleep)
      FLOE_CPU_RELAX();
    else
      std::this_thread::yield();
  }
}

void TaskTeam::helper_loop(int index) {
  std::uint64_t seen = 0;
  for (;;) {
    std::uint64_t now = epoch_.load(std::memory_order_acquire);
    for (int spins = 0; now == seen && spins < kSpinsBeforeSleep && !stop_.load(std::memory_order_relaxed); ++spins) {
      FLOE_CPU_RELAX();
      now = epoch_.load(std::memory_order_acquire);
    }
    if (now == seen) {
      std::unique_lock<std::mutex> lock(mutex_);
      sleepers_.fetch_add(1, std::memory_order_acq_rel);
      wake_.wait(lock, [&] {
        return stop_.load(std::memory_order_acquire) || epoch_.load(std::memory_order_acquire) != seen;
      });
      sleepers_.fetch_sub(1, std::memory_order_acq_rel);
      now = epoch_.load(std::memory_order_acquire);
    }
    if (stop_.load(std::memory_order_acquire)) return;
    seen = now;
    if (index + 1 < parts_) (*task_)(index + 1);
    pending_.fetch_sub(1, std::memory_order_release);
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
