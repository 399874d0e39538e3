// A well-formed test plugin declaring one of each parameter type, used by the
// parameter-validation tests.
#include "gibbsflock/energy.hpp"

namespace {
using namespace gibbsflock;
struct Echo : Energy {
  static std::vector<ParamSpec> parameters() {
    return {ParamSpec::positive("gain", 2.0, "1/s", "a positive gain"),
            ParamSpec::real("ratio", 0.5, "", 0.0, 1.0, "a ratio in [0, 1]"),
            ParamSpec::integer("count", 3, 1, 10, "an integer in [1, 10]"),
            ParamSpec::boolean("flag", false, "a flag"),
            ParamSpec::choice("mode", "fast", {"fast", "exact"}, "a choice"),
            ParamSpec::vector("point", {0, 0, 0}, 3, "m", "a 3-vector"),
            ParamSpec::section("inner", {ParamSpec::positive("tolerance", 1e-6, "", "a nested value")}, "a section"),
            ParamSpec::positive("needed", 1.0, "m", "a required value").make_required()};
  }
  void configure(const Params& p, const BuildContext&) override { gain = p.get_double("gain"); }
  void add_heuristic(const HeuristicInput&, HeuristicSum& s) const override { s.total.x() += gain; }
  double gain = 0;
};
}  // namespace

GIBBSFLOCK_PLUGIN(Echo, "echo_energy", "test plugin with every parameter type")
