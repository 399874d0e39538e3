// Velocity tracking psi_rv (the paper's eq. (8)). It has no heuristic term: the
// paper's u_g uses only the damping k'_rv of goal_position for velocity.
#include <cmath>

#include "gibbsflock/bind.hpp"
#include "gibbsflock/energy.hpp"

namespace gibbsflock {
namespace {

class GoalVelocity final : public Energy {
 public:
  static const ParamBindings<GoalVelocity>& bindings() {
    static const ParamBindings<GoalVelocity> b{
        {ParamSpec::positive("k_rv", 15.0, "", "velocity tracking gain k_rv"), &GoalVelocity::k_rv_},
    };
    return b;
  }

  void configure(const Params& p, const BuildContext&) override { bindings().apply(p, *this); }

  // psi_rv does not depend on the position and the heuristic term is zero.
  bool heuristic_is_gradient() const override { return true; }

  void add_heuristic(const HeuristicInput&, HeuristicSum&) const override {}

  void add_unary(const UnaryInput& in, const Eigen::Ref<const Eigen::Matrix3Xd>&,
                 const Eigen::Ref<const Eigen::Matrix3Xd>& v, Eigen::Ref<Eigen::VectorXd> out) const override {
    for (Eigen::Index m = 0; m < v.cols(); ++m)
      out(m) += k_rv_ * (std::exp((v.col(m) - in.reference.v).norm()) - 1.0);
  }

 private:
  double k_rv_ = 15.0;
};

}  // namespace
}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::GoalVelocity, "goal_velocity", "reference velocity tracking psi_rv (no heuristic term)")
