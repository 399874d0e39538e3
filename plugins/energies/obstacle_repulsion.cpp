// Obstacle repulsion psi_or (the paper's eq. (4)), cut to zero at and
// beyond its range; the range widens to k_n r_f among dense static obstacles.
// Heuristic: u_gor = -grad psi_or, part of the avoidance direction u_go.
#include <cmath>
#include <numbers>

#include "gibbsflock/bind.hpp"
#include "gibbsflock/energy.hpp"

namespace gibbsflock {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTiny = 1e-9;  // below this distance the direction is undefined [m]

class ObstacleRepulsion final : public Energy {
 public:
  static const ParamBindings<ObstacleRepulsion>& bindings() {
    static const ParamBindings<ObstacleRepulsion> b{
        {ParamSpec::positive("k_or", 20.0, "", "repulsion gain k_or"), &ObstacleRepulsion::k_or_},
        {ParamSpec::positive("r_f", 0.421, "m", "repulsion range r_f (psi_or = 0 for d >= r_f)"),
         &ObstacleRepulsion::r_f_},
        {ParamSpec::positive("k_n", 1.6, "", "range factor k_n while at least two static beta-points are perceived"),
         &ObstacleRepulsion::k_n_},
    };
    return b;
  }

  void configure(const Params& p, const BuildContext&) override { bindings().apply(p, *this); }

  // u_gor = -grad psi_or (the same range rule in both).
  bool heuristic_is_gradient() const override { return true; }

  void add_heuristic(const HeuristicInput& in, HeuristicSum& sum) const override {
    const double range = range_for(in.self.obstacles);
    const Vec3& pi = in.self.state.p;
    Vec3 u = Vec3::Zero();
    for (const BetaPoint& b : in.self.obstacles) {
      const Vec3 pib = pi - b.p;
      const double d = pib.norm();
      if (d < range && d > kTiny) u += (-dpsi(d, range) / d) * pib;  // points away from beta
    }
    sum.total += u;
    sum.avoidance += u;
  }

  void add_unary(const UnaryInput& in, const Eigen::Ref<const Eigen::Matrix3Xd>& p,
                 const Eigen::Ref<const Eigen::Matrix3Xd>&, Eigen::Ref<Eigen::VectorXd> out) const override {
    // Density is what the member perceives now; the candidates do not change it.
    const double range = range_for(in.member.obstacles);
    for (Eigen::Index m = 0; m < p.cols(); ++m) {
      double s = 0.0;
      for (const BetaPoint& b : in.obstacles) s += psi((p.col(m) - b.p).norm(), range);
      out(m) += s;
    }
  }

 private:
  double range_for(std::span<const BetaPoint> obstacles) const {
    int statics = 0;
    for (const BetaPoint& b : obstacles) statics += b.dynamic ? 0 : 1;
    return statics >= 2 ? k_n_ * r_f_ : r_f_;
  }
  double psi(double d, double range) const {
    if (d >= range) return 0.0;
    return k_or_ * (std::exp(1.0 - std::sin(kPi * d / (2.0 * range))) - 1.0);
  }
  double dpsi(double d, double range) const {
    const double a = kPi / (2.0 * range);
    return -k_or_ * a * std::cos(a * d) * std::exp(1.0 - std::sin(a * d));
  }

  double k_or_ = 20.0, r_f_ = 0.421, k_n_ = 1.6;
};

}  // namespace
}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::ObstacleRepulsion, "obstacle_repulsion",
                  "obstacle repulsion psi_or within r_f (k_n r_f among dense static obstacles)")
