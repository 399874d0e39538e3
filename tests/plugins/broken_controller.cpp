// A controller that breaks the contract kit's controller contracts on purpose (tests/contract/).
//   fault: nondeterministic - a control drawn from a mutable std::mt19937_64 seeded by
//                             std::random_device: two objects disagree (controller.deterministic)
//          allocates        - a std::vector per call (controller.no_allocation)
#include <random>
#include <vector>

#include "gibbsflock/controller.hpp"

namespace {
using namespace gibbsflock;
struct BrokenController : Controller {
  static std::vector<ParamSpec> parameters() {
    return {ParamSpec::choice("fault", "nondeterministic", {"nondeterministic", "allocates"}, "which contract to break")};
  }
  void configure(const Params& p, const BuildContext&) override {
    allocates = p.get_string("fault") == "allocates";
    rng.seed(std::random_device{}());
  }
  Vec3 compute(const Observation& obs, ControlReport& report) override {
    report.candidates = 1;
    if (allocates) {
      std::vector<double> scratch(obs.clique.size() + 8, 0.0);  // the bug: a heap buffer per call
      volatile double sink = scratch.back();
      (void)sink;
      return Vec3::Zero();
    }
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    return 0.5 * obs.limits.u_max * Vec3(u(rng), u(rng), u(rng));
  }
  bool allocates = false;
  std::mt19937_64 rng;
};
}  // namespace

GIBBSFLOCK_PLUGIN(BrokenController, "broken_controller", "test controller that breaks the controller contracts on purpose")
