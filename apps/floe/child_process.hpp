// Runs a helper program (the Python scripts behind floe report and floe
// export --netcdf) and waits for it.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <iostream>
#include <string>
#include <vector>

namespace floe::app {

// argv[0] is the program's path. Returns its exit code (1 when it died of a
// signal); 127 with `missing_hint` on stderr when it cannot be started.
inline int run_and_wait(std::vector<std::string> argv, const std::string& missing_hint) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> c;
    for (auto& a : argv) c.push_back(a.data());
    c.push_back(nullptr);
    execv(c[0], c.data());
    std::cerr << "cannot run " << argv[0] << " (" << missing_hint << ")\n";
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

}  // namespace floe::app
