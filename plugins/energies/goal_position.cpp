// Position tracking psi_rp (the paper's eq. (7)); heuristic: u_grp of
// eq. (15) plus damping -k'_rv v_ir.
#include <cmath>

#include "gibbsflock/bind.hpp"
#include "gibbsflock/energy.hpp"

namespace gibbsflock {
namespace {

constexpr double kTiny = 1e-9;  // below this distance n_ir is undefined [m]

class GoalPosition final : public Energy {
 public:
  static const ParamBindings<GoalPosition>& bindings() {
    static const ParamBindings<GoalPosition> b{
        {ParamSpec::positive("k_rp", 5.0, "", "position tracking gain k_rp"), &GoalPosition::k_rp_},
        {ParamSpec::positive("k_rv_prime", 0.1, "1/s", "velocity damping gain k'_rv of the heuristic term"),
         &GoalPosition::k_rv_prime_},
    };
    return b;
  }

  void configure(const Params& p, const BuildContext&) override { bindings().apply(p, *this); }

  // u_grp = -grad psi_rp; the damping -k'_rv (v - v_r) vanishes at v = v_r.
  bool heuristic_is_gradient() const override { return true; }

  void add_heuristic(const HeuristicInput& in, HeuristicSum& sum) const override {
    const Vec3 pir = in.self.state.p - in.reference.p;
    const double d = pir.norm();
    Vec3 u = -k_rv_prime_ * (in.self.state.v - in.reference.v);
    if (d > kTiny) u -= (k_rp_ * std::exp(d) / d) * pir;
    sum.total += u;
  }

  void add_unary(const UnaryInput& in, const Eigen::Ref<const Eigen::Matrix3Xd>& p,
                 const Eigen::Ref<const Eigen::Matrix3Xd>&, Eigen::Ref<Eigen::VectorXd> out) const override {
    for (Eigen::Index m = 0; m < p.cols(); ++m)
      out(m) += k_rp_ * (std::exp((p.col(m) - in.reference.p).norm()) - 1.0);
  }

 private:
  double k_rp_ = 5.0, k_rv_prime_ = 0.1;
};

}  // namespace
}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::GoalPosition, "goal_position",
                  "reference position tracking psi_rp with gradient and velocity damping")
