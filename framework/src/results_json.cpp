// The results as JSON, written in one place at the edge: metrics.json
// (docs/results.md) and scene.json (the geometry, for figures and replays).
#include <cmath>
#include <nlohmann/json.hpp>

#include "gibbsflock/metrics.hpp"
#include "gibbsflock/simulator.hpp"

namespace gibbsflock {

namespace {
using nlohmann::json;

// JSON has no infinity: a distance never observed is written as null.
json dist(double d) { return std::isfinite(d) ? json(d) : json(nullptr); }
json optional(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }
json vec(const Vec3& v) { return json{v.x(), v.y(), v.z()}; }

json robot_json(const RobotResult& r) {
  return json{{"id", r.id},
              {"group", r.group},
              {"L", r.L},
              {"u_avg", r.u_avg},
              {"u_avg_applied", r.u_avg_applied},
              {"r_min", dist(r.r_min)},
              {"r_inter_min", dist(r.r_inter_min)},
              {"r_static_min", dist(r.r_static_min)},
              {"r_dynamic_min", dist(r.r_dynamic_min)},
              {"final_goal_distance", r.final_goal_distance}};
}

json group_json(const GroupResult& g) {
  return json{{"count", g.count},
              {"controller", g.controller},
              {"r_dev", g.r_dev},
              {"r_dev_centroid", g.r_dev_centroid},
              {"u_avg", g.u_avg},
              {"u_avg_applied", g.u_avg_applied},
              {"L_avg", g.L_avg},
              {"r_static_min", dist(g.r_static_min)},
              {"r_dynamic_min", dist(g.r_dynamic_min)},
              {"r_inter_min", dist(g.r_inter_min)},
              {"steady_nn_distance", optional(g.steady_nn_distance)},
              {"steady_samples", g.steady_samples},
              {"final_centroid_goal_distance", g.final_centroid_goal_distance},
              {"final_max_robot_goal_distance", g.final_max_robot_goal_distance},
              {"time_to_goal", optional(g.time_to_goal)},
              {"at_goal", g.at_goal},
              {"reference_type", g.reference_type},
              {"reference_build_seconds", g.reference_build_seconds}};
}

json collisions_json(const RunMetrics& m) {
  json col;
  for (const RuleResult& r : m.collisions) {
    json c{{"robot_steps", r.robot_steps}, {"events", r.events}};
    if (r.threshold) {
      c["threshold"] = *r.threshold;
      c["min_distance"] = dist(r.min_distance);
    }
    col[r.name] = c;
  }
  col["dynamic"]["threshold_note"] = "r_c + r_beta of each obstacle (other-group robots: 2 r_c)";
  return col;
}

json sensing_json(const SensingResult& s, double dt) {
  const SensingStats& st = s.stats;
  const int64_t used = st.heard + st.held;
  return json{{"position_noise", s.options.position_noise},
              {"velocity_noise", s.options.velocity_noise},
              {"delay", s.options.delay_steps * dt},
              {"packet_loss", s.options.packet_loss},
              {"states_heard", st.heard},
              {"states_lost", st.lost},
              {"states_held", st.held},
              {"states_dropped", st.dropped},
              {"loss_rate", st.heard + st.lost > 0
                                ? static_cast<double>(st.lost) / static_cast<double>(st.heard + st.lost)
                                : 0.0},
              {"mean_age", used > 0 ? st.sum_age / static_cast<double>(used) : 0.0},
              {"max_age", s.options.max_age},
              {"extrapolate", s.options.extrapolate},
              {"obstacle_noise", s.options.obstacle_noise},
              {"max_age_seen", st.max_age}};
}

json timing_json(const TimingResult& t) {
  json tm{{"note", "wall-clock figures vary between runs; everything else is deterministic"},
          {"t_cal_avg", t.t_cal_avg},
          {"t_cal_per_robot_avg", t.t_cal_per_robot_avg},
          {"control_wall_per_step", t.control_wall_per_step},
          {"wall_time", t.wall_time},
          {"real_time_factor", t.real_time_factor},
          {"threads", t.threads}};
  if (t.control_budget) {
    tm["control_budget"] = *t.control_budget;
    tm["over_budget_robot_steps"] = t.over_budget_robot_steps;
  }
  return tm;
}

}  // namespace

std::string to_json(const RunMetrics& m) {
  json j;
  j["schema"] = m.schema;
  j["scene"] = m.scene;
  j["seed"] = m.seed;
  j["dt"] = m.dt;
  j["steps"] = m.steps;
  j["simulated_time"] = m.simulated_time;
  j["robots"] = json::array();
  for (const RobotResult& r : m.robots) j["robots"].push_back(robot_json(r));
  json groups = json::object();
  for (const GroupResult& g : m.groups) groups[g.name] = group_json(g);
  j["groups"] = groups;
  const OverallResult& o = m.overall;
  j["overall"] = json{{"r_dev", o.r_dev},
                      {"u_avg", o.u_avg},
                      {"u_avg_applied", o.u_avg_applied},
                      {"L_avg", o.L_avg},
                      {"r_static_min", dist(o.r_static_min)},
                      {"r_dynamic_min", dist(o.r_dynamic_min)},
                      {"r_inter_min", dist(o.r_inter_min)},
                      {"r_min", dist(o.r_min)}};
  j["collisions"] = collisions_json(m);
  j["collision_events"] = m.collision_events;
  j["success"] = m.success;
  const ControllerStats& cs = m.controller_stats;
  j["controller_stats"] = json{{"candidates_per_robot_step", cs.candidates_per_robot_step},
                               {"iterations_per_robot_step", cs.iterations_per_robot_step},
                               {"energy_evaluations_per_robot_step", cs.energy_evaluations_per_robot_step},
                               {"reused_evaluation_share", cs.reused_evaluation_share},
                               {"max_iterations", cs.max_iterations}};
  if (m.sensing) j["sensing"] = sensing_json(*m.sensing, m.dt);
  j["timing"] = timing_json(m.timing);
  if (!m.transport_name.empty())
    j["transport"] = m.transport_json.empty() ? json{{"name", m.transport_name}} : json::parse(m.transport_json);
  return j.dump(2) + "\n";
}

std::string Simulation::metrics_json(double wall_seconds) const { return to_json(metrics_->result(*this, wall_seconds)); }

std::string Simulation::scene_geometry_json() const {
  const SceneSettings& s = scene_->settings();
  json j;
  j["arena"] = {{"min", vec(s.arena_min)}, {"max", vec(s.arena_max)}};
  json shapes = json::array();
  for (const auto& sh : world().shapes()) shapes.push_back(json::parse(sh->describe()));
  j["static"] = shapes;
  json sources = json::array();
  for (const auto& src : scene_->sources())
    sources.push_back({{"type", src->type_name()}, {"name", src->instance_name()}, {"shapes", json::parse(src->describe())}});
  j["sources"] = sources;
  json openings = json::array();
  for (const auto& o : world().openings())
    openings.push_back({{"tag", o.tag},
                        {"center", vec(o.center)},
                        {"normal", vec(o.normal)},
                        {"width_axis", vec(o.width_axis)},
                        {"width", o.width},
                        {"height", o.height}});
  j["openings"] = openings;
  json group_list = json::array();
  for (const auto& g : groups())
    group_list.push_back({{"name", g.name}, {"count", g.count}, {"start", vec(g.start)}, {"goal", vec(g.goal)},
                      {"controller", g.controller_type}});
  j["groups"] = group_list;
  j["robot_radius"] = s.limits.radius;
  return j.dump(2) + "\n";
}

}  // namespace gibbsflock
