// Typed results: the paper's metrics (Section IV) per robot, per group and
// overall, collisions per safety rule, controller counters and timing,
// computed once by the MetricsAccumulator (a step observer). JSON is written
// in one place (results_json.cpp); docs/results.md is the schema.
#pragma once
#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "gibbsflock/provenance.hpp"
#include "gibbsflock/sensing.hpp"
#include "gibbsflock/step.hpp"
#include "gibbsflock/transport.hpp"

namespace gibbsflock {

class SceneRuntime;

inline constexpr int kResultsSchema = 1;
inline constexpr double kNever = std::numeric_limits<double>::infinity();  // a distance never observed

struct RobotResult {
  int id = 0;
  std::string group;
  double L = 0.0;              // path length [m]
  double u_avg = 0.0;          // mean |u| commanded (after saturation) [m/s^2]
  double u_avg_applied = 0.0;  // mean |u| the plant applied
  double r_min = kNever, r_inter_min = kNever, r_static_min = kNever, r_dynamic_min = kNever;
  double final_goal_distance = 0.0;
};

struct GroupResult {
  std::string name;
  int count = 0;
  std::string controller;
  double r_dev = 0.0;           // mean over time of the mean robot distance to the reference point
  double r_dev_centroid = 0.0;  // mean over time of the centroid's distance to it
  double u_avg = 0.0, u_avg_applied = 0.0, L_avg = 0.0;
  double r_static_min = kNever, r_dynamic_min = kNever, r_inter_min = kNever;
  std::optional<double> steady_nn_distance;  // mean nearest-neighbour distance in steady state
  int64_t steady_samples = 0;
  double final_centroid_goal_distance = 0.0, final_max_robot_goal_distance = 0.0;
  double goal_tolerance = 0.0;  // the robots' distance allowed by the success rule (0: not in the file read)
  std::optional<double> time_to_goal;
  bool at_goal = false;
  std::string reference_type;
  double reference_build_seconds = 0.0;
};

struct OverallResult {
  double r_dev = 0.0, u_avg = 0.0, u_avg_applied = 0.0, L_avg = 0.0;
  double r_static_min = kNever, r_dynamic_min = kNever, r_inter_min = kNever, r_min = kNever;
};

// One safety rule: robot-steps in violation, onsets (events) and the closest approach.
struct RuleResult {
  RuleResult() = default;
  explicit RuleResult(const char* rule) : name(rule) {}
  const char* name = "";
  int64_t robot_steps = 0;
  int64_t events = 0;
  std::optional<double> threshold;  // the distance at or below which it is violated (none: arena)
  double min_distance = kNever;
};
enum SafetyRule { kInterRobot = 0, kStatic = 1, kDynamic = 2, kArena = 3 };
inline constexpr std::array<const char*, 4> kSafetyRuleNames = {"inter_robot", "static", "dynamic", "arena"};

struct ControllerStats {
  double candidates_per_robot_step = 0.0, iterations_per_robot_step = 0.0, energy_evaluations_per_robot_step = 0.0;
  double reused_evaluation_share = 0.0;  // of the evaluations, taken from another robot's work in the same step
  int64_t max_iterations = 0;
};

struct SensingResult {
  SensingOptions options;
  SensingStats stats;
};

struct TimingResult {  // wall-clock figures: they vary between runs
  double t_cal_avg = 0.0;            // all robots' control computation per step (the paper's t_cal^avg)
  double t_cal_per_robot_avg = 0.0;
  double control_wall_per_step = 0.0;
  double wall_time = 0.0;
  double real_time_factor = 0.0;
  int threads = 1;
  std::optional<double> control_budget;
  int64_t over_budget_robot_steps = 0;
};

// Which run and how far it went: what a run says about itself (RunInfo) and what its metrics repeat.
struct RunHeader {
  std::string scene;
  uint64_t seed = 1;
  double dt = 0.0;
  int64_t steps = 0;
  double simulated_time = 0.0;
};

struct RunMetrics : RunHeader {
  int schema = kResultsSchema;
  std::vector<RobotResult> robots;
  std::vector<GroupResult> groups;
  OverallResult overall;
  std::array<RuleResult, 4> collisions{RuleResult{kSafetyRuleNames[0]}, RuleResult{kSafetyRuleNames[1]},
                                       RuleResult{kSafetyRuleNames[2]}, RuleResult{kSafetyRuleNames[3]}};
  int64_t collision_events = 0;
  bool success = false;
  ControllerStats controller_stats;
  std::optional<SensingResult> sensing;
  TimingResult timing;
  std::optional<TransportStats> transport;  // none: in-process
  std::vector<PluginProvenance> plugins;    // `provenance.plugins`: the libraries that supplied the plugins

  const GroupResult* group(const std::string& name) const;
};

// metrics.json as text (the one JSON writer of the results): every key in name order, but the groups in
// the order of m.groups (a run's: the scene's).
std::string to_json(const RunMetrics& m);
// Reads a metrics.json back, groups in the file's order: to_json gives the same text again. Throws
// std::runtime_error naming `origin` if the text is not one (or is of a newer schema).
RunMetrics metrics_from_json(const std::string& text, const std::string& origin);

// What a run's metrics say about the run itself, beside the accumulated sums
// (a Simulation gives it; tests build it by hand).
struct RunInfo : RunHeader {
  int threads = 1;
  std::optional<SensingResult> sensing;  // none: exact sensing
  const CommandTransport* transport = nullptr;
};
RunInfo run_info(const Simulation& sim);

// Accumulates the metrics over the steps of a run; result() assembles them.
class MetricsAccumulator : public StepObserver {
 public:
  explicit MetricsAccumulator(const SceneRuntime& scene);
  void on_step(const Simulation& sim, const StepView& step) override;
  void on_finish(const Simulation& sim, std::span<const RobotState> final_states, const Perception& truth) override;
  void add_control_wall(double seconds) { control_wall_ += seconds; }
  void count_over_budget() { ++over_budget_; }
  int64_t over_budget() const { return over_budget_; }
  RunMetrics result(const Simulation& sim, double wall_seconds) const;
  // The same from the run's description and its final states (robots in scene order).
  RunMetrics result(const RunInfo& info, std::span<const RobotState> final_states, double wall_seconds) const;

 private:
  struct RobotSums {
    double L = 0.0, sum_u_cmd = 0.0, sum_u_applied = 0.0;
    double r_inter_min = kNever, r_static_min = kNever, r_dynamic_min = kNever;
    bool in_violation[4] = {false, false, false, false};
  };
  struct GroupSums {
    double sum_r_dev = 0.0, sum_centroid_dev = 0.0, sum_steady_nn = 0.0;
    int64_t steady_samples = 0;
    double time_to_goal = -1.0;
  };
  void accumulate_state(double t, std::span<const RobotState> states, const Perception& truth);
  void accumulate_groups(double t, std::span<const RobotState> states, const Perception& truth);
  struct GroupTotals {  // over every group, summed as the groups' own sums (not mean x count)
    double u = 0.0, u_applied = 0.0, L = 0.0;
  };
  void fill_groups(RunMetrics& m, std::span<const RobotState> states, GroupTotals& totals) const;

  const SceneRuntime& scene_;
  std::vector<RobotSums> robots_;
  std::vector<GroupSums> groups_;
  RuleResult rules_[4];
  int64_t samples_ = 0, control_steps_ = 0, over_budget_ = 0;
  double sum_compute_ = 0.0, control_wall_ = 0.0;
  int64_t candidates_ = 0, iterations_ = 0, energy_ = 0, reused_ = 0, max_iterations_ = 0;
};

}  // namespace gibbsflock
