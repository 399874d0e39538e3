// A sampler that breaks the contract kit's sampler contracts on purpose (tests/contract/).
//   fault: nondeterministic - random directions from a mutable std::mt19937_64: a
//                             second call with the same inputs differs (sampler.deterministic)
//          too_fast         - candidates of magnitude 1.5 u_max (sampler.within_u_max)
#include <cmath>
#include <random>

#include "gibbsflock/sampler.hpp"

namespace {
using namespace gibbsflock;
struct BrokenSampler : Sampler {
  static std::vector<ParamSpec> parameters() {
    return {ParamSpec::choice("fault", "nondeterministic", {"nondeterministic", "too_fast"}, "which contract to break")};
  }
  void configure(const Params& p, const BuildContext&) override {
    too_fast = p.get_string("fault") == "too_fast";
    rng.seed(42);
  }
  int capacity() const override { return 8; }
  int sample(const Vec3& u_g, double u_max, Eigen::Ref<Eigen::Matrix3Xd> out) const override {
    for (int k = 0; k < 8; ++k) {
      if (too_fast) {
        const double a = 2.0 * 3.141592653589793 * k / 8.0;
        out.col(k) = 1.5 * u_max * Vec3(std::cos(a), std::sin(a), 0.0);
      } else {
        std::normal_distribution<double> n(0.0, 1.0);
        Vec3 d(n(rng), n(rng), n(rng));
        out.col(k) = 0.5 * u_max * d.normalized() + 0.0 * u_g;
      }
    }
    return 8;
  }
  bool too_fast = false;
  mutable std::mt19937_64 rng;  // the bug: state that changes with every call
};
}  // namespace

GIBBSFLOCK_PLUGIN(BrokenSampler, "broken_sampler", "test sampler that breaks the sampler contracts on purpose")
