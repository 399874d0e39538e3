#include "gibbsflock/node.hpp"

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
  neighbours_.reserve(32);
  scratch_.reserve(32);
  clique_.reserve(33);
}

RobotNode::~RobotNode() { controller_.reset(); }

void RobotNode::perceive(const PerceptionInput& in, const HeardStates& heard, int i, std::vector<int>& nb,
                         std::vector<BetaPoint>& beta) const {
  perception_begin(in, i, nb, beta);
  const int n = static_cast<int>(heard.states.size());
  for (int j = 0; j < n; ++j)
    if (j != i && heard.known[static_cast<size_t>(j)]) perception_consider(in, i, j, nb, beta);
  perception_end(in, i, nb, beta);
}

Vec3 RobotNode::compute(int64_t step, const HeardStates& heard, ControlReport& report) {
  const size_t n = static_cast<size_t>(robot_count());
  if (heard.states.size() != n || heard.u_prev.size() != n || heard.group.size() != n || heard.known.size() != n ||
      (!heard.age.empty() && heard.age.size() != n))
    throw RunError("heard states do not cover the scene's " + std::to_string(n) + " robots");
  if (!heard.known[static_cast<size_t>(robot_)]) throw RunError("the robot's own state is not known");
  const double t = static_cast<double>(step) * dt();  // as Simulation::time()
  scene_->moving_obstacles(t, moving_);
  PerceptionInput in;
  in.world = &scene_->world();
  in.limits = limits();
  in.states = heard.states;
  in.group = heard.group;
  in.moving = std::span<const BetaPoint>(moving_.data(), moving_.size());
  in.age = heard.age;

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

  const Observation obs = make_observation(t, dt(), step, limits(), std::span<const Agent>(clique_.data(), clique_.size()),
                                           group_runtime().reference.get(), 0);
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
