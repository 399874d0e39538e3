// uniform: every candidate of the (theta, phi) grid of the paper's eq. (19)
// (the paper's non-heuristic controller, k_u = 1).
//
// The grid and its distinct directions: gibbsflock/control_grid.hpp.
// Candidate order: magnitude outer (ascending), direction inner; zero last.
#include <stdexcept>
#include <vector>

#include "gibbsflock/control_grid.hpp"
#include "gibbsflock/sampler.hpp"

namespace gibbsflock {

class UniformSampler final : public Sampler {
 public:
  static const ParamBindings<UniformSampler>& bindings() {
    static const ParamBindings<UniformSampler> b{fields_of(&UniformSampler::grid_)};
    return b;
  }

  void configure(const Params& p, const BuildContext&) override {
    bindings().apply(p, *this);
    // Unit directions only: the magnitudes follow the u_max given to sample().
    dirs_ = grid_.directions();
  }

  int capacity() const override { return static_cast<int>(dirs_.size()) * grid_.n_u + (grid_.include_zero ? 1 : 0); }

  int sample(const Vec3& u_g, double u_max, Eigen::Ref<Eigen::Matrix3Xd> out) const override {
    (void)u_g;
    if (out.cols() < capacity()) throw std::length_error("uniform sampler: output buffer is smaller than capacity()");
    int n = 0;
    for (int k = 1; k <= grid_.n_u; ++k) {
      const double mag = u_max * k / grid_.n_u;
      for (const Vec3& d : dirs_) out.col(n++) = mag * d;
    }
    if (grid_.include_zero) out.col(n++).setZero();
    return n;
  }

 private:
  ControlGrid grid_;
  std::vector<Vec3> dirs_;
};

}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::UniformSampler, "uniform",
                  "every candidate of the (theta, phi, magnitude) grid (the paper's non-heuristic set)")
