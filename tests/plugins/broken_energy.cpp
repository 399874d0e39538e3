// An energy that breaks the contract kit's energy contracts on purpose
// (tests/contract/): psi = k |p - p_r|^2, declared conservative.
//   fault: wrong_gradient - the heuristic is -k (p - p_r), half the gradient (energy.gradient)
//          overwrite      - add_unary and add_heuristic assign instead of adding (energy.additive)
//          nondeterministic - add_unary scales psi by 1 + 1e-13 on every other call, from a
//                             mutable counter (energy.deterministic, run --check-plugins); its
//                             heuristic is the true gradient, so only that contract breaks
#include "gibbsflock/energy.hpp"

namespace {
using namespace gibbsflock;
struct BrokenEnergy : Energy {
  static std::vector<ParamSpec> parameters() {
    return {ParamSpec::choice("fault", "wrong_gradient", {"wrong_gradient", "overwrite", "nondeterministic"},
                              "which contract to break"),
            ParamSpec::positive("k", 2.0, "1/s^2", "gain")};
  }
  void configure(const Params& p, const BuildContext&) override {
    overwrite = p.get_string("fault") == "overwrite";
    drifts = p.get_string("fault") == "nondeterministic";
    k = p.get_double("k");
  }
  bool heuristic_is_gradient() const override { return true; }
  void add_heuristic(const HeuristicInput& in, HeuristicSum& sum) const override {
    const Vec3 d = in.self.state.p - in.reference.p;
    if (overwrite) sum.total = -2.0 * k * d;  // right value, but it replaces the sum
    else if (drifts) sum.total += -2.0 * k * d;  // the true -grad psi
    else sum.total += -k * d;                 // adds, but half of -grad psi
  }
  void add_unary(const UnaryInput& in, const Eigen::Ref<const Eigen::Matrix3Xd>& p,
                 const Eigen::Ref<const Eigen::Matrix3Xd>&, Eigen::Ref<Eigen::VectorXd> out) const override {
    const double factor = drifts ? 1.0 + 1e-13 * double(++calls % 2) : 1.0;
    for (Eigen::Index m = 0; m < p.cols(); ++m) {
      const double psi = factor * k * (p.col(m) - in.reference.p).squaredNorm();
      if (overwrite) out(m) = psi;
      else out(m) += psi;
    }
  }
  bool overwrite = false, drifts = false;
  double k = 2.0;
  mutable long calls = 0;  // the nondeterministic fault's state
};
}  // namespace

GIBBSFLOCK_PLUGIN(BrokenEnergy, "broken_energy", "test energy that breaks the energy contracts on purpose")
