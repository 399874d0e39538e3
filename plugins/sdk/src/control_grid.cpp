#include "gibbsflock/control_grid.hpp"

#include <array>
#include <cmath>
#include <map>
#include <numbers>

namespace gibbsflock {

const ParamBindings<ControlGrid>& ControlGrid::bindings() {
  static const ParamBindings<ControlGrid> b{
      {ParamSpec::integer("k_theta", 12, 1, 360, "azimuth divisions: theta = k1 * 2pi / k_theta").not_tunable(),
       &ControlGrid::k_theta},
      {ParamSpec::integer("k_phi", 12, 1, 360, "elevation divisions: phi = k2 * 2pi / k_phi").not_tunable(),
       &ControlGrid::k_phi},
      {ParamSpec::integer("n_u", 2, 1, 100, "magnitudes u_max/n_u, 2 u_max/n_u, ..., u_max").not_tunable(),
       &ControlGrid::n_u},
      {ParamSpec::boolean("include_zero", false, "also offer the zero control (not in the paper)"),
       &ControlGrid::include_zero},
  };
  return b;
}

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

}  // namespace gibbsflock
