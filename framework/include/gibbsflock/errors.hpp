// The host's run-time errors, one per exit code of the command line
// (ConfigError, exit 2, is in params.hpp: plugins raise it too).
#pragma once
#include <cstdint>
#include <stdexcept>
#include <string>

namespace gibbsflock {

// A fault during a run (a plugin threw, returned NaN/inf, a state became non-finite): exit 4.
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A problem with the output (folder exists or is not writable, a write failed, the recording
// would not fit): exit 5.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The run was stopped by SIGINT/SIGTERM after finishing step `step`: exit 130.
class RunInterrupted : public std::runtime_error {
 public:
  explicit RunInterrupted(int64_t step)
      : std::runtime_error("interrupted after step " + std::to_string(step)), step_(step) {}
  int64_t step() const { return step_; }

 private:
  int64_t step_;
};

}  // namespace gibbsflock
