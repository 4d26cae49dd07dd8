// Ipopt's internal timers without system calls.
//
// Why: Ipopt 3.11 (Debian 12) times every one of its ~30 internal tasks per
// iteration with Ipopt::CpuTime() and Ipopt::SysTime(), i.e. two
// getrusage(RUSAGE_SELF) system calls per start and per stop: ~640 calls for
// a 6-iteration STP solve, ~0.3 ms on a Zen 2 core (getrusage walks every
// thread of the process under a lock, so the planner's solver threads also
// contend on it). Those statistics are never printed by floe. The two
// functions are exported from libipopt and called through its PLT, so the
// definitions in ipopt_timers.cpp, linked into every executable that uses
// planning::NlpSolver, take their place:
//   CpuTime: the calling thread's CPU time, and only while some solver has a
//            max_cpu_time limit (the only use that matters); 0 otherwise.
//   SysTime: 0 (statistics only).
// WallclockTime (gettimeofday, no system call) is left as it is.
#pragma once

namespace floe::ipopt_support {

// Held by every solver that gives Ipopt a max_cpu_time: while one is alive,
// Ipopt::CpuTime() measures the thread's CPU time.
class CpuTimeLimitUser {
 public:
  explicit CpuTimeLimitUser(bool active);
  ~CpuTimeLimitUser();
  CpuTimeLimitUser(const CpuTimeLimitUser&) = delete;
  CpuTimeLimitUser& operator=(const CpuTimeLimitUser&) = delete;

 private:
  bool active_;
};

}  // namespace floe::ipopt_support
