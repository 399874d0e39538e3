// Direction potential psi_od (the paper's eqs. (5), (6)) and the bypass term
// u_gob (eq. (17)), read as in docs/algorithm.md ("Risk sectors", "Bypass
// direction"): both act only inside the risk cone theta_ib < theta_III.
// Option u_go: per_obstacle gives psi_od one reference direction per beta-point
// (docs/algorithm.md, "Reference direction u_go"; measured in docs/deviations.md,
// not used by any preset) instead of the direction of the sum.
// Option delta_as: how delta of the transition rho is read (docs/deviations.md,
// "Readings"): z_value, as eq. (6) is written (with delta < lambda its middle
// case, Sector II, is empty), or band_fraction, the share of the band
// [lambda, 1) between theta_I and theta_III where rho = 1 (four sectors).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>

#include <Eigen/Geometry>  // cross()

#include "gibbsflock/bind.hpp"
#include "gibbsflock/energy.hpp"

namespace gibbsflock {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTiny = 1e-9;        // distances [m] and speeds [m/s] treated as zero
constexpr double kParallel = 1e-9;    // |p x v| / (|p||v|) below this: head-on, L3 undefined

class ObstacleDirection final : public Energy {
 public:
  static const ParamBindings<ObstacleDirection>& bindings() {
    static const ParamBindings<ObstacleDirection> b{
        {ParamSpec::positive("k_od", 10.0, "", "direction gain k_od"), &ObstacleDirection::k_od_},
        {ParamSpec::positive("k_delta", 0.5, "", "risk sector boundary coefficient k_delta"),
         &ObstacleDirection::k_delta_},
        {ParamSpec::real("delta", 0.3, "", 0.0, 1.0, "bump start delta of the transition rho").open_lower().open_upper(),
         &ObstacleDirection::delta_},
        {ParamSpec::real("k_rho", 2.0, "", 1.0, std::numeric_limits<double>::infinity(),
                         "highest-risk level k_rho of the transition rho")
             .open_lower(),
         &ObstacleDirection::k_rho_},
        {ParamSpec::positive("k_ob", 10.0, "m/s^2", "bypass gain k_ob of u_gob"), &ObstacleDirection::k_ob_},
        {ParamSpec::choice("u_go", "sum", {"sum", "per_obstacle"},
                           "reference direction of psi_od: sum = the direction of sum_beta (u_gob + u_gor) over all "
                           "perceived obstacles (docs/algorithm.md); per_obstacle = each beta's own: its bypass "
                           "direction v_ob at t if beta is in the risk cone at t, else away from beta"),
         [](ObstacleDirection& e, const std::string& u_go) { e.per_obstacle_ = u_go == "per_obstacle"; }},
        {ParamSpec::choice("delta_as", "z_value", {"z_value", "band_fraction"},
                           "how delta is read in rho: z_value = the z where the cosine starts, as eq. (6) is "
                           "written (Sector II empty when delta < lambda); band_fraction = the share of [lambda, 1) "
                           "where rho = 1, the cosine starting at lambda + delta (1 - lambda)"),
         [](ObstacleDirection& e, const std::string& as) { e.band_fraction_ = as == "band_fraction"; }},
    };
    return b;
  }

  void configure(const Params& p, const BuildContext&) override {
    bindings().apply(p, *this);
    lambda_ = 1.0 / (1.0 + k_delta_);
    delta_z_ = band_fraction_ ? lambda_ + delta_ * (1.0 - lambda_) : delta_;
  }

  void add_heuristic(const HeuristicInput& in, HeuristicSum& sum) const override {
    const Vec3& pi = in.self.state.p;
    const Vec3& vi = in.self.state.v;
    const double r_c = in.limits.radius;
    Vec3 u = Vec3::Zero();
    for (const BetaPoint& b : in.self.obstacles) {
      Vec3 v_ob;
      if (bypass(pi, vi, b, r_c, v_ob)) u += k_ob_ * v_ob;
    }
    sum.total += u;
    sum.avoidance += u;
  }

  void add_unary(const UnaryInput& in, const Eigen::Ref<const Eigen::Matrix3Xd>& p,
                 const Eigen::Ref<const Eigen::Matrix3Xd>& v, Eigen::Ref<Eigen::VectorXd> out) const override {
    if (per_obstacle_) {
      add_unary_per_obstacle(in, p, v, out);
      return;
    }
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
  // psi_od = sum_beta k_od rho_beta (exp(angle(v, u_go,beta)) - 1), u_go,beta
  // fixed at t from the member's state and beta at t (in.member.obstacles[k]
  // is in.obstacles[k] before the move to t + H).
  void add_unary_per_obstacle(const UnaryInput& in, const Eigen::Ref<const Eigen::Matrix3Xd>& p,
                              const Eigen::Ref<const Eigen::Matrix3Xd>& v, Eigen::Ref<Eigen::VectorXd> out) const {
    const double r_c = in.limits.radius;
    const std::span<const BetaPoint> now = in.member.obstacles;
    const size_t nb = in.obstacles.size();
    for (size_t k = 0; k < nb; ++k) {
      const BetaPoint& b = in.obstacles[k];
      const BetaPoint& b_now = k < now.size() ? now[k] : b;
      Vec3 ref;
      if (!bypass(in.member.state.p, in.member.state.v, b_now, r_c, ref)) {
        ref = in.member.state.p - b_now.p;  // no bypass direction: away from beta (the u_gor direction)
        const double d = ref.norm();
        if (d < kTiny) continue;
        ref /= d;
      }
      for (Eigen::Index m = 0; m < p.cols(); ++m) {
        const double vm = v.col(m).norm();
        if (vm < kTiny) continue;
        const double risk = rho_of(p.col(m) - b.p, v.col(m) - b.v, b.radius + r_c);
        if (risk == 0.0) continue;
        const double cosang = std::clamp(v.col(m).dot(ref) / vm, -1.0, 1.0);
        out(m) += k_od_ * risk * (std::exp(std::acos(cosang)) - 1.0);
      }
    }
  }

  // The unit bypass direction v_ob of the paper's eq. (17) for a
  // robot at (pi, vi) and beta-point b; false outside the risk cone (or at
  // rest relative to b, or moving away), where there is no bypass.
  bool bypass(const Vec3& pi, const Vec3& vi, const BetaPoint& b, double r_c, Vec3& v_ob_out) const {
    const Vec3 pib = pi - b.p;
    const Vec3 vib = vi - b.v;
    const double dp = pib.norm(), dv = vib.norm();
    if (dp < kTiny || dv < kTiny || -pib.dot(vib) <= 0.0) return false;  // at rest relative to it, or moving away
    const double theta = angle_to_obstacle(pib, vib, dp, dv);
    const double theta3 = theta_III(dp, b.radius + r_c);
    if (!(theta < theta3)) return false;  // outside the risk cone: no bypass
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
    v_ob_out = v_ob / v_ob.norm();
    return true;
  }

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
  // rho of the paper's eq. (6), cases in the order written, first match wins
  // (delta_as z_value with delta < lambda: the middle case is empty;
  // docs/algorithm.md, "Risk sectors"), with delta_z_ the z where the cosine starts.
  double bump(double z) const {
    if (z >= 0.0 && z < lambda_) return k_rho_;
    if (z >= lambda_ && z < delta_z_) return 1.0;
    if (z >= delta_z_ && z < 1.0) return 0.5 * (1.0 + std::cos(kPi * (z - delta_z_) / (1.0 - delta_z_)));
    return 0.0;
  }

  double k_od_ = 10.0, k_delta_ = 0.5, delta_ = 0.3, k_rho_ = 2.0, k_ob_ = 10.0;
  double lambda_ = 1.0 / 1.5;
  double delta_z_ = 0.3;  // delta as a z value (delta_as)
  bool per_obstacle_ = false;
  bool band_fraction_ = false;
};

}  // namespace
}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::ObstacleDirection, "obstacle_direction",
                  "risk-sector direction potential psi_od and bypass term u_gob")
