#include "floe/runtime/supervision.hpp"

#include <algorithm>
#include <cmath>

namespace floe::runtime {

ChildDecision decide_child(const ChildExitState& c, bool mission_ended) {
  if (c.running) return ChildDecision::Running;
  if (c.restart_pending) return ChildDecision::Restarting;
  if (c.exited_normally && (c.finished || mission_ended)) return ChildDecision::Ended;
  if (c.exited_normally && c.seconds_since_exit < kStatusGraceS) return ChildDecision::AwaitStatus;
  if (c.on_exit == OnExit::Restart && c.restarts < c.max_restarts && !mission_ended) return ChildDecision::Restart;
  return ChildDecision::Abort;
}

double restart_backoff_s(int restarts) { return std::min(5.0, 0.25 * std::pow(2.0, restarts)); }

}  // namespace floe::runtime
