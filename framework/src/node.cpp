#include "gibbsflock/node.hpp"

#include <algorithm>
#include <cmath>

namespace gibbsflock {

int parse_robot(const std::string& text, const std::vector<GroupRuntime>& groups) {
  const SourceLoc where{"--robot " + text, 0, 0};
  std::string names;
  for (const auto& g : groups) names += (names.empty() ? "" : ", ") + g.name + " (0-" + std::to_string(g.count - 1) + ")";
  const auto slash = text.rfind('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 == text.size())
    throw ConfigError(where, "", "expected GROUP/INDEX, e.g. " + (groups.empty() ? std::string("purple") : groups[0].name) +
                                     "/0; robots: " + names);
  const std::string name = text.substr(0, slash), index = text.substr(slash + 1);
  for (const auto& g : groups) {
    if (g.name != name) continue;
    // Plain decimal digits only ("01", "+1", " 1" are not robot names).
    size_t used = 0;
    long k = -1;
    const bool digits = index.find_first_not_of("0123456789") == std::string::npos && (index == "0" || index[0] != '0');
    try {
      if (digits) k = std::stol(index, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (!digits || used != index.size() || k < 0 || k >= g.count)
      throw ConfigError(where, "", "group " + g.name + " has robots 0-" + std::to_string(g.count - 1) + ", not '" + index + "'");
    return g.first + static_cast<int>(k);
  }
  throw ConfigError(where, "", "no group named '" + name + "'; robots: " + names);
}

namespace {
// The group of robot `robot` in the scene file, or -1 (checked by the caller).
int group_of(const LoadedScene& scene, int robot) {
  int first = 0, g = 0;
  for (const Params& gp : scene.params.get_records("groups")) {
    const int count = static_cast<int>(gp.get_int("count"));
    if (robot >= first && robot < first + count) return g;
    first += count;
    ++g;
  }
  return -1;
}
}  // namespace

RobotNode::RobotNode(const LoadedScene& scene, const Registry& registry, int robot) : robot_(robot) {
  const int g = group_of(scene, robot);
  if (g < 0) throw ConfigError(SourceLoc{scene.file, 0, 0}, "", "no robot " + std::to_string(robot) + " in the scene");
  // Only its own group's reference and its own controller.
  scene_ = std::make_unique<SceneRuntime>(scene, registry, 1, g);
  controller_ = scene_->make_controller(robot);
  sensing_ = scene_->make_sensing_model();
  neighbours_.reserve(32);
  scratch_.reserve(32);
  clique_.reserve(33);
  if (sensing_->exact()) return;
  // The model serves the robots of this node's group (their views are what its neighbours carry).
  const GroupRuntime& gr = group_runtime();
  const size_t n = static_cast<size_t>(robot_count()), count = static_cast<size_t>(gr.count);
  std::vector<uint8_t> observers(n, 0);
  for (int k = 0; k < gr.count; ++k) observers[static_cast<size_t>(gr.first + k)] = 1;
  const size_t shapes = std::min<size_t>(scene_->world().shapes().size() + scene_->moving_count(), 256);
  const size_t others = std::min<size_t>(n - count, 128);
  for (auto* v : {&truth_neighbours_, &truth_others_}) v->resize(count);
  for (auto* v : {&truth_beta_, &view_beta_}) v->resize(count);
  view_neighbours_.resize(count);
  stats_.assign(count, SensingStats{});
  for (size_t k = 0; k < count; ++k) {
    truth_neighbours_[k].reserve(std::min<size_t>(count - 1, 64));
    view_neighbours_[k].reserve(std::min<size_t>(count - 1, 64));
    truth_others_[k].reserve(others);
    truth_beta_[k].reserve(shapes + others);
    view_beta_[k].reserve(shapes + others);
  }
  sensing_->start(SensingStart{scene_->start_states(), scene_->robot_group(), observers});
}

RobotNode::~RobotNode() {
  controller_.reset();
  sensing_.reset();
}

const SensingStats& RobotNode::own_stats() const {
  static const SensingStats none;
  if (stats_.empty()) return none;
  return stats_[static_cast<size_t>(robot_ - group_runtime().first)];
}

void RobotNode::perceive(const PerceptionInput& in, const HeardStates& heard, int i, std::vector<int>& nb,
                         std::vector<BetaPoint>& beta, std::vector<int>* others) const {
  perception_begin(in, i, nb, beta);
  if (others) others->clear();
  const int n = static_cast<int>(heard.states.size());
  for (int j = 0; j < n; ++j)
    if (j != i && heard.known[static_cast<size_t>(j)] &&
        perception_consider(in, i, j, nb, beta) == Perceived::kBeta && others)
      others->push_back(j);
  perception_end(in, i, nb, beta);
}

// The clique from the perception of the heard states (the paper's setting).
void RobotNode::perceive_exact(const PerceptionInput& in, const HeardStates& heard) {
  if (beta_.empty()) beta_.resize(1);
  perceive(in, heard, robot_, neighbours_, beta_[0]);
  if (beta_.size() < neighbours_.size() + 1) beta_.resize(neighbours_.size() + 1);
  // Clique members carry what they perceive themselves (here: computed from the same heard states).
  for (size_t k = 0; k < neighbours_.size(); ++k) perceive(in, heard, neighbours_[k], scratch_, beta_[k + 1]);

  clique_.clear();
  auto member = [&](int id, const std::vector<BetaPoint>& beta) {
    Agent a;
    a.id = id;
    a.state = heard.states[static_cast<size_t>(id)];
    a.u_prev = heard.u_prev[static_cast<size_t>(id)];
    a.obstacles = std::span<const BetaPoint>(beta.data(), beta.size());
    if (id != robot_ && !heard.age.empty()) a.age = heard.age[static_cast<size_t>(id)];
    clique_.push_back(a);
  };
  member(robot_, beta_[0]);
  for (size_t k = 0; k < neighbours_.size(); ++k) member(neighbours_[k], beta_[k + 1]);
}

// The clique through the sensing model, as the simulator makes it: the model
// records the step, then every robot of the group gets its view from its true
// perception of the heard states; a heard neighbour carries its own view.
void RobotNode::perceive_through_model(int64_t step, double t, const PerceptionInput& in, const HeardStates& heard) {
  const GroupRuntime& g = group_runtime();
  const SensingInput sin{step, t, heard.states, heard.u_prev, in.moving};
  sensing_->record(sin);
  for (int k = 0; k < g.count; ++k) {
    const int j = g.first + k;
    const size_t uk = static_cast<size_t>(k), uj = static_cast<size_t>(j);
    if (!heard.known[uj] || heard.group[uj] != group()) {  // not heard, or lost: nobody's neighbour
      view_neighbours_[uk].clear();
      view_beta_[uk].clear();
      continue;
    }
    perceive(in, heard, j, truth_neighbours_[uk], truth_beta_[uk], &truth_others_[uk]);
    const SensingTruth truth{j, truth_neighbours_[uk], truth_others_[uk], truth_beta_[uk]};
    sensing_view(*sensing_, sin, truth, view_neighbours_[uk], view_beta_[uk], stats_[uk]);
  }
  auto view = [&](int id) -> std::span<const BetaPoint> {
    const auto& v = view_beta_[static_cast<size_t>(id - g.first)];
    return {v.data(), v.size()};
  };
  clique_.clear();
  Agent self;
  self.id = robot_;
  self.state = heard.states[static_cast<size_t>(robot_)];
  self.u_prev = heard.u_prev[static_cast<size_t>(robot_)];
  self.obstacles = view(robot_);
  clique_.push_back(self);
  for (Agent a : view_neighbours_[static_cast<size_t>(robot_ - g.first)]) {
    a.obstacles = view(a.id);
    clique_.push_back(a);
  }
}

// A model records every step, in order. Steps the node did not answer (a
// realtime node that fell behind) are recorded with the states it has now,
// the newest it knows; the model then perceives the step asked for.
void RobotNode::record_skipped(int64_t step, const HeardStates& heard) {
  if (step <= last_step_)
    throw RunError("robot " + std::to_string(robot_) + ": step " + std::to_string(step) + " after step " +
                   std::to_string(last_step_) + ": a sensing model needs the steps in increasing order");
  for (int64_t k = last_step_ + 1; k < step; ++k) {
    const double tk = static_cast<double>(k) * dt();
    scene_->moving_obstacles(tk, moving_);
    sensing_->record(SensingInput{k, tk, heard.states, heard.u_prev, moving_});
  }
}

Observation RobotNode::observe(int64_t step, const HeardStates& heard) {
  const size_t n = static_cast<size_t>(robot_count());
  if (heard.states.size() != n || heard.u_prev.size() != n || heard.group.size() != n || heard.known.size() != n ||
      (!heard.age.empty() && heard.age.size() != n))
    throw RunError("heard states do not cover the scene's " + std::to_string(n) + " robots");
  if (!heard.known[static_cast<size_t>(robot_)]) throw RunError("the robot's own state is not known");
  const double t = static_cast<double>(step) * dt();  // as Simulation::time()
  if (!sensing_->exact()) record_skipped(step, heard);  // before moving_ is set for t
  scene_->moving_obstacles(t, moving_);
  PerceptionInput in;
  in.world = &scene_->world();
  in.limits = limits();
  in.states = heard.states;
  in.group = heard.group;
  in.moving = std::span<const BetaPoint>(moving_.data(), moving_.size());
  in.age = heard.age;
  if (sensing_->exact()) perceive_exact(in, heard);
  else perceive_through_model(step, t, in, heard);
  last_step_ = step;
  return make_observation(t, dt(), step, limits(), std::span<const Agent>(clique_.data(), clique_.size()),
                          group_runtime().reference.get(), 0);
}

Vec3 RobotNode::compute(int64_t step, const HeardStates& heard, ControlReport& report) {
  const Observation obs = observe(step, heard);
  report = ControlReport{};
  Vec3 u;
  try {
    u = controller_->compute(obs, report);
  } catch (const std::exception& e) {
    throw RunError("controller '" + group_runtime().controller_type + "' threw: " + e.what() + " (robot " +
                   std::to_string(robot_) + ", step " + std::to_string(step) + ")");
  }
  if (!std::isfinite(u.x()) || !std::isfinite(u.y()) || !std::isfinite(u.z()))
    throw RunError("controller '" + group_runtime().controller_type + "' returned a non-finite control (robot " +
                   std::to_string(robot_) + ", step " + std::to_string(step) + ")");
  return u;
}

}  // namespace gibbsflock
