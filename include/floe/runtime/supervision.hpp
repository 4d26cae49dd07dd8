// What `floe launch` decides about a child process, as pure functions (no
// processes, no bus), so the rules can be tested on their own.
//
// A child that is not running is, in this order:
//   Restarting   a restart is scheduled (backoff), nothing to decide;
//   Ended        it exited normally (code 0, no signal) and the mission ended
//                or it said FINISHED: it ended with the mission;
//   AwaitStatus  it exited normally less than status_grace_s ago: its last
//                status (FINISHED) or the END_OF_MISSION event may still be
//                on the way;
//   Restart      it died before the mission ended, on_exit is restart, the
//                mission goes on and it has restarts left (max_restarts);
//   Abort        otherwise: the run aborts, naming it.
#pragma once

#include "floe/runtime/run_config.hpp"

namespace floe::runtime {

struct ChildExitState {
  bool running = false;
  bool restart_pending = false;
  bool exited_normally = false;   // exit code 0, no signal
  bool finished = false;          // its last status was FINISHED
  double seconds_since_exit = 0;  // wall s since the exit was reaped
  OnExit on_exit = OnExit::Abort;
  int restarts = 0;               // restarts so far
  int max_restarts = 5;
};

enum class ChildDecision { Running, Restarting, Ended, AwaitStatus, Restart, Abort };

inline constexpr double kStatusGraceS = 1.0;

ChildDecision decide_child(const ChildExitState& child, bool mission_ended);

// Wall seconds before restart number restarts + 1: 0.25 s doubling, at most 5 s.
double restart_backoff_s(int restarts);

}  // namespace floe::runtime
