// Declares a type that the shipped plugins already define: loading both must fail naming both libraries.
#include "gibbsflock/energy.hpp"

namespace {
struct Dummy : gibbsflock::Energy {
  static std::vector<gibbsflock::ParamSpec> parameters() { return {}; }
  void configure(const gibbsflock::Params&, const gibbsflock::BuildContext&) override {}
  void add_heuristic(const gibbsflock::HeuristicInput&, gibbsflock::HeuristicSum&) const override {}
};
}  // namespace

GIBBSFLOCK_PLUGIN(Dummy, "goal_velocity", "a duplicate of the shipped goal_velocity")
