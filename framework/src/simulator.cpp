#include "gibbsflock/simulator.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "gibbsflock/command_sources.hpp"
#include "gibbsflock/control_budget.hpp"
#include "gibbsflock/metrics.hpp"

namespace gibbsflock {

Simulation::Simulation(const LoadedScene& scene, const Registry& registry, int threads)
    : Simulation(scene, registry, SimulationOptions{threads, nullptr, CommandSourceKind::kInProcess}) {}

namespace {
// Which groups' commands come from outside: per group, and per robot (what the in-process
// controllers skip). Throws std::invalid_argument on a name that is no group.
std::vector<uint8_t> external_groups(const SceneRuntime& scene, const std::vector<std::string>& names) {
  std::vector<uint8_t> out(scene.groups().size(), 0);
  for (const std::string& name : names) {
    size_t g = 0;
    while (g < scene.groups().size() && scene.groups()[g].name != name) ++g;
    if (g == scene.groups().size())
      throw std::invalid_argument("Simulation: no group '" + name + "' for external commands");
    out[g] = 1;
  }
  return out;
}
}  // namespace

Simulation::Simulation(const LoadedScene& scene, const Registry& registry, const SimulationOptions& options)
    : scene_(std::make_unique<SceneRuntime>(scene, registry, options.threads, -1, options.check_plugins)),
      transport_(options.transport),
      loop_(options.threads),
      sensing_(*scene_),
      perception_(*scene_, !sensing_.exact()) {
  if (transport_ && options.commands != CommandSourceKind::kInProcess)
    throw std::invalid_argument("Simulation: a transport brings the commands; CommandSourceKind::kNodes goes without one");
  if (!options.external_groups.empty() && (transport_ || options.commands != CommandSourceKind::kInProcess))
    throw std::invalid_argument("Simulation: external groups go with the in-process controllers only");
  external_group_ = external_groups(*scene_, options.external_groups);
  external_set_for_.assign(external_group_.size(), -1);
  std::vector<uint8_t> external_robot;
  for (const int g : scene_->robot_group()) external_robot.push_back(external_group_[static_cast<size_t>(g)]);
  if (transport_) commands_ = std::make_unique<TransportCommands>(*transport_);
  else if (options.commands == CommandSourceKind::kNodes)
    commands_ = std::make_unique<RobotNodeCommands>(scene, registry, robot_count(), loop_);
  else commands_ = std::make_unique<InProcessControllers>(*scene_, loop_, std::move(external_robot));
  metrics_ = std::make_unique<MetricsAccumulator>(*scene_);
  budget_ = std::make_unique<ControlBudget>(*scene_, *metrics_);
  const size_t n = static_cast<size_t>(robot_count());
  states_ = scene_->start_states();
  next_states_ = states_;
  u_cmd_.assign(n, Vec3::Zero());
  u_applied_.assign(n, Vec3::Zero());
  u_prev_.assign(n, Vec3::Zero());
  reports_.resize(n);
  compute_seconds_.assign(n, 0.0);
  errors_.resize(n);
  external_u_.assign(n, Vec3::Zero());
  agents_.resize(n);
  cliques_.resize(n);
  for (size_t i = 0; i < n; ++i)
    cliques_[i].reserve(std::min<size_t>(static_cast<size_t>(scene_->group_of_robot(static_cast<int>(i)).count), 65));
}

Simulation::~Simulation() {
  // Controllers before the scene (world, references) they may point to.
  commands_.reset();
}

int64_t Simulation::over_budget_steps() const { return metrics_->over_budget(); }

void Simulation::prepare_step() {
  if (perceived_step_ == step_) return;
  perceive();
  perceived_step_ = step_;
}

void Simulation::step() {
  prepare_step();
  command();
  integrate();
  const StepView view{step_,
                      time(),
                      dt(),
                      states_,
                      next_states_,
                      u_cmd_,
                      u_applied_,
                      &perception_.truth(),
                      reports_,
                      compute_seconds_};
  notify(view);
  states_.swap(next_states_);
  ++step_;
}

void Simulation::finish() {
  prepare_step();
  metrics_->on_finish(*this, states_, perception_.truth());
  for (StepObserver* o : observers_) o->on_finish(*this, states_, perception_.truth());
}

// World and perception at the current state, then what each robot hears.
void Simulation::perceive() {
  ++snapshot_;
  perception_.perceive(time(), states_, loop_);
  const Perception& truth = perception_.truth();
  const int n = robot_count();
  if (!sensing_.exact()) sensing_.perceive(SensingInput{step_, time(), states_, u_prev_, truth.moving}, truth, loop_);
  for (int i = 0; i < n; ++i) {
    const size_t ui = static_cast<size_t>(i);
    const auto& obs = sensing_.exact() ? truth.obstacles[ui] : sensing_.obstacles(i);
    agents_[ui].id = i;
    agents_[ui].state = states_[ui];
    agents_[ui].u_prev = u_prev_[ui];
    agents_[ui].obstacles = std::span<const BetaPoint>(obs.data(), obs.size());
  }
  // A heard neighbour carries the obstacles it perceives itself (what it would share).
  if (!sensing_.exact())
    for (int i = 0; i < n; ++i)
      for (Agent& a : sensing_.neighbours(i)) a.obstacles = agents_[static_cast<size_t>(a.id)].obstacles;
}

void Simulation::build_clique(int i) {
  const size_t ui = static_cast<size_t>(i);
  auto& clique = cliques_[ui];
  clique.clear();
  clique.push_back(agents_[ui]);
  if (sensing_.exact())
    for (int j : truth().neighbours[ui]) clique.push_back(agents_[static_cast<size_t>(j)]);
  else
    for (const Agent& a : sensing_.neighbours(i)) clique.push_back(a);
}

std::span<const Agent> Simulation::clique(int i) {
  build_clique(i);
  const auto& c = cliques_[static_cast<size_t>(i)];
  return {c.data(), c.size()};
}

std::span<const BetaPoint> Simulation::perceived(int i) const {
  const auto& v = sensing_.exact() ? truth().obstacles[static_cast<size_t>(i)] : sensing_.obstacles(i);
  return {v.data(), v.size()};
}

Observation Simulation::observation(int i) {
  build_clique(i);
  const auto& clique = cliques_[static_cast<size_t>(i)];
  return make_observation(time(), dt(), step_, limits(), std::span<const Agent>(clique.data(), clique.size()),
                          scene_->group_of_robot(i).reference.get(), sensing_.exact() ? snapshot_ : 0);
}

// The step's commands from the command source; a failed controller ends the run before the plant.
void Simulation::command() {
  const auto wall0 = std::chrono::steady_clock::now();
  commands_->commands(*this, CommandBatch{u_cmd_, reports_, compute_seconds_, errors_});
  take_external_commands();
  metrics_->add_control_wall(std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count());
  for (int i = 0; i < robot_count(); ++i)
    if (!errors_[static_cast<size_t>(i)].empty()) {
      const GroupRuntime& g = scene_->group_of_robot(i);
      throw RunError("controller '" + g.controller_type + "' " + errors_[static_cast<size_t>(i)] + " (" +
                     robot_at(g, i, step_, time()) + ")");
    }
}

bool Simulation::external(int group) const {
  const size_t g = static_cast<size_t>(group);
  return group >= 0 && g < external_group_.size() && external_group_[g];
}

void Simulation::set_commands(int group, std::span<const Vec3> u) {
  if (!external(group))
    throw std::invalid_argument("Simulation::set_commands: group " + std::to_string(group) +
                                " is not one whose commands are set from outside (SimulationOptions::external_groups)");
  const GroupRuntime& g = scene_->groups()[static_cast<size_t>(group)];
  if (u.size() != static_cast<size_t>(g.count))
    throw std::invalid_argument("Simulation::set_commands: group " + g.name + " has " + std::to_string(g.count) +
                                " robots, " + std::to_string(u.size()) + " commands given");
  std::copy(u.begin(), u.end(), external_u_.begin() + g.first);
  external_set_for_[static_cast<size_t>(group)] = step_;
}

// The external groups' commands of this step, as a controller's: set for this step and finite.
void Simulation::take_external_commands() {
  for (int i = 0; i < robot_count(); ++i) {
    const size_t ui = static_cast<size_t>(i), g = static_cast<size_t>(scene_->robot_group()[ui]);
    if (!external_group_[g]) continue;
    reports_[ui] = ControlReport{};
    compute_seconds_[ui] = 0.0;
    errors_[ui].clear();
    if (external_set_for_[g] != step_)
      errors_[ui] = "got no command for this step: group " + scene_->groups()[g].name +
                    "'s commands are set from outside (Simulation::set_commands)";
    else if (!external_u_[ui].allFinite())
      errors_[ui] = "was given a non-finite command from outside";
    else
      u_cmd_[ui] = external_u_[ui];
  }
}

// The plant: every robot's command saturated and integrated over dt.
void Simulation::integrate() {
  const Plant& plant = scene_->plant();
  for (int i = 0; i < robot_count(); ++i) {
    const size_t ui = static_cast<size_t>(i);
    const PlantStep s = plant.step(states_[ui], u_cmd_[ui], dt());
    u_cmd_[ui] = s.u_saturated;
    u_applied_[ui] = s.u_applied;
    u_prev_[ui] = s.u_applied;
    next_states_[ui] = s.next;
    if (!s.next.p.allFinite() || !s.next.v.allFinite())
      throw RunError("state became non-finite (" + robot_at(scene_->group_of_robot(i), i, step_ + 1, time() + dt()) + ")");
  }
}

void Simulation::notify(const StepView& view) {
  budget_->on_step(*this, view);
  metrics_->on_step(*this, view);
  for (StepObserver* o : observers_) o->on_step(*this, view);
}

}  // namespace gibbsflock
