#include "floe/runtime/schedule.hpp"

#include <cmath>
#include <cstdio>

namespace floe::runtime {

std::int64_t period_for_rate(const floe::core::ConfigReader& r, const std::string& key, double rate_hz,
                             const ClockConfig& clock) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) r.fail(key, "a rate > 0 Hz", std::to_string(rate_hz));
  const double period_s = 1.0 / rate_hz;
  const std::int64_t period_us = seconds_to_utime(period_s);
  if (period_us <= 0) r.fail(key, "a rate below 1 MHz", std::to_string(rate_hz) + " Hz");
  const bool whole_ticks =
      period_us % clock.tick_us() == 0 && std::fabs(static_cast<double>(period_us) - period_s * 1e6) < 1e-3;
  if (clock.mode == ClockMode::Lockstep && !whole_ticks) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "a rate whose period is a whole number of lockstep ticks (tick = %g s)", clock.tick_s);
    char got[64];
    std::snprintf(got, sizeof got, "%g Hz (period %g s)", rate_hz, period_s);
    r.fail(key, buf, got);
  }
  return period_us;
}

}  // namespace floe::runtime
