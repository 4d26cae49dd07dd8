#include "floe/core/busy_load.hpp"

#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

#if defined(__linux__)
#include <sys/prctl.h>
#endif

namespace floe::core {

namespace {

[[noreturn]] void spin_forever(pid_t parent) {
  // Only async-signal-safe calls after fork() in a multithreaded parent.
#if defined(__linux__)
  prctl(PR_SET_PDEATHSIG, SIGKILL);
#endif
  if (getppid() != parent) _exit(0);  // the parent died before prctl
  volatile unsigned long counter = 0;
  for (;;) counter = counter + 1;
}

}  // namespace

BusyLoad::BusyLoad(int processes) {
  const pid_t parent = getpid();
  for (int i = 0; i < processes; ++i) {
    const pid_t pid = fork();
    if (pid < 0) {
      const std::string why = std::strerror(errno);
      stop();
      throw std::runtime_error("BusyLoad: fork failed: " + why);
    }
    if (pid == 0) spin_forever(parent);
    pids_.push_back(static_cast<int>(pid));
  }
}

BusyLoad::~BusyLoad() { stop(); }

void BusyLoad::stop() {
  for (const int pid : pids_) kill(static_cast<pid_t>(pid), SIGKILL);
  for (const int pid : pids_) {
    int status = 0;
    while (waitpid(static_cast<pid_t>(pid), &status, 0) < 0 && errno == EINTR) {
    }
  }
  pids_.clear();
}

}  // namespace floe::core
