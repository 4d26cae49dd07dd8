// Periodic task timing on integer microseconds of mission time.
// Deadlines are absolute: the k-th run of a task with period P and offset O
// is due at O + k P, whatever happened before, so rates never drift.
//
// Rates and periods: a process's config struct carries each task's rate (Hz)
// or period (s) as its loader read it, with its default next to the field;
// the process turns it into the task's period with period_for_rate, the one
// conversion every floe process uses (a period of P s is the rate 1 / P):
//
//   add_task("control", config.rate, period_for_rate(section(), "rate", config.rate, run_config().clock), ...);
#pragma once

#include <cstdint>
#include <limits>
#include <string>

#include "floe/core/config.hpp"
#include "floe/runtime/run_config.hpp"

namespace floe::runtime {

// The period (us) of a task at rate_hz. ConfigError naming `key` of r (the
// key the rate came from, e.g. "rate" or "sensors.chla.rate"; only named,
// not read) unless the rate is > 0, finite and below 1 MHz and, in lockstep,
// its period is a whole number of ticks.
std::int64_t period_for_rate(const floe::core::ConfigReader& r, const std::string& key, double rate_hz,
                             const ClockConfig& clock);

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
