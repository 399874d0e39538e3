#include "gibbsflock/sensing.hpp"

#include <algorithm>
#include <cmath>

#include "gibbsflock/perception.hpp"
#include "gibbsflock/scene_runtime.hpp"

namespace gibbsflock {

SensingOptions SensingOptions::from(const Params& s, double dt) {
  SensingOptions o;
  // A model that does not declare a setting has its exact value.
  auto real = [&](const char* key, double exact) {
    const Value* v = s.find(key);
    return v && (v->type == ParamType::Double || v->type == ParamType::Int) ? s.get_double(key) : exact;
  };
  auto flag = [&](const char* key, bool exact) {
    const Value* v = s.find(key);
    return v && v->type == ParamType::Bool ? v->b : exact;
  };
  o.position_noise = real("position_noise", 0.0);
  o.velocity_noise = real("velocity_noise", 0.0);
  o.packet_loss = real("packet_loss", 0.0);
  o.max_age = real("max_age", o.max_age);
  o.obstacle_noise = flag("obstacle_noise", o.obstacle_noise);
  o.extrapolate = flag("extrapolate", o.extrapolate);
  o.delay_steps = delay_in_steps(s, real("delay", 0.0), dt);
  return o;
}

void sensing_view(SensingModel& model, const SensingInput& in, const SensingTruth& truth,
                  std::vector<Agent>& neighbours, std::vector<BetaPoint>& obstacles, SensingStats& stats) {
  neighbours.clear();
  obstacles.clear();
  model.view(in, truth, neighbours, obstacles, stats);
  sort_beta_points(obstacles);
}

SensingStage::SensingStage(const SceneRuntime& scene)
    : model_(scene.make_sensing_model()), exact_(model_->exact()),
      options_(SensingOptions::from(scene.sensing_entry().params, scene.settings().info.dt)) {
  if (exact_) return;
  const size_t n = static_cast<size_t>(scene.robot_count());
  view_neighbours_.resize(n);
  view_obstacles_.resize(n);
  stats_.assign(n, SensingStats{});
  // As the perception stage: reserved once, so that the step loop does not grow them.
  const size_t shapes = std::min<size_t>(scene.world().shapes().size() + scene.moving_count(), 256);
  for (size_t i = 0; i < n; ++i) {
    const size_t group = static_cast<size_t>(scene.group_of_robot(static_cast<int>(i)).count);
    view_neighbours_[i].reserve(std::min<size_t>(group - 1, 64));
    view_obstacles_[i].reserve(shapes + std::min<size_t>(n - group, 128));
  }
  const std::vector<uint8_t> every(n, 1);
  model_->start(SensingStart{scene.start_states(), scene.robot_group(), every});
}

SensingStage::~SensingStage() = default;

void SensingStage::perceive(const SensingInput& in, const Perception& truth, RobotLoop& loop) {
  model_->record(in);
  auto view_one = [&](int i) {
    const size_t ui = static_cast<size_t>(i);
    const SensingTruth t{i, truth.neighbours[ui], truth.others[ui], truth.obstacles[ui]};
    sensing_view(*model_, in, t, view_neighbours_[ui], view_obstacles_[ui], stats_[ui]);
  };
  loop(static_cast<int>(view_neighbours_.size()), view_one);
}

SensingStats SensingStage::stats() const {
  SensingStats total;
  for (const SensingStats& s : stats_) total.add(s);
  return total;
}

}  // namespace gibbsflock
