// An energy whose declared default lies outside its own bounds: validation
// fills the default in, but config.yaml written from it does not validate
// again, which the contract kit's params.round_trip reports (tests/contract/).
#include "gibbsflock/energy.hpp"

namespace {
using namespace gibbsflock;
struct BadDefault : Energy {
  static std::vector<ParamSpec> parameters() {
    return {ParamSpec::real("ratio", 2.0, "", 0.0, 1.0, "a ratio in [0, 1] whose default is 2")};
  }
  void configure(const Params&, const BuildContext&) override {}
  void add_heuristic(const HeuristicInput&, HeuristicSum&) const override {}
};
}  // namespace

GIBBSFLOCK_PLUGIN(BadDefault, "bad_default_energy", "test energy whose default is outside its bounds")
