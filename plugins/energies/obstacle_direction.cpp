// Direction potential psi_od (eq:obstacle avoidance, eq:bump function) and the
// bypass term u_gob (eq:heuristic obstacle avoidance), as fixed in the spec
// (algorithm.md): both act only inside the risk cone theta_ib < theta_III.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Geometry>  // cross()

#include "gibbsflock/energy.hpp"

namespace gibbsflock {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTiny = 1e-9;        // distances [m] and speeds [m/s] treated as zero
constexpr double kParallel = 1e-9;    // |p x v| / (|p||v|) below this: head-on, L3 undefined

class ObstacleDirection final : public Energy {
 public:
  static std::vector<ParamSpec> parameters() {
    return {
        ParamSpec::positive("k_od", 10.0, "", "direction gain k_od"),
        ParamSpec::positive("k_delta", 0.5, "", "risk sector boundary coefficient k_delta"),
        ParamSpec::real("delta", 0.3, "", 0.0, 1.0, "bump start delta of the transition rho").open_lower().open_upper(),
        ParamSpec::real("k_rho", 2.0, "", 1.0, std::numeric_limits<double>::infinity(),
                        "highest-risk level k_rho of the transition rho")
            .open_lower(),
        ParamSpec::positive("k_ob", 10.0, "m/s^2", "bypass gain k_ob of u_gob"),
    };
  }

  void configure(const Params& p, const BuildContext&) override {
    k_od_ = p.get_double("k_od");
    k_delta_ = p.get_double("k_delta");
    delta_ = p.get_double("delta");
    k_rho_ = p.get_double("k_rho");
    k_ob_ = p.get_double("k_ob");
    lambda_ = 1.0 / (1.0 + k_delta_);
  }

  void add_heuristic(const HeuristicInput& in, HeuristicSum& sum) const override {
    const Vec3& pi = in.self.state.p;
    const Vec3& vi = in.self.state.v;
    const double r_c = in.limits.radius;
    Vec3 u = Vec3::Zero();
    for (const BetaPoint& b : in.self.obstacles) {
      const Vec3 pib = pi - b.p;
      const Vec3 vib = vi - b.v;
      const double dp = pib.norm(), dv = vib.norm();
      if (dp < kTiny || dv < kTiny || -pib.dot(vib) <= 0.0) continue;  // at rest relative to it, or moving away
      const double theta = angle_to_obstacle(pib, vib, dp, dv);
      const double theta3 = theta_III(dp, b.radius + r_c);
      if (!(theta < theta3)) continue;  // outside the risk cone: no bypass
      const Vec3 L1 = -pib / dp;
      Vec3 L3 = -pib.cross(vib);
      const double c = L3.norm();
      if (c > kParallel * dp * dv) {
        L3 /= c;
      } else {
        // Head-on: a fixed world axis (z, or x if L1 is vertical), made orthogonal
        // to L1, so that two robots meeting head-on each turn to their own left.
        L3 = Vec3::UnitZ() - L1.z() * L1;
        if (L3.norm() < 1e-6) L3 = Vec3::UnitX() - L1.x() * L1;
        L3.normalize();
      }
      const Vec3 L2 = L3.cross(L1);
      const Vec3 v_ob = std::cos(theta3) * L1 + std::sin(theta3) * L2;
      u += (k_ob_ / v_ob.norm()) * v_ob;
    }
    sum.total += u;
    sum.avoidance += u;
  }

  void add_unary(const UnaryInput& in, const Eigen::Ref<const Eigen::Matrix3Xd>& p,
                 const Eigen::Ref<const Eigen::Matrix3Xd>& v, Eigen::Ref<Eigen::VectorXd> out) const override {
    const double r_c = in.limits.radius;
    const double ug = in.u_avoid.norm();
    if (ug < kTiny) return;  // no reference direction: the angle term is 0 for every candidate
    for (Eigen::Index m = 0; m < p.cols(); ++m) {
      const double vm = v.col(m).norm();
      if (vm < kTiny) continue;
      const double cosang = std::clamp(v.col(m).dot(in.u_avoid) / (vm * ug), -1.0, 1.0);
      const double dir = std::exp(std::acos(cosang)) - 1.0;
      if (dir == 0.0) continue;
      double risk = 0.0;
      for (const BetaPoint& b : in.obstacles) {
        const Vec3 pib = p.col(m) - b.p;
        const Vec3 vib = v.col(m) - b.v;
        risk += rho_of(pib, vib, b.radius + r_c);
      }
      out(m) += k_od_ * risk * dir;
    }
  }

 private:
  // theta_ib: angle between the relative velocity and the direction to the obstacle.
  static double angle_to_obstacle(const Vec3& pib, const Vec3& vib, double dp, double dv) {
    return std::acos(std::clamp(-pib.dot(vib) / (dp * dv), -1.0, 1.0));
  }
  double theta_III(double dp, double r_sum) const {
    return std::asin(std::min(1.0, (1.0 + k_delta_) * r_sum / dp));
  }
  // rho(lambda, delta, z) of one beta-point; 0 when moving away (theta_ib >= pi/2).
  double rho_of(const Vec3& pib, const Vec3& vib, double r_sum) const {
    const double dp = pib.norm(), dv = vib.norm();
    // theta_ib >= pi/2 (moving away) tested on the sign, exact at the boundary.
    if (dp < kTiny || dv < kTiny || -pib.dot(vib) <= 0.0) return 0.0;
    const double theta = angle_to_obstacle(pib, vib, dp, dv);
    const double z = dp * std::sin(theta) / ((1.0 + k_delta_) * r_sum);
    return bump(z);
  }
  // eq:bump function, cases in the order written, first match wins (with
  // delta < lambda the middle case is empty, as algorithm.md intends).
  double bump(double z) const {
    if (z >= 0.0 && z < lambda_) return k_rho_;
    if (z >= lambda_ && z < delta_) return 1.0;
    if (z >= delta_ && z < 1.0) return 0.5 * (1.0 + std::cos(kPi * (z - delta_) / (1.0 - delta_)));
    return 0.0;
  }

  double k_od_ = 10.0, k_delta_ = 0.5, delta_ = 0.3, k_rho_ = 2.0, k_ob_ = 10.0;
  double lambda_ = 1.0 / 1.5;
};

}  // namespace
}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::ObstacleDirection, "obstacle_direction",
                  "risk-sector direction potential psi_od and bypass term u_gob")
