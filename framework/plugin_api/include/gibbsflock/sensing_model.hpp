// A sensing model: what one robot (the observer) perceives of the others at a
// step, from the states its host has and the observer's true perception of
// them. The scene's `sensing:` entry picks one (docs/sensing.md); the shipped
// ones are `exact` (the paper's setting) and `noisy` (noise, delay, packet
// loss with held states).
//
// The same object serves the simulator and a robot's own node (node.hpp):
//   simulator: states = the truth; view() for every robot;
//   node:      states = what the node heard; view() for the robots of its
//              group (its neighbours carry their own views as their obstacles).
// So a model keeps its per-observer state apart and depends only on what it
// is given (seeded, counter-based draws: SensingNoise), never on call order.
#pragma once
#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include "gibbsflock/plugin.hpp"

namespace gibbsflock {

// Counters of what an observer heard; the host keeps one per observer and sums
// them into metrics.json's `sensing` block.
struct SensingStats {
  int64_t heard = 0;    // robot states received fresh
  int64_t lost = 0;     // states missed (packet loss)
  int64_t held = 0;     // missed, but an earlier state was used instead
  int64_t dropped = 0;  // missed with nothing recent enough: the robot was not perceived
  double sum_age = 0.0;  // over every state used (fresh and held)
  double max_age = 0.0;
  void add(const SensingStats& o) {
    heard += o.heard;
    lost += o.lost;
    held += o.held;
    dropped += o.dropped;
    sum_age += o.sum_age;
    max_age = std::max(max_age, o.max_age);
  }
};

// Counter-based draws keyed by (seed, step, observer, target, component): a
// draw does not depend on which thread or process perceives first or on what
// else was drawn, so a model gives the same view in the simulator with any
// thread count and in a robot's node. (Defined in the host library.)
class SensingNoise {
 public:
  explicit SensingNoise(uint64_t seed = 1) : seed_(seed) {}
  double uniform(int64_t step, int observer, int target, int component) const;  // [0, 1)
  double gaussian(int64_t step, int observer, int target, int component) const;  // N(0, 1)
  Vec3 gaussian3(int64_t step, int observer, int target, int component) const;   // components c, c+1, c+2

 private:
  uint64_t seed_;
};

// A sensing delay [s] in whole steps of dt (robots hear states once per step). Fails through
// p.fail("delay", ...) unless it is a multiple of dt and at most 10000 steps. The one check of
// both a model that declares `delay` and the host's record of the sensing settings.
int delay_in_steps(const Params& p, double delay, double dt);

// Once, before the first step.
struct SensingStart {
  std::span<const RobotState> start;   // every robot's start state, by robot id (before t = 0 the robots hovered there)
  std::span<const int> group;          // every robot's group index
  std::span<const uint8_t> observers;  // 1: view() will be asked for this robot (the simulator: all; a node: its group)
};

// One step as the host has it; the same for every observer of the step.
struct SensingInput {
  int64_t step = 0;
  double t = 0.0;
  std::span<const RobotState> states;  // every robot, by id: the simulator's truth, or what a node heard
  std::span<const Vec3> u_prev;        // every robot's last applied control
  std::span<const BetaPoint> moving;   // every moving obstacle at t, in the scene's order (one per source entry)
};

// The observer's true perception of `states` (perception.hpp): who is in reach.
struct SensingTruth {
  int observer = -1;
  std::span<const int> neighbours;       // same-group robots within r_s, by index
  std::span<const int> others;           // other-group robots within r_s + r_c (any order)
  std::span<const BetaPoint> obstacles;  // its exact beta-points: static closest points, other-group robots, moving obstacles
};

class SensingModel : public Plugin {
 public:
  static constexpr const char* kKind = "sensing";
  // True: every robot perceives the truth. The host then never calls start,
  // record or view: controllers get the perception directly, with no copy,
  // and Observation::snapshot lets a group share work.
  virtual bool exact() const = 0;
  // Once, after configure and before the first record (allocate here).
  virtual void start(const SensingStart& setup) = 0;
  // Once per step, before any view of that step (e.g. keep the states that delayed messages carry).
  virtual void record(const SensingInput& in) = 0;
  // The observer's view at in.step, written into `neighbours` (heard same-group
  // robots: id, state, u_prev, age; the host fills their obstacles) and
  // `obstacles` (every beta-point it perceives; the host sorts them), both
  // empty on entry with room reserved. Counts what it heard into `stats`.
  // Called for several observers at once on different threads: keep
  // per-observer state apart, and do not allocate once the buffers are sized.
  virtual void view(const SensingInput& in, const SensingTruth& truth, std::vector<Agent>& neighbours,
                    std::vector<BetaPoint>& obstacles, SensingStats& stats) = 0;
};

}  // namespace gibbsflock
