// The sensing stage of a step: how robot i perceives another robot j, through
// the scene's sensing plugin (sensing_model.hpp; docs/sensing.md). The
// simulator keeps the true states for the metrics; controllers see only the
// perceived view. An exact model (the paper's setting) has no view: the
// controllers see the truth directly.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "gibbsflock/params.hpp"
#include "gibbsflock/sensing_model.hpp"
#include "gibbsflock/step.hpp"
#include "gibbsflock/types.hpp"
#include "gibbsflock/worker_pool.hpp"

namespace gibbsflock {

class SceneRuntime;

// The settings metrics.json reports for a sensing model (its `sensing` block):
// the model's parameters of these names (the `noisy` model declares all of
// them); one it does not declare reads as its exact value (0, or the default).
struct SensingOptions {
  double position_noise = 0.0;  // sigma of Gaussian noise per axis on perceived positions [m]
  double velocity_noise = 0.0;  // sigma on perceived velocities [m/s]
  int delay_steps = 0;          // every heard robot state is this many steps old
  double packet_loss = 0.0;     // probability that i misses j's state in a step
  double max_age = 0.5;         // a held state older than this is forgotten [s]
  bool obstacle_noise = true;   // the noise also applies to moving obstacles
  bool extrapolate = false;     // move a heard state forward by its age at its velocity (p + v age)

  bool exact() const {
    return position_noise == 0.0 && velocity_noise == 0.0 && delay_steps == 0 && packet_loss == 0.0;
  }
  // Reads a validated `sensing` entry's parameters (Params::get_section("sensing")
  // gives them); fails at the key if delay is not a multiple of dt.
  static SensingOptions from(const Params& sensing, double dt);
};

// Observer i's view through a model: clears the buffers, asks the model, then
// sorts the beta-points canonically. The simulator and a robot's node both call it.
void sensing_view(SensingModel& model, const SensingInput& in, const SensingTruth& truth,
                  std::vector<Agent>& neighbours, std::vector<BetaPoint>& obstacles, SensingStats& stats);

// The simulator's sensing stage: the scene's model, and every robot's view with
// buffers reserved once.
class SensingStage {
 public:
  explicit SensingStage(const SceneRuntime& scene);
  ~SensingStage();
  bool exact() const { return exact_; }
  const SensingOptions& options() const { return options_; }
  const SensingModel& model() const { return *model_; }
  // Once per step after perception, when not exact: the model records the
  // step, then every robot's view is made (in parallel).
  void perceive(const SensingInput& in, const Perception& truth, RobotLoop& loop);
  std::span<const Agent> neighbours(int i) const { return view_neighbours_[static_cast<size_t>(i)]; }
  std::span<Agent> neighbours(int i) { return view_neighbours_[static_cast<size_t>(i)]; }
  const std::vector<BetaPoint>& obstacles(int i) const { return view_obstacles_[static_cast<size_t>(i)]; }
  SensingStats stats() const;

 private:
  Owned<SensingModel> model_;
  bool exact_ = true;
  SensingOptions options_;
  std::vector<std::vector<Agent>> view_neighbours_;  // neighbours as heard
  std::vector<std::vector<BetaPoint>> view_obstacles_;
  std::vector<SensingStats> stats_;
};

}  // namespace gibbsflock
