// A sampler that lies about its buffer for the fault tests: it declares
// `capacity` candidates, writes `extra` more columns past the end of the block
// it is given, and returns the declared count, so the caller cannot tell from
// the return value. (Eigen::Ref does not bounds-check in release builds.)
#include "gibbsflock/sampler.hpp"

namespace {
using namespace gibbsflock;
struct OverrunSampler : Sampler {
  static std::vector<ParamSpec> parameters() {
    return {ParamSpec::integer("capacity", 4, 1, 1000, "declared capacity"),
            ParamSpec::integer("extra", 1, 0, 1000, "columns written past the block")};
  }
  void configure(const Params& p, const BuildContext&) override {
    cap = static_cast<int>(p.get_int("capacity"));
    extra = static_cast<int>(p.get_int("extra"));
  }
  int capacity() const override { return cap; }
  int sample(const Vec3& u_g, double, Eigen::Ref<Eigen::Matrix3Xd> out) const override {
    // Raw pointer writes: what a buggy plugin does, past what `out` covers.
    double* data = out.data();
    for (int k = 0; k < cap + extra; ++k)
      for (int a = 0; a < 3; ++a) data[3 * k + a] = 0.1 * u_g[a];
    return cap;
  }
  int cap = 4, extra = 1;
};
}  // namespace

GIBBSFLOCK_PLUGIN(OverrunSampler, "overrun_sampler", "test sampler that writes past its candidate buffer")
