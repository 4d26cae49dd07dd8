// Competing CPU load for benchmarks: `processes` child processes that each
// spin on a core until the BusyLoad is destroyed (they are killed and reaped
// then, and die with the parent if it dies first). A vehicle's computer, or
// a scientist's laptop, always runs other work beside the planner; the
// planner benchmarks measure with 0, 1 and 2 of these beside them.
#pragma once

#include <vector>

namespace floe::core {

class BusyLoad {
 public:
  // Starts `processes` (>= 0) spinning children; std::runtime_error when fork fails.
  explicit BusyLoad(int processes);
  ~BusyLoad();
  BusyLoad(const BusyLoad&) = delete;
  BusyLoad& operator=(const BusyLoad&) = delete;

  int processes() const { return static_cast<int>(pids_.size()); }

 private:
  void stop();
  std::vector<int> pids_;
};

}  // namespace floe::core
