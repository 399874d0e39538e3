// Obstacle repulsion psi_or (the paper's eq. (4)), cut to zero at and
// beyond its range; the range widens to k_n r_f among dense static obstacles.
// Heuristic: u_gor = -grad psi_or, part of the avoidance direction u_go.
// Option gate: always (psi_or at any heading) or risk_cone (only while beta is
// inside the risk cone theta_ib < theta_III, the paper's sentence before
// eq. (4); the same cone as obstacle_direction's, with this entry's k_delta).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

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
        {ParamSpec::choice("gate", "always", {"always", "risk_cone"},
                           "when psi_or and u_gor act: always (any heading) or risk_cone (only while theta_ib < "
                           "theta_III, relative velocity towards beta; docs/deviations.md, \"Readings\")"),
         [](ObstacleRepulsion& e, const std::string& gate) { e.risk_cone_ = gate == "risk_cone"; }},
        {ParamSpec::positive("k_delta", 0.5, "",
                             "risk cone of gate risk_cone: theta_III = asin(min(1, (1 + k_delta)(r_beta + r_c) / "
                             "|p_ib|)), as obstacle_direction's k_delta; unused with gate always"),
         &ObstacleRepulsion::k_delta_},
    };
    return b;
  }

  void configure(const Params& p, const BuildContext&) override { bindings().apply(p, *this); }

  // u_gor = -grad psi_or (the same range rule in both).
  bool heuristic_is_gradient() const override { return true; }

  void add_heuristic(const HeuristicInput& in, HeuristicSum& sum) const override {
    const double range = range_for(in.self.obstacles);
    const Vec3& pi = in.self.state.p;
    const double r_c = in.limits.radius;
    Vec3 u = Vec3::Zero();
    for (const BetaPoint& b : in.self.obstacles) {
      const Vec3 pib = pi - b.p;
      const double d = pib.norm();
      if (d < range && d > kTiny && acts(pib, in.self.state.v - b.v, b.radius + r_c))
        u += (-dpsi(d, range) / d) * pib;  // points away from beta
    }
    sum.total += u;
    sum.avoidance += u;
  }

  void add_unary(const UnaryInput& in, const Eigen::Ref<const Eigen::Matrix3Xd>& p,
                 const Eigen::Ref<const Eigen::Matrix3Xd>& v, Eigen::Ref<Eigen::VectorXd> out) const override {
    // Density is what the member perceives now; the candidates do not change it.
    const double range = range_for(in.member.obstacles);
    const double r_c = in.limits.radius;
    for (Eigen::Index m = 0; m < p.cols(); ++m) {
      double s = 0.0;
      for (const BetaPoint& b : in.obstacles) {
        const Vec3 pib = p.col(m) - b.p;
        if (acts(pib, v.col(m) - b.v, b.radius + r_c)) s += psi(pib.norm(), range);
      }
      out(m) += s;
    }
  }

 private:
  // Whether psi_or acts on a robot at p_ib, v_ib from beta: always, or (gate
  // risk_cone) when it closes in on beta within the risk cone. At rest
  // relative to beta, or moving away, theta_ib >= pi/2 > theta_III: no.
  bool acts(const Vec3& pib, const Vec3& vib, double r_sum) const {
    if (!risk_cone_) return true;
    const double dp = pib.norm(), dv = vib.norm();
    if (dp < kTiny || dv < kTiny || -pib.dot(vib) <= 0.0) return false;
    const double theta = std::acos(std::clamp(-pib.dot(vib) / (dp * dv), -1.0, 1.0));
    return theta < std::asin(std::min(1.0, (1.0 + k_delta_) * r_sum / dp));
  }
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

  double k_or_ = 20.0, r_f_ = 0.421, k_n_ = 1.6, k_delta_ = 0.5;
  bool risk_cone_ = false;
};

}  // namespace
}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::ObstacleRepulsion, "obstacle_repulsion",
                  "obstacle repulsion psi_or within r_f (k_n r_f among dense static obstacles)")
