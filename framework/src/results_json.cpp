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
              {"goal_tolerance", g.goal_tolerance},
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

namespace {
double dist_of(const json& v) { return v.is_number() ? v.get<double>() : kNever; }
std::optional<double> optional_of(const json& v) {
  return v.is_number() ? std::optional<double>(v.get<double>()) : std::nullopt;
}

RobotResult robot_of(const json& r) {
  RobotResult o;
  o.id = r.at("id").get<int>();
  o.group = r.at("group").get<std::string>();
  o.L = r.at("L").get<double>();
  o.u_avg = r.at("u_avg").get<double>();
  o.u_avg_applied = r.at("u_avg_applied").get<double>();
  o.r_min = dist_of(r.at("r_min"));
  o.r_inter_min = dist_of(r.at("r_inter_min"));
  o.r_static_min = dist_of(r.at("r_static_min"));
  o.r_dynamic_min = dist_of(r.at("r_dynamic_min"));
  o.final_goal_distance = r.at("final_goal_distance").get<double>();
  return o;
}

GroupResult group_of(const std::string& name, const json& g) {
  GroupResult o;
  o.name = name;
  o.count = g.at("count").get<int>();
  o.controller = g.at("controller").get<std::string>();
  o.r_dev = g.at("r_dev").get<double>();
  o.r_dev_centroid = g.at("r_dev_centroid").get<double>();
  o.u_avg = g.at("u_avg").get<double>();
  o.u_avg_applied = g.at("u_avg_applied").get<double>();
  o.L_avg = g.at("L_avg").get<double>();
  o.r_static_min = dist_of(g.at("r_static_min"));
  o.r_dynamic_min = dist_of(g.at("r_dynamic_min"));
  o.r_inter_min = dist_of(g.at("r_inter_min"));
  o.steady_nn_distance = optional_of(g.at("steady_nn_distance"));
  o.steady_samples = g.at("steady_samples").get<int64_t>();
  o.final_centroid_goal_distance = g.at("final_centroid_goal_distance").get<double>();
  o.final_max_robot_goal_distance = g.at("final_max_robot_goal_distance").get<double>();
  o.goal_tolerance = g.value("goal_tolerance", 0.0);  // absent from files written before it was added
  o.time_to_goal = optional_of(g.at("time_to_goal"));
  o.at_goal = g.at("at_goal").get<bool>();
  o.reference_type = g.at("reference_type").get<std::string>();
  o.reference_build_seconds = g.at("reference_build_seconds").get<double>();
  return o;
}

void rest_of(const json& j, RunMetrics& m) {
  const json& col = j.at("collisions");
  for (RuleResult& r : m.collisions) {
    const json& c = col.at(r.name);
    r.robot_steps = c.at("robot_steps").get<int64_t>();
    r.events = c.at("events").get<int64_t>();
    r.threshold = c.contains("threshold") ? optional_of(c["threshold"]) : std::nullopt;
    r.min_distance = c.contains("min_distance") ? dist_of(c["min_distance"]) : kNever;
  }
  m.collision_events = j.at("collision_events").get<int64_t>();
  m.success = j.at("success").get<bool>();
  const json& cs = j.at("controller_stats");
  m.controller_stats = ControllerStats{cs.at("candidates_per_robot_step").get<double>(),
                                       cs.at("iterations_per_robot_step").get<double>(),
                                       cs.at("energy_evaluations_per_robot_step").get<double>(),
                                       cs.at("reused_evaluation_share").get<double>(),
                                       cs.at("max_iterations").get<int64_t>()};
  const json& tm = j.at("timing");
  TimingResult& t = m.timing;
  t.t_cal_avg = tm.at("t_cal_avg").get<double>();
  t.t_cal_per_robot_avg = tm.at("t_cal_per_robot_avg").get<double>();
  t.control_wall_per_step = tm.at("control_wall_per_step").get<double>();
  t.wall_time = tm.at("wall_time").get<double>();
  t.real_time_factor = tm.at("real_time_factor").get<double>();
  t.threads = tm.at("threads").get<int>();
  if (tm.contains("control_budget")) {
    t.control_budget = tm["control_budget"].get<double>();
    t.over_budget_robot_steps = tm.at("over_budget_robot_steps").get<int64_t>();
  }
  if (j.contains("transport")) {
    m.transport_name = j["transport"].value("name", std::string("transport"));
    m.transport_json = j["transport"].dump();
  }
}

void sensing_of(const json& se, RunMetrics& m, double dt) {
  SensingResult r;
  r.options.position_noise = se.at("position_noise").get<double>();
  r.options.velocity_noise = se.at("velocity_noise").get<double>();
  r.options.delay_steps = static_cast<int>(std::lround(se.at("delay").get<double>() / dt));
  r.options.packet_loss = se.at("packet_loss").get<double>();
  r.options.max_age = se.at("max_age").get<double>();
  r.options.extrapolate = se.at("extrapolate").get<bool>();
  r.options.obstacle_noise = se.at("obstacle_noise").get<bool>();
  r.stats.heard = se.at("states_heard").get<int64_t>();
  r.stats.lost = se.at("states_lost").get<int64_t>();
  r.stats.held = se.at("states_held").get<int64_t>();
  r.stats.dropped = se.at("states_dropped").get<int64_t>();
  r.stats.max_age = se.at("max_age_seen").get<double>();
  r.stats.sum_age = se.at("mean_age").get<double>() * static_cast<double>(r.stats.heard + r.stats.held);
  m.sensing = r;
}
}  // namespace

RunMetrics metrics_from_json(const std::string& text, const std::string& origin) {
  try {
    const json j = json::parse(text);
    const int schema = j.value("schema", 0);
    if (schema > kResultsSchema)
      throw std::runtime_error("results schema " + std::to_string(schema) + " is newer than this build's (" +
                               std::to_string(kResultsSchema) + ")");
    RunMetrics m;
    m.schema = schema;
    m.scene = j.at("scene").get<std::string>();
    m.seed = j.at("seed").get<uint64_t>();
    m.dt = j.at("dt").get<double>();
    m.steps = j.at("steps").get<int64_t>();
    m.simulated_time = j.at("simulated_time").get<double>();
    for (const json& r : j.at("robots")) m.robots.push_back(robot_of(r));
    for (const auto& [name, g] : j.at("groups").items()) m.groups.push_back(group_of(name, g));
    const json& o = j.at("overall");
    m.overall = OverallResult{o.at("r_dev").get<double>(),  o.at("u_avg").get<double>(),
                              o.at("u_avg_applied").get<double>(), o.at("L_avg").get<double>(),
                              dist_of(o.at("r_static_min")), dist_of(o.at("r_dynamic_min")),
                              dist_of(o.at("r_inter_min")),  dist_of(o.at("r_min"))};
    rest_of(j, m);
    if (j.contains("sensing")) sensing_of(j["sensing"], m, m.dt);
    return m;
  } catch (const std::exception& e) {
    throw std::runtime_error(origin + ": not a gibbsflock metrics.json: " + e.what());
  }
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
