#include "floe/ipopt_support/ipopt_timers.hpp"

#include <atomic>
#include <ctime>

namespace {

// Solvers that ask for Ipopt's max_cpu_time.
std::atomic<int> cpu_time_limit_users{0};

}  // namespace

namespace Ipopt {
double CpuTime() {
  if (cpu_time_limit_users.load(std::memory_order_relaxed) == 0) return 0.0;
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}
double SysTime() { return 0.0; }
}  // namespace Ipopt

namespace floe::ipopt_support {

CpuTimeLimitUser::CpuTimeLimitUser(bool active) : active_(active) {
  if (active_) cpu_time_limit_users.fetch_add(1);
}

CpuTimeLimitUser::~CpuTimeLimitUser() {
  if (active_) cpu_time_limit_users.fetch_sub(1);
}

}  // namespace floe::ipopt_support
