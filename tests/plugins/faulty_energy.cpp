// A faulty energy for the fault tests: from a given step... it has no step, so
// it fails once the robot's position passes x_from: its unary energy becomes
// NaN (mode nan) or it throws (mode throw).
#include <cmath>
#include <stdexcept>

#include "gibbsflock/energy.hpp"

namespace {
using namespace gibbsflock;
struct FaultyEnergy : Energy {
  static std::vector<ParamSpec> parameters() {
    return {ParamSpec::choice("mode", "nan", {"nan", "throw"}, "how to fail"),
            ParamSpec::real("x_from", 2.05, "m", -1e9, 1e9, "fails once the member's x passes this")};
  }
  void configure(const Params& p, const BuildContext&) override {
    mode = p.get_string("mode");
    x_from = p.get_double("x_from");
  }
  void add_heuristic(const HeuristicInput&, HeuristicSum& s) const override { s.total.x() += 0.2; }
  void add_unary(const UnaryInput& in, const Eigen::Ref<const Eigen::Matrix3Xd>&, const Eigen::Ref<const Eigen::Matrix3Xd>&,
                 Eigen::Ref<Eigen::VectorXd> out) const override {
    if (in.member.state.p.x() < x_from) return;
    if (mode == "throw") throw std::runtime_error("deliberate energy failure");
    out(0) = std::nan("");
  }
  std::string mode;
  double x_from = 2.05;
};
}  // namespace

GIBBSFLOCK_PLUGIN(FaultyEnergy, "faulty_energy", "test energy that fails on purpose")
