// uniform: every candidate of the (theta, phi) grid of the paper's eq. (19)
// (the paper's non-heuristic controller, k_u = 1).
//
// Directions e(theta, phi) = [cos phi cos theta, cos phi sin theta, sin phi],
// theta = k1 2pi/k_theta, phi = k2 2pi/k_phi, k1 in [0, k_theta), k2 in [0, k_phi).
// The grid repeats directions (the poles for every theta; phi beyond pi/2 gives
// the direction of pi - phi at theta + pi); only the first occurrence in grid
// order (k2 outer, k1 inner) is kept. Magnitudes u_max/n_u, ..., u_max.
// Candidate order: magnitude outer (ascending), direction inner; zero last.
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "gibbsflock/sampler.hpp"

namespace gibbsflock {
namespace {

// Distinct unit directions of the grid, in grid order, first occurrence kept.
// Two directions closer than 1e-9 are the same; distinct grid directions are
// at least ~3e-4 apart for k <= 360. Quantised cells (1e-7) make the search
// linear; the 27 neighbouring cells are checked so cell borders do not matter.
std::vector<Vec3> grid_directions(int k_theta, int k_phi) {
  constexpr double kSame = 1e-9;
  constexpr double kCell = 1e-7;
  std::vector<Vec3> dirs;
  std::map<std::array<long long, 3>, int> cells;
  const double two_pi = 2.0 * std::numbers::pi;
  for (int k2 = 0; k2 < k_phi; ++k2) {
    const double phi = two_pi * k2 / k_phi;
    for (int k1 = 0; k1 < k_theta; ++k1) {
      const double theta = two_pi * k1 / k_theta;
      Vec3 e(std::cos(phi) * std::cos(theta), std::cos(phi) * std::sin(theta), std::sin(phi));
      e.normalize();
      const std::array<long long, 3> key{std::llround(e.x() / kCell), std::llround(e.y() / kCell),
                                         std::llround(e.z() / kCell)};
      bool duplicate = false;
      for (long long dx = -1; dx <= 1 && !duplicate; ++dx)
        for (long long dy = -1; dy <= 1 && !duplicate; ++dy)
          for (long long dz = -1; dz <= 1 && !duplicate; ++dz) {
            auto it = cells.find({key[0] + dx, key[1] + dy, key[2] + dz});
            if (it != cells.end() && (dirs[static_cast<size_t>(it->second)] - e).norm() < kSame) duplicate = true;
          }
      if (duplicate) continue;
      cells.emplace(key, static_cast<int>(dirs.size()));
      dirs.push_back(e);
    }
  }
  return dirs;
}

}  // namespace

class UniformSampler final : public Sampler {
 public:
  static std::vector<ParamSpec> parameters() {
    return {
        ParamSpec::integer("k_theta", 12, 1, 360, "azimuth divisions: theta = k1 * 2pi / k_theta").not_tunable(),
        ParamSpec::integer("k_phi", 12, 1, 360, "elevation divisions: phi = k2 * 2pi / k_phi").not_tunable(),
        ParamSpec::integer("n_u", 2, 1, 100, "magnitudes u_max/n_u, 2 u_max/n_u, ..., u_max").not_tunable(),
        ParamSpec::boolean("include_zero", false, "also offer the zero control (not in the paper)"),
    };
  }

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
