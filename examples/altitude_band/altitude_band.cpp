// altitude_band: keeps robots inside a band of altitudes, e.g. under a low
// ceiling. psi = k_z * max(0, |z - z_c| - h)^2, and its negative gradient as
// the heuristic term. One file, loaded by `type: altitude_band`.
#include <gibbsflock/bind.hpp>
#include <gibbsflock/energy.hpp>

#include <cmath>

namespace gibbsflock {
namespace {

class AltitudeBand : public Energy {
 public:
  // Each parameter bound to the member that takes it (gibbsflock/bind.hpp): the
  // declaration is what `gibbsflock plugins --describe` shows, and configure
  // sets every member from the validated values.
  static const ParamBindings<AltitudeBand>& bindings() {
    static const ParamBindings<AltitudeBand> b{
        {ParamSpec::positive("k_z", 5.0, "1/m^2", "gain of the quadratic penalty outside the band"), &AltitudeBand::k_},
        {ParamSpec::real("center", 1.2, "m", -1e6, 1e6, "altitude of the band's centre"), &AltitudeBand::c_},
        {ParamSpec::real("half_width", 0.3, "m", 0.0, 1e6, "half the band's height"), &AltitudeBand::h_},
    };
    return b;
  }
  void configure(const Params& p, const BuildContext&) override { bindings().apply(p, *this); }
  // The heuristic term is -d psi / dz (the contract kit checks it).
  bool heuristic_is_gradient() const override { return true; }
  void add_heuristic(const HeuristicInput& in, HeuristicSum& sum) const override {
    const double e = excess(in.self.state.p.z());
    sum.total.z() += -2.0 * k_ * e;  // -d/dz of k e^2
  }
  void add_unary(const UnaryInput&, const Eigen::Ref<const Eigen::Matrix3Xd>& p, const Eigen::Ref<const Eigen::Matrix3Xd>&,
                 Eigen::Ref<Eigen::VectorXd> out) const override {
    for (Eigen::Index m = 0; m < p.cols(); ++m) {
      const double e = excess(p(2, m));
      out[m] += k_ * e * e;
    }
  }

 private:
  // Signed distance beyond the band (0 inside).
  double excess(double z) const {
    const double d = z - c_;
    if (std::abs(d) <= h_) return 0.0;
    return d > 0 ? d - h_ : d + h_;
  }
  double k_ = 5.0, c_ = 1.2, h_ = 0.3;
};

}  // namespace
}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::AltitudeBand, "altitude_band", "keeps robots inside a band of altitudes (example)")
