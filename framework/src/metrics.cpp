// The paper's metrics (Section IV) and the collision counts, accumulated step
// by step from the truth (never from what a robot heard).
#include "gibbsflock/metrics.hpp"

#include <algorithm>
#include <cmath>

#include "gibbsflock/scene_runtime.hpp"
#include "gibbsflock/simulator.hpp"

namespace gibbsflock {

const GroupResult* RunMetrics::group(const std::string& name) const {
  for (const GroupResult& g : groups)
    if (g.name == name) return &g;
  return nullptr;
}

MetricsAccumulator::MetricsAccumulator(const SceneRuntime& scene) : scene_(scene) {
  robots_.assign(static_cast<size_t>(scene.robot_count()), RobotSums{});
  groups_.assign(scene.groups().size(), GroupSums{});
  const double rc = scene.settings().info.limits.radius;
  const double thresholds[3] = {2 * rc, rc, 2 * rc};
  for (int r = 0; r < 4; ++r) {
    rules_[r].name = kSafetyRuleNames[static_cast<size_t>(r)];
    if (r < 3) rules_[r].threshold = thresholds[r];
  }
}

void MetricsAccumulator::on_step(const Simulation& sim, const StepView& step) {
  accumulate_state(step.t, step.before, *step.truth);
  for (size_t i = 0; i < robots_.size(); ++i) {
    RobotSums& m = robots_[i];
    m.L += (step.after[i].p - step.before[i].p).norm();
    m.sum_u_cmd += step.u_cmd[i].norm();
    m.sum_u_applied += step.u_applied[i].norm();
    const ControlReport& r = step.reports[i];
    sum_compute_ += step.compute_seconds[i];
    candidates_ += r.candidates;
    iterations_ += r.iterations;
    energy_ += r.energy_evaluations;
    reused_ += r.reused_evaluations;
    max_iterations_ = std::max(max_iterations_, r.iterations);
  }
  ++control_steps_;
  (void)sim;
}

void MetricsAccumulator::on_finish(const Simulation& sim, std::span<const RobotState> final_states,
                                   const Perception& truth) {
  accumulate_state(truth.t, final_states, truth);
  (void)sim;
}

void MetricsAccumulator::accumulate_groups(double t, std::span<const RobotState> states, const Perception& truth) {
  const SceneSettings& s = scene_.settings();
  for (size_t gi = 0; gi < groups_.size(); ++gi) {
    const GroupRuntime& g = scene_.groups()[gi];
    const ReferenceSample ref = g.reference->sample(t);
    GroupSums& gm = groups_[gi];
    Vec3 centroid = Vec3::Zero();
    double dev = 0.0, worst = 0.0;
    for (int k = 0; k < g.count; ++k) {
      const size_t i = static_cast<size_t>(g.first + k);
      centroid += states[i].p;
      dev += (states[i].p - ref.p).norm();
      worst = std::max(worst, (states[i].p - g.goal).norm());
      // Steady state: moving with the reference and no obstacle in sight.
      const auto& nbs = truth.neighbours[i];
      if (!nbs.empty() && truth.obstacles[i].empty() && (states[i].v - ref.v).norm() < s.steady_tolerance) {
        double nn = kNever;
        for (int j : nbs) nn = std::min(nn, (states[static_cast<size_t>(j)].p - states[i].p).norm());
        gm.sum_steady_nn += nn;
        ++gm.steady_samples;
      }
    }
    centroid /= g.count;
    gm.sum_r_dev += dev / g.count;
    gm.sum_centroid_dev += (centroid - ref.p).norm();
    if (gm.time_to_goal < 0 && (centroid - g.goal).norm() <= s.centroid_tolerance && worst <= g.goal_tolerance)
      gm.time_to_goal = t;
  }
}

void MetricsAccumulator::accumulate_state(double t, std::span<const RobotState> states, const Perception& truth) {
  accumulate_groups(t, states, truth);
  const SceneSettings& s = scene_.settings();
  const double rc = s.info.limits.radius;
  for (size_t i = 0; i < robots_.size(); ++i) {
    RobotSums& m = robots_[i];
    const Vec3& p = states[i].p;
    double inter = kNever;
    for (int j : truth.neighbours[i]) inter = std::min(inter, (states[static_cast<size_t>(j)].p - p).norm());
    double dyn = kNever;
    bool dyn_violation = false;
    for (const BetaPoint& b : truth.obstacles[i])
      if (b.dynamic) {
        const double d = (b.p - p).norm();
        dyn = std::min(dyn, d);
        dyn_violation = dyn_violation || d <= rc + b.radius;
      }
    const double stat = truth.clearance[i];
    const SceneInfo& arena = s.info;
    const bool outside = !((p.array() >= arena.arena_min.array()).all() && (p.array() <= arena.arena_max.array()).all());
    m.r_inter_min = std::min(m.r_inter_min, inter);
    m.r_dynamic_min = std::min(m.r_dynamic_min, dyn);
    m.r_static_min = std::min(m.r_static_min, stat);
    const bool viol[4] = {inter <= 2 * rc, stat <= rc, dyn_violation, outside};
    const double dist[3] = {inter, stat, dyn};
    for (int r = 0; r < 4; ++r) {
      if (r < 3) rules_[r].min_distance = std::min(rules_[r].min_distance, dist[r]);
      if (viol[r]) {
        ++rules_[r].robot_steps;
        if (!m.in_violation[r]) ++rules_[r].events;
      }
      m.in_violation[r] = viol[r];
    }
  }
  ++samples_;
}

// Per robot and per group, from the sums and the final state.
void MetricsAccumulator::fill_groups(RunMetrics& m, std::span<const RobotState> states, GroupTotals& totals) const {
  const SceneSettings& s = scene_.settings();
  const double steps = static_cast<double>(std::max<int64_t>(1, control_steps_));
  const double samples = static_cast<double>(std::max<int64_t>(1, samples_));
  for (size_t gi = 0; gi < groups_.size(); ++gi) {
    const GroupRuntime& g = scene_.groups()[gi];
    const GroupSums& gs = groups_[gi];
    GroupResult gr;
    gr.name = g.name;
    gr.count = g.count;
    gr.controller = g.controller_type;
    Vec3 centroid = Vec3::Zero();
    double worst = 0.0, L = 0.0, u = 0.0, ua = 0.0;
    for (int k = 0; k < g.count; ++k) {
      const size_t i = static_cast<size_t>(g.first + k);
      const RobotSums& rs = robots_[i];
      centroid += states[i].p;
      worst = std::max(worst, (states[i].p - g.goal).norm());
      RobotResult r;
      r.id = g.first + k;
      r.group = g.name;
      r.L = rs.L;
      r.u_avg = rs.sum_u_cmd / steps;
      r.u_avg_applied = rs.sum_u_applied / steps;
      r.r_inter_min = rs.r_inter_min;
      r.r_static_min = rs.r_static_min;
      r.r_dynamic_min = rs.r_dynamic_min;
      r.r_min = std::min({rs.r_inter_min, rs.r_static_min, rs.r_dynamic_min});
      r.final_goal_distance = (states[i].p - g.goal).norm();
      L += r.L;
      u += r.u_avg;
      ua += r.u_avg_applied;
      gr.r_static_min = std::min(gr.r_static_min, rs.r_static_min);
      gr.r_dynamic_min = std::min(gr.r_dynamic_min, rs.r_dynamic_min);
      gr.r_inter_min = std::min(gr.r_inter_min, rs.r_inter_min);
      m.robots.push_back(std::move(r));
    }
    centroid /= g.count;
    gr.final_centroid_goal_distance = (centroid - g.goal).norm();
    gr.final_max_robot_goal_distance = worst;
    gr.goal_tolerance = g.goal_tolerance;
    gr.at_goal = gr.final_centroid_goal_distance <= s.centroid_tolerance && worst <= g.goal_tolerance;
    gr.r_dev = gs.sum_r_dev / samples;
    gr.r_dev_centroid = gs.sum_centroid_dev / samples;
    gr.u_avg = u / g.count;
    gr.u_avg_applied = ua / g.count;
    gr.L_avg = L / g.count;
    totals.u += u;
    totals.u_applied += ua;
    totals.L += L;
    if (gs.steady_samples > 0) gr.steady_nn_distance = gs.sum_steady_nn / static_cast<double>(gs.steady_samples);
    gr.steady_samples = gs.steady_samples;
    if (gs.time_to_goal >= 0) gr.time_to_goal = gs.time_to_goal;
    gr.reference_type = g.reference->type_name();
    gr.reference_build_seconds = g.reference_build_seconds;
    m.groups.push_back(std::move(gr));
  }
}

RunInfo run_info(const Simulation& sim) {
  RunInfo info;
  info.scene = sim.scene_name();
  info.seed = sim.seed();
  info.dt = sim.dt();
  info.steps = sim.step_index();
  info.simulated_time = sim.time();
  info.threads = sim.threads();
  if (!sim.sensing_model().exact()) info.sensing = SensingResult{sim.sensing(), sim.sensing_stats()};
  info.transport = sim.transport();
  return info;
}

RunMetrics MetricsAccumulator::result(const Simulation& sim, double wall_seconds) const {
  return result(run_info(sim), sim.states(), wall_seconds);
}

RunMetrics MetricsAccumulator::result(const RunInfo& info, std::span<const RobotState> final_states,
                                      double wall_seconds) const {
  RunMetrics m;
  static_cast<RunHeader&>(m) = info;
  GroupTotals totals;
  fill_groups(m, final_states, totals);
  bool any_collision = false;
  for (int r = 0; r < 4; ++r) {
    m.collisions[static_cast<size_t>(r)] = rules_[r];
    m.collision_events += rules_[r].events;
    any_collision = any_collision || rules_[r].robot_steps > 0;
  }
  double sum_rdev = 0.0;
  OverallResult& o = m.overall;
  m.success = !any_collision;
  for (const GroupResult& g : m.groups) {
    sum_rdev += g.r_dev;
    o.r_static_min = std::min(o.r_static_min, g.r_static_min);
    o.r_dynamic_min = std::min(o.r_dynamic_min, g.r_dynamic_min);
    o.r_inter_min = std::min(o.r_inter_min, g.r_inter_min);
    m.success = m.success && g.at_goal;
  }
  const double n = std::max<double>(1, static_cast<double>(final_states.size()));
  o.r_dev = sum_rdev / static_cast<double>(std::max<size_t>(1, m.groups.size()));
  o.u_avg = totals.u / n;
  o.u_avg_applied = totals.u_applied / n;
  o.L_avg = totals.L / n;
  o.r_min = std::min({o.r_static_min, o.r_dynamic_min, o.r_inter_min});
  const double steps = static_cast<double>(std::max<int64_t>(1, control_steps_));
  const double rs = std::max<double>(1, static_cast<double>(control_steps_) * n);
  ControllerStats& cs = m.controller_stats;
  cs.candidates_per_robot_step = static_cast<double>(candidates_) / rs;
  cs.iterations_per_robot_step = static_cast<double>(iterations_) / rs;
  cs.energy_evaluations_per_robot_step = static_cast<double>(energy_) / rs;
  cs.reused_evaluation_share = energy_ > 0 ? static_cast<double>(reused_) / static_cast<double>(energy_) : 0.0;
  cs.max_iterations = max_iterations_;
  m.sensing = info.sensing;
  TimingResult& tm = m.timing;
  tm.t_cal_avg = sum_compute_ / steps;
  tm.t_cal_per_robot_avg = sum_compute_ / rs;
  tm.control_wall_per_step = control_wall_ / steps;
  tm.wall_time = wall_seconds;
  tm.real_time_factor = wall_seconds > 0 ? info.simulated_time / wall_seconds : 0.0;
  tm.threads = info.threads;
  if (scene_.settings().control_budget > 0.0) tm.control_budget = scene_.settings().control_budget;
  tm.over_budget_robot_steps = over_budget_;
  if (const CommandTransport* t = info.transport) m.transport = t->stats();
  return m;
}

}  // namespace gibbsflock
