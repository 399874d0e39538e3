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

// Stopped by SIGINT/SIGTERM (interrupt.hpp): exit 130.
class RunInterrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A run stopped by the signal once `steps` steps were done (steps 0 .. steps-1).
class RunInterruptedAt : public RunInterrupted {
 public:
  explicit RunInterruptedAt(int64_t steps)
      : RunInterrupted("interrupted after " + std::to_string(steps) + " steps"), steps_(steps) {}
  int64_t steps() const { return steps_; }

 private:
  int64_t steps_;
};

}  // namespace gibbsflock
