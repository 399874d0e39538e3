#include "gibbsflock/sensing.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "gibbsflock/perception.hpp"
#include "gibbsflock/scene_runtime.hpp"

namespace gibbsflock {

SensingOptions SensingOptions::from(const Params& s, double dt) {
  SensingOptions o;
  o.position_noise = s.get_double("position_noise");
  o.velocity_noise = s.get_double("velocity_noise");
  o.packet_loss = s.get_double("packet_loss");
  o.max_age = s.get_double("max_age");
  o.obstacle_noise = s.get_bool("obstacle_noise");
  o.extrapolate = s.get_bool("extrapolate");
  const double delay = s.get_double("delay");
  const double steps = delay / dt;
  if (std::abs(steps - std::round(steps)) > 1e-6) {
    std::ostringstream msg;
    msg << "delay (" << delay << " s) must be a multiple of time.dt (" << dt << " s): robots hear states once per step";
    s.fail("delay", msg.str());
  }
  if (std::round(steps) > 10000) s.fail("delay", "delay is more than 10000 steps; the history would not fit");
  o.delay_steps = static_cast<int>(std::lround(steps));
  return o;
}

namespace {
// splitmix64's finaliser: a good 64-bit mix, cheap enough per draw.
uint64_t mix(uint64_t z) {
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}
}  // namespace

double SensingNoise::uniform(int64_t step, int observer, int target, int component) const {
  uint64_t h = mix(seed_ ^ 0x5E45196ULL);
  h = mix(h ^ static_cast<uint64_t>(step));
  h = mix(h ^ (static_cast<uint64_t>(static_cast<uint32_t>(observer)) << 32 | static_cast<uint32_t>(target)));
  h = mix(h ^ static_cast<uint64_t>(component));
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

double SensingNoise::gaussian(int64_t step, int observer, int target, int component) const {
  // Box-Muller on two independent draws; 1 - u keeps the logarithm finite.
  const double u1 = 1.0 - uniform(step, observer, target, 2 * component + 1000);
  const double u2 = uniform(step, observer, target, 2 * component + 1001);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

Vec3 SensingNoise::gaussian3(int64_t step, int observer, int target, int component) const {
  return Vec3(gaussian(step, observer, target, component), gaussian(step, observer, target, component + 1),
              gaussian(step, observer, target, component + 2));
}

void SensingStats::add(const SensingStats& o) {
  heard += o.heard;
  lost += o.lost;
  held += o.held;
  dropped += o.dropped;
  sum_age += o.sum_age;
  max_age = std::max(max_age, o.max_age);
}

SensingModel::SensingModel(const SensingOptions& options, const SceneRuntime& scene)
    : o_(options), exact_(options.exact()), noise_(scene.settings().seed), dt_(scene.settings().dt),
      n_(scene.robot_count()) {
  if (exact_) return;
  const size_t n = static_cast<size_t>(n_);
  heard_.resize(n);
  view_neighbours_.resize(n);
  view_obstacles_.resize(n);
  stats_.assign(n, SensingStats{});
  initial_ = scene.start_states();
  if (o_.delay_steps > 0) {
    history_.assign(n * static_cast<size_t>(o_.delay_steps + 1), RobotState{});
    history_u_.assign(history_.size(), Vec3::Zero());
  }
  // As the perception stage: reserved once, so that the step loop does not grow them.
  const size_t shapes = std::min<size_t>(scene.world().shapes().size() + scene.moving_count(), 256);
  for (size_t i = 0; i < n; ++i) {
    const size_t group = static_cast<size_t>(scene.group_of_robot(static_cast<int>(i)).count);
    heard_[i].reserve(std::min<size_t>(n - 1, 128));
    view_neighbours_[i].reserve(std::min<size_t>(group - 1, 64));
    view_obstacles_[i].reserve(shapes + std::min<size_t>(n - group, 128));
  }
}

void SensingModel::record(int64_t step, std::span<const RobotState> states, std::span<const Vec3> u_prev) {
  now_ = states;
  now_u_ = u_prev;
  if (exact_ || o_.delay_steps == 0) return;
  const size_t slot = static_cast<size_t>(step % (o_.delay_steps + 1)) * static_cast<size_t>(n_);
  std::copy(states.begin(), states.end(), history_.begin() + static_cast<std::ptrdiff_t>(slot));
  std::copy(u_prev.begin(), u_prev.end(), history_u_.begin() + static_cast<std::ptrdiff_t>(slot));
}

// Robot j as robot i hears it at `step`: measured delay_steps ago, plus noise,
// unless its packet is lost this step; then the last state received is used
// while it is younger than max_age. False: not perceived.
bool SensingModel::hear(int64_t step, int i, int j, RobotState& x, Vec3& u, double& age) {
  const size_t uj = static_cast<size_t>(j);
  const int d = o_.delay_steps;
  SensingStats& st = stats_[static_cast<size_t>(i)];
  auto& heard = heard_[static_cast<size_t>(i)];
  if (o_.packet_loss == 0.0 || noise_.uniform(step, i, j, 7) >= o_.packet_loss) {
    if (d == 0) {
      x = now_[uj];
      u = now_u_[uj];
    } else if (step < d) {  // before t = 0 the robots hovered at their start
      x = initial_[uj];
      u = Vec3::Zero();
    } else {
      const size_t slot = static_cast<size_t>((step - d) % (d + 1)) * static_cast<size_t>(n_);
      x = history_[slot + uj];
      u = history_u_[slot + uj];
    }
    if (o_.position_noise > 0) x.p += o_.position_noise * noise_.gaussian3(step, i, j, 0);
    if (o_.velocity_noise > 0) x.v += o_.velocity_noise * noise_.gaussian3(step, i, j, 3);
    age = d * dt_;
    ++st.heard;
    if (o_.packet_loss > 0.0) {
      auto it = std::find_if(heard.begin(), heard.end(), [j](const Heard& h) { return h.id == j; });
      if (it == heard.end()) it = heard.insert(heard.end(), Heard{});
      *it = Heard{j, step - d, x, u};
    }
  } else {
    ++st.lost;
    auto it = std::find_if(heard.begin(), heard.end(), [j](const Heard& h) { return h.id == j; });
    if (it == heard.end() || (step - it->stamp) * dt_ > o_.max_age + 1e-9) {
      ++st.dropped;
      return false;
    }
    ++st.held;
    x = it->state;
    u = it->u_prev;
    age = static_cast<double>(step - it->stamp) * dt_;
  }
  st.sum_age += age;
  st.max_age = std::max(st.max_age, age);
  if (o_.extrapolate) x.p += age * x.v;  // what a robot would do with a stamped message
  return true;
}

void SensingModel::view(int64_t step, int i, const Perception& truth, const Limits& limits) {
  const size_t ui = static_cast<size_t>(i);
  auto& vnb = view_neighbours_[ui];
  auto& vobs = view_obstacles_[ui];
  vnb.clear();
  vobs.clear();
  for (const BetaPoint& b : truth.obstacles[ui])
    if (!b.dynamic) vobs.push_back(b);
  RobotState x;
  Vec3 u;
  double age = 0.0;
  for (int j : truth.neighbours[ui])
    if (hear(step, i, j, x, u, age)) {
      Agent a;
      a.id = j;
      a.state = x;
      a.u_prev = u;
      a.age = age;
      vnb.push_back(a);
    }
  for (int j : truth.others[ui])
    if (hear(step, i, j, x, u, age)) {
      BetaPoint b;
      b.p = x.p;
      b.v = x.v;
      b.radius = limits.radius;
      b.dynamic = true;
      b.source = -1;
      b.age = age;
      vobs.push_back(b);
    }
  const Vec3& p = now_[ui].p;
  for (size_t k = 0; k < truth.moving.size(); ++k) {
    BetaPoint b = truth.moving[k];
    if ((b.p - p).norm() > limits.sensing_radius + b.radius) continue;
    if (o_.obstacle_noise) {
      const int key = n_ + static_cast<int>(k);  // moving obstacles draw after the robots
      if (o_.position_noise > 0) b.p += o_.position_noise * noise_.gaussian3(step, i, key, 0);
      if (o_.velocity_noise > 0) b.v += o_.velocity_noise * noise_.gaussian3(step, i, key, 3);
    }
    vobs.push_back(b);
  }
  // Forget what is too old to be used again (keeps the list short).
  auto& heard = heard_[ui];
  if (o_.packet_loss > 0.0)
    heard.erase(std::remove_if(heard.begin(), heard.end(),
                               [&](const Heard& h) { return (step - h.stamp) * dt_ > o_.max_age + 1e-9; }),
                heard.end());
  sort_beta_points(vobs);
}

SensingStats SensingModel::stats() const {
  SensingStats total;
  for (const SensingStats& s : stats_) total.add(s);
  return total;
}

}  // namespace gibbsflock
