// A faulty controller for the fault-containment tests: it returns NaN (mode
// nan) or throws (mode throw) from a given step on.
#include <cmath>
#include <stdexcept>

#include "gibbsflock/controller.hpp"

namespace {
using namespace gibbsflock;
struct Faulty : Controller {
  static std::vector<ParamSpec> parameters() {
    return {ParamSpec::choice("mode", "nan", {"nan", "throw"}, "how to fail"),
            ParamSpec::integer("from_step", 3, 0, 1000000, "first failing step")};
  }
  void configure(const Params& p, const BuildContext&) override {
    mode = p.get_string("mode");
    from = p.get_int("from_step");
  }
  Vec3 compute(const Observation& obs, ControlReport&) override {
    if (obs.step >= from) {
      if (mode == "throw") throw std::runtime_error("deliberate failure");
      return Vec3(std::nan(""), 0, 0);
    }
    return Vec3::Zero();
  }
  std::string mode;
  int64_t from = 0;
};
}  // namespace

GIBBSFLOCK_PLUGIN(Faulty, "faulty_controller", "test controller that fails on purpose")
