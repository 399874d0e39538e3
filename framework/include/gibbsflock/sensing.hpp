// Imperfect sensing and communication: how robot i perceives another robot j
// (the realism knobs of Vasarhelyi's robotsim). The simulator keeps the true
// states for the metrics; controllers see only the perceived view.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "gibbsflock/params.hpp"
#include "gibbsflock/step.hpp"
#include "gibbsflock/types.hpp"

namespace gibbsflock {

class SceneRuntime;

// The scene's `sensing:` section. All zero: exact sensing (the paper's setting).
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
  // Reads a validated `sensing` section; fails at the key if delay is not a multiple of dt.
  static SensingOptions from(const Params& sensing, double dt);
};

// Counter-based draws keyed by (step, observer, target, component): a draw
// does not depend on which thread perceives first or on what else was drawn,
// so noisy runs stay byte-identical across thread counts.
class SensingNoise {
 public:
  explicit SensingNoise(uint64_t seed) : seed_(seed) {}
  double uniform(int64_t step, int observer, int target, int component) const;  // [0, 1)
  double gaussian(int64_t step, int observer, int target, int component) const;  // N(0, 1)
  Vec3 gaussian3(int64_t step, int observer, int target, int component) const;   // components c, c+1, c+2

 private:
  uint64_t seed_;
};

// Per-robot counters of what was heard; summed into metrics.json.
struct SensingStats {
  int64_t heard = 0;    // robot states received fresh
  int64_t lost = 0;     // states missed (packet loss)
  int64_t held = 0;     // missed, but an earlier state was used instead
  int64_t dropped = 0;  // missed with nothing recent enough: the robot was not perceived
  double sum_age = 0.0;  // over every state used (fresh and held)
  double max_age = 0.0;
  void add(const SensingStats& o);
};

// The sensing stage: what each robot hears of the others, from the truth of
// the perception stage (noise, delay, loss with held states). Exact sensing
// (the paper's setting) has no view: controllers see the truth directly.
class SensingModel {
 public:
  SensingModel(const SensingOptions& options, const SceneRuntime& scene);
  bool exact() const { return exact_; }
  const SensingOptions& options() const { return o_; }
  // Once per step before perception: keeps the states that delayed messages carry.
  void record(int64_t step, std::span<const RobotState> states, std::span<const Vec3> u_prev);
  // Robot i's view at `step`: heard neighbours and beta-points (static points exact).
  void view(int64_t step, int i, const Perception& truth, const Limits& limits);
  std::span<const Agent> neighbours(int i) const { return view_neighbours_[static_cast<size_t>(i)]; }
  std::span<Agent> neighbours(int i) { return view_neighbours_[static_cast<size_t>(i)]; }
  const std::vector<BetaPoint>& obstacles(int i) const { return view_obstacles_[static_cast<size_t>(i)]; }
  SensingStats stats() const;

 private:
  struct Heard {
    int32_t id = -1;
    int64_t stamp = 0;  // step the state was measured at
    RobotState state;   // as heard, noise included
    Vec3 u_prev = Vec3::Zero();
  };
  bool hear(int64_t step, int i, int j, RobotState& x, Vec3& u, double& age);

  SensingOptions o_;
  bool exact_ = true;
  SensingNoise noise_;
  double dt_ = 0.05;
  int n_ = 0;
  std::span<const RobotState> now_;  // this step's true states (set by record)
  std::span<const Vec3> now_u_;
  std::vector<RobotState> history_, initial_;  // ring of the last delay+1 steps' states, robot-major per slot
  std::vector<Vec3> history_u_;
  std::vector<std::vector<Heard>> heard_;            // last state received from each robot (with packet loss)
  std::vector<std::vector<Agent>> view_neighbours_;  // neighbours as heard
  std::vector<std::vector<BetaPoint>> view_obstacles_;
  std::vector<SensingStats> stats_;
};

}  // namespace gibbsflock
