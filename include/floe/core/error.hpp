// Errors in what a user gave us (config files, data files, command lines).
// Every one carries a single line naming the file and the field; the tools
// print it and exit with code 2 before anything starts.
#pragma once

#include <stdexcept>

namespace floe::core {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr int kExitUsage = 2;  // usage and config errors

}  // namespace floe::core
