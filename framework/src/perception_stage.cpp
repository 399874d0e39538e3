// The perception stage: grid, then every robot's perception (perception.hpp).
#include <algorithm>
#include <cmath>

#include "gibbsflock/perception.hpp"
#include "gibbsflock/scene_runtime.hpp"

namespace gibbsflock {

PerceptionStage::PerceptionStage(const SceneRuntime& scene, bool keep_others)
    : scene_(scene), keep_others_(keep_others) {
  const SceneSettings& s = scene.settings();
  const size_t n = static_cast<size_t>(scene.robot_count());
  truth_.neighbours.resize(n);
  truth_.obstacles.resize(n);
  truth_.clearance.assign(n, 0.0);
  if (keep_others_) truth_.others.resize(n);
  // Room for every perception the step loop can meet, so that it never grows
  // a buffer: a point per shape and per moving obstacle up to 256; robots of
  // the own group up to 64 and of other groups up to 128 (robots packed at the
  // lattice spacing see about 30 within r_s; a bound by every robot of the
  // scene would cost memory quadratic in N).
  const size_t shapes = std::min(scene.world().shapes().size() + scene.moving_count(), kReservedShapePoints);
  for (size_t i = 0; i < n; ++i) {
    const size_t group = static_cast<size_t>(scene.group_of_robot(static_cast<int>(i)).count);
    truth_.neighbours[i].reserve(std::min<size_t>(group - 1, kReservedNeighbours));
    truth_.obstacles[i].reserve(shapes + std::min(n - group, 2 * kReservedNeighbours));
    if (keep_others_) truth_.others[i].reserve(std::min<size_t>(n - group, 2 * kReservedNeighbours));
  }
  cell_ = std::max(s.info.limits.sensing_radius + scene.largest_moving_radius(), 1e-3);
  origin_ = s.info.arena_min;
  // The grid covers the arena plus a margin of one cell on each side.
  const Vec3 extent = s.info.arena_max - s.info.arena_min;
  for (int a = 0; a < 3; ++a) cells_[a] = std::max(1, static_cast<int>(std::ceil(extent[a] / cell_)) + 2);
  const int64_t total = static_cast<int64_t>(cells_[0]) * cells_[1] * cells_[2];
  if (total > 50'000'000) throw ConfigError(s.arena_loc, "arena", "arena too large for the neighbour grid");
  cell_start_.assign(static_cast<size_t>(total) + 1, 0);
  cell_cursor_.assign(static_cast<size_t>(total), 0);
  robot_cell_.assign(n, 0);
  cell_items_.assign(n, 0);
}

int PerceptionStage::cell_index(const Vec3& p) const {
  int idx[3];
  for (int a = 0; a < 3; ++a) {
    const int c = static_cast<int>(std::floor((p[a] - origin_[a]) / cell_)) + 1;
    idx[a] = std::clamp(c, 0, cells_[a] - 1);
  }
  return (idx[2] * cells_[1] + idx[1]) * cells_[0] + idx[0];
}

// Counting sort of robots into grid cells; each cell lists its robots by increasing index.
void PerceptionStage::sort_into_cells(std::span<const RobotState> states) {
  const size_t n = states.size();
  std::fill(cell_start_.begin(), cell_start_.end(), 0);
  for (size_t i = 0; i < n; ++i) {
    robot_cell_[i] = cell_index(states[i].p);
    ++cell_start_[static_cast<size_t>(robot_cell_[i]) + 1];
  }
  for (size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
  std::copy(cell_start_.begin(), cell_start_.end() - 1, cell_cursor_.begin());
  for (size_t i = 0; i < n; ++i)
    cell_items_[static_cast<size_t>(cell_cursor_[static_cast<size_t>(robot_cell_[i])]++)] = static_cast<int>(i);
}

void PerceptionStage::perceive_one(const PerceptionInput& in, int i) {
  const size_t ui = static_cast<size_t>(i);
  auto& nb = truth_.neighbours[ui];
  auto& obs = truth_.obstacles[ui];
  if (keep_others_) truth_.others[ui].clear();
  perception_begin(in, i, nb, obs);
  const int c = robot_cell_[ui];
  const int cx = c % cells_[0], cy = (c / cells_[0]) % cells_[1], cz = c / (cells_[0] * cells_[1]);
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int x = cx + dx, y = cy + dy, z = cz + dz;
        if (x < 0 || y < 0 || z < 0 || x >= cells_[0] || y >= cells_[1] || z >= cells_[2]) continue;
        const size_t cc = static_cast<size_t>((z * cells_[1] + y) * cells_[0] + x);
        for (int k = cell_start_[cc]; k < cell_start_[cc + 1]; ++k) {
          const int j = cell_items_[static_cast<size_t>(k)];
          if (j == i) continue;
          if (perception_consider(in, i, j, nb, obs) == Perceived::kBeta && keep_others_) truth_.others[ui].push_back(j);
        }
      }
  // Other-group robots come in grid order: the canonical sort makes the list independent of the grid.
  perception_end(in, i, nb, obs);
  truth_.clearance[ui] = in.world->clearance(in.states[ui].p);
}

void PerceptionStage::perceive(double t, std::span<const RobotState> states, RobotLoop& loop) {
  truth_.t = t;
  scene_.moving_obstacles(t, truth_.moving);
  sort_into_cells(states);
  PerceptionInput in;
  in.world = &scene_.world();
  in.limits = scene_.settings().info.limits;
  in.states = states;
  in.group = scene_.robot_group();
  in.moving = std::span<const BetaPoint>(truth_.moving.data(), truth_.moving.size());
  auto one = [&](int i) { perceive_one(in, i); };
  loop(static_cast<int>(states.size()), one);
}

}  // namespace gibbsflock
