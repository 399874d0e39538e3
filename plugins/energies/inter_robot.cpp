// Inter-robot potential psi_ar (the paper's eq. (3)): repulsion below
// r_f, attraction from r_f to k_t r_f, then a linear tail that keeps the
// gradient continuous. Heuristic: u_gar of eq. (14) plus damping.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "gibbsflock/bind.hpp"
#include "gibbsflock/energy.hpp"
#include "inter_robot_kernel.hpp"

namespace gibbsflock {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTiny = 1e-9;  // below this distance n_ij is undefined [m]
constexpr int kChunk = 64;       // candidates of pa per batch (on the stack)
using inter_robot_kernel::Shape;
// Picked once, when the plugin loads, by the CPU it runs on.
const inter_robot_kernel::PsiColumn psi_column = inter_robot_kernel::pick_psi_column();

class InterRobot final : public Energy {
 public:
  static const ParamBindings<InterRobot>& bindings() {
    static const ParamBindings<InterRobot> b{
        {ParamSpec::positive("k_a", 12.0, "", "pairwise gain k_a"), &InterRobot::k_a_},
        {ParamSpec::real("k_t", 2.0, "", 0.0, 2.0, "attraction range factor k_t (linear tail beyond k_t r_f)")
             .open_lower(),
         &InterRobot::k_t_},
        {ParamSpec::positive("r_f", 0.421, "m", "characteristic inter-robot distance r_f (energy minimum)"),
         &InterRobot::r_f_},
        {ParamSpec::positive("k_av", 40.0, "1/s", "velocity damping gain k_av of the heuristic term"),
         &InterRobot::k_av_},
        {ParamSpec::choice("cosine", "polynomial", {"polynomial", "libm"},
                           "how the pairwise matrices evaluate cos: polynomial (vectorised, within a few ulp of "
                           "libm) or libm (std::cos per entry, 2-3x slower; exactly the evaluation used before "
                           "the polynomial, docs/deviations.md)")
             .not_tunable(),
         [](InterRobot& e, const std::string& c) { e.libm_cosine_ = c == "libm"; }},
    };
    return b;
  }

  void configure(const Params& p, const BuildContext&) override {
    bindings().apply(p, *this);
    d_t_ = k_t_ * r_f_;
    inv_r_f_ = 1.0 / r_f_;
    // The tail's constant slope and offset, so psi and its gradient are continuous at k_t r_f.
    tail_slope_ = -k_a_ * kPi / r_f_ * std::sin(kPi * k_t_);
    tail_offset_ = k_a_ * (1.0 + std::cos(kPi * k_t_));
  }

  bool is_pairwise() const override { return true; }
  // u_gar = -grad psi_ar over the neighbours; the damping -k_av (v_i - v_j) vanishes at v_i = v_j.
  bool heuristic_is_gradient() const override { return true; }

  void add_heuristic(const HeuristicInput& in, HeuristicSum& sum) const override {
    const Vec3& pi = in.self.state.p;
    const Vec3& vi = in.self.state.v;
    Vec3 u = Vec3::Zero();
    for (const RobotState& nb : in.neighbours) {
      const Vec3 pij = pi - nb.p;
      const double d = pij.norm();
      if (d > kTiny) u += (-dpsi(d) / d) * pij;  // -grad psi_ar = -psi'(d) n_ij
      u -= k_av_ * (vi - nb.v);
    }
    sum.total += u;
  }

  // One branch-free loop down each column of out, which the compiler turns
  // into SIMD code (inter_robot_kernel.hpp): the cosine is a polynomial, not libm's
  // scalar call, which was a third of a doors step and 43 % of a scale step
  // (docs/performance.md).
  void add_pairwise(const Eigen::Ref<const Eigen::Matrix3Xd>& pa, const Eigen::Ref<const Eigen::Matrix3Xd>&,
                    const Eigen::Ref<const Eigen::Matrix3Xd>& pb, const Eigen::Ref<const Eigen::Matrix3Xd>&,
                    Eigen::Ref<Eigen::MatrixXd> out) const override {
    const Eigen::Index na = pa.cols(), nb = pb.cols();
    if (libm_cosine_) {
      for (Eigen::Index n = 0; n < nb; ++n)
        for (Eigen::Index m = 0; m < na; ++m) out(m, n) += psi_libm((pa.col(m) - pb.col(n)).norm());
      return;
    }
    const Shape shape{k_a_, inv_r_f_, d_t_, tail_slope_, tail_offset_};
    alignas(64) double xa[kChunk], ya[kChunk], za[kChunk], v[kChunk];
    for (Eigen::Index m0 = 0; m0 < na; m0 += kChunk) {
      const int k = static_cast<int>(std::min<Eigen::Index>(kChunk, na - m0));
      // A chunk of a's candidates, coordinates side by side (the input is 3 x n).
      for (int m = 0; m < k; ++m) {
        xa[m] = pa(0, m0 + m);
        ya[m] = pa(1, m0 + m);
        za[m] = pa(2, m0 + m);
      }
      for (Eigen::Index n = 0; n < nb; ++n) {
        psi_column(shape, xa, ya, za, pb(0, n), pb(1, n), pb(2, n), k, v);
        out.col(n).segment(m0, k) += Eigen::Map<const Eigen::VectorXd>(v, k);
      }
    }
  }

 private:
  double psi_libm(double d) const {
    if (d <= d_t_) return k_a_ * (1.0 + std::cos(kPi * d / r_f_));
    return tail_slope_ * (d - d_t_) + tail_offset_;
  }
  // d psi / d d.
  double dpsi(double d) const {
    if (d <= d_t_) return -k_a_ * kPi / r_f_ * std::sin(kPi * d / r_f_);
    return tail_slope_;
  }

  double k_a_ = 12.0, k_t_ = 2.0, r_f_ = 0.421, k_av_ = 40.0;
  bool libm_cosine_ = false;
  double d_t_ = 0.842, tail_slope_ = 0.0, tail_offset_ = 24.0, inv_r_f_ = 1.0 / 0.421;
};

}  // namespace
}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::InterRobot, "inter_robot",
                  "inter-robot attraction/repulsion psi_ar with gradient and velocity damping")
