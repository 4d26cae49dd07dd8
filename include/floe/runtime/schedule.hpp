// Periodic task timing on integer microseconds of mission time.
// Deadlines are absolute: the k-th run of a task with period P and offset O
// is due at O + k P, whatever happened before, so rates never drift.
#pragma once

#include <cstdint>
#include <limits>

namespace floe::runtime {

inline constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();

class PeriodicSchedule {
 public:
  PeriodicSchedule(std::int64_t period_us, std::int64_t offset_us = 0) : period_(period_us), next_(offset_us) {}

  std::int64_t period() const { return period_; }
  std::int64_t next_due() const { return next_; }
  bool due(std::int64_t now) const { return now >= next_; }

  // Records a run at `now` (>= next_due()). The next deadline is the first
  // grid point after `now`; returns how many deadlines were skipped because
  // the run was late (0 when on time).
  std::int64_t mark_run(std::int64_t now) {
    const std::int64_t late = (now - next_) / period_;
    next_ += (late + 1) * period_;
    return late;
  }

 private:
  std::int64_t period_;
  std::int64_t next_;
};

}  // namespace floe::runtime
