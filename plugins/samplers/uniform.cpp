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
  static std::vector<ParamSpec> parameters() { return control_grid_parameters(); }

  void configure(const Params& p, const BuildContext& ctx) override {
    n_u_ = static_cast<int>(p.get_int("n_u"));
    include_zero_ = p.get_bool("include_zero");
    // Unit directions only: the magnitudes follow the u_max given to sample().
    dirs_ = grid_directions(static_cast<int>(p.get_int("k_theta")), static_cast<int>(p.get_int("k_phi")));
  }

  int capacity() const override { return static_cast<int>(dirs_.size()) * n_u_ + (include_zero_ ? 1 : 0); }

  int sample(const Vec3& u_g, double u_max, Eigen::Ref<Eigen::Matrix3Xd> out) const override {
    (void)u_g;
    if (out.cols() < capacity()) throw std::length_error("uniform sampler: output buffer is smaller than capacity()");
    int n = 0;
    for (int k = 1; k <= n_u_; ++k) {
      const double mag = u_max * k / n_u_;
      for (const Vec3& d : dirs_) out.col(n++) = mag * d;
    }
    if (include_zero_) out.col(n++).setZero();
    return n;
  }

 private:
  std::vector<Vec3> dirs_;
  int n_u_ = 2;
  bool include_zero_ = false;
};

}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::UniformSampler, "uniform",
                  "every candidate of the (theta, phi, magnitude) grid (the paper's non-heuristic set)")
