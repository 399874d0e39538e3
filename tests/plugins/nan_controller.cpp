// A faulty controller for the fault-containment tests: from a given step on it
// returns NaN (mode nan), throws (mode throw) or sleeps sleep_ms before
// returning zero (mode slow, for the time budget).
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "gibbsflock/controller.hpp"

namespace {
using namespace gibbsflock;
struct Faulty : Controller {
  static std::vector<ParamSpec> parameters() {
    return {ParamSpec::choice("mode", "nan", {"nan", "throw", "slow"}, "how to fail"),
            ParamSpec::integer("from_step", 3, 0, 1000000, "first failing step"),
            ParamSpec::positive("sleep_ms", 20, "ms", "mode slow: time spent per control")};
  }
  void configure(const Params& p, const BuildContext&) override {
    mode = p.get_string("mode");
    from = p.get_int("from_step");
    sleep_ms = p.get_double("sleep_ms");
  }
  Vec3 compute(const Observation& obs, ControlReport&) override {
    if (obs.step >= from) {
      if (mode == "throw") throw std::runtime_error("deliberate failure");
      if (mode == "slow") {
        std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(sleep_ms));
        return Vec3::Zero();
      }
      return Vec3(std::nan(""), 0, 0);
    }
    return Vec3::Zero();
  }
  std::string mode;
  int64_t from = 0;
  double sleep_ms = 20;
};
}  // namespace

GIBBSFLOCK_PLUGIN(Faulty, "faulty_controller", "test controller that fails on purpose")
