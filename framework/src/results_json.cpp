// The results as JSON, written in one place at the edge: metrics.json
// (docs/results.md) and scene.json (the geometry, for figures and replays).
#include <cmath>
#include <nlohmann/json.hpp>

#include "gibbsflock/metrics.hpp"
#include "gibbsflock/simulator.hpp"

namespace gibbsflock {

namespace {
using nlohmann::json;

json vec(const Vec3& v) { return json{v.x(), v.y(), v.z()}; }

// Each result's fields are named once, as key/value pairs in a `*_fields(io, r)` function that
// both directions walk: Writer puts them into a JSON object, Reader takes them out of one, so
// that metrics.json and its reader cannot drift apart. JSON has no infinity: a distance never
// observed (dist) is null, and so is an optional number without a value (opt).
template <class D>
struct Dist {
  D& value;  // double, or const double when written
};
template <class O>
struct Opt {
  O& value;  // std::optional<double>, const when written
};
template <class D>
Dist<D> dist(D& d) {
  return {d};
}
// A field added to schema 1 later: files written before it read back as 0.
template <class D>
struct Added {
  D& value;
};
template <class D>
Added<D> added(D& d) {
  return {d};
}
template <class O>
Opt<O> opt(O& o) {
  return {o};
}

struct Writer {
  json& j;
  template <class T>
  void field(const char* key, const T& v) {
    j[key] = v;
  }
  void field(const char* key, Dist<const double> d) { j[key] = std::isfinite(d.value) ? json(d.value) : json(nullptr); }
  void field(const char* key, Added<const double> a) { j[key] = a.value; }
  void field(const char* key, Opt<const std::optional<double>> o) { j[key] = o.value ? json(*o.value) : json(nullptr); }
  template <class T, class... Rest>
  void operator()(const char* key, const T& v, const Rest&... rest) {
    field(key, v);
    if constexpr (sizeof...(Rest) > 0) (*this)(rest...);
  }
};

struct Reader {
  const json& j;
  template <class T>
  void field(const char* key, T& v) {
    v = j.at(key).get<T>();
  }
  void field(const char* key, Added<double> a) { a.value = j.contains(key) ? j.at(key).get<double>() : 0.0; }
  void field(const char* key, Dist<double> d) {
    const json& v = j.at(key);
    d.value = v.is_number() ? v.get<double>() : kNever;
  }
  void field(const char* key, Opt<std::optional<double>> o) {
    const json& v = j.at(key);
    o.value = v.is_number() ? std::optional<double>(v.get<double>()) : std::nullopt;
  }
  template <class T, class... Rest>
  void operator()(const char* key, T&& v, Rest&&... rest) {
    field(key, v);
    if constexpr (sizeof...(Rest) > 0) (*this)(std::forward<Rest>(rest)...);
  }
};

// The object of `r`'s fields.
template <class R, class Fields>
json object_of(const R& r, const Fields& fields) {
  json j = json::object();
  Writer w{j};
  fields(w, r);
  return j;
}

// Every `*_fields(io, r)` gets a Writer and a const result, or a Reader and a result to fill.
const auto robot_fields = [](auto& io, auto& r) {
  io("id", r.id, "group", r.group, "L", r.L, "u_avg", r.u_avg, "u_avg_applied", r.u_avg_applied,
     "r_min", dist(r.r_min), "r_inter_min", dist(r.r_inter_min), "r_static_min", dist(r.r_static_min),
     "r_dynamic_min", dist(r.r_dynamic_min), "final_goal_distance", r.final_goal_distance);
};

// The group's name is its key in "groups".
const auto group_fields = [](auto& io, auto& g) {
  io("count", g.count, "controller", g.controller, "r_dev", g.r_dev, "r_dev_centroid", g.r_dev_centroid,
     "u_avg", g.u_avg, "u_avg_applied", g.u_avg_applied, "L_avg", g.L_avg,
     "r_static_min", dist(g.r_static_min), "r_dynamic_min", dist(g.r_dynamic_min),
     "r_inter_min", dist(g.r_inter_min), "steady_nn_distance", opt(g.steady_nn_distance),
     "steady_samples", g.steady_samples, "final_centroid_goal_distance", g.final_centroid_goal_distance,
     "final_max_robot_goal_distance", g.final_max_robot_goal_distance, "goal_tolerance", added(g.goal_tolerance),
     "time_to_goal", opt(g.time_to_goal),
     "at_goal", g.at_goal, "reference_type", g.reference_type, "reference_build_seconds", g.reference_build_seconds);
};

const auto overall_fields = [](auto& io, auto& o) {
  io("r_dev", o.r_dev, "u_avg", o.u_avg, "u_avg_applied", o.u_avg_applied, "L_avg", o.L_avg,
     "r_static_min", dist(o.r_static_min), "r_dynamic_min", dist(o.r_dynamic_min),
     "r_inter_min", dist(o.r_inter_min), "r_min", dist(o.r_min));
};

const auto controller_fields = [](auto& io, auto& c) {
  io("candidates_per_robot_step", c.candidates_per_robot_step, "iterations_per_robot_step",
     c.iterations_per_robot_step, "energy_evaluations_per_robot_step", c.energy_evaluations_per_robot_step,
     "reused_evaluation_share", c.reused_evaluation_share, "max_iterations", c.max_iterations);
};

// Without the note and the control budget (written only when there is one).
const auto timing_fields = [](auto& io, auto& t) {
  io("t_cal_avg", t.t_cal_avg, "t_cal_per_robot_avg", t.t_cal_per_robot_avg, "control_wall_per_step",
     t.control_wall_per_step, "wall_time", t.wall_time, "real_time_factor", t.real_time_factor, "threads", t.threads);
};

// Without what is derived: the delay in seconds, the loss rate and the mean age.
const auto sensing_fields = [](auto& io, auto& s) {
  io("position_noise", s.options.position_noise, "velocity_noise", s.options.velocity_noise, "packet_loss",
     s.options.packet_loss, "max_age", s.options.max_age, "extrapolate", s.options.extrapolate, "obstacle_noise",
     s.options.obstacle_noise, "states_heard", s.stats.heard, "states_lost", s.stats.lost, "states_held",
     s.stats.held, "states_dropped", s.stats.dropped, "max_age_seen", s.stats.max_age);
};

// The run's own figures, before its robots and groups.
const auto run_fields = [](auto& io, auto& m) {
  io("scene", m.scene, "seed", m.seed, "dt", m.dt, "steps", m.steps, "simulated_time", m.simulated_time);
};

json collisions_json(const RunMetrics& m) {
  json col;
  for (const RuleResult& r : m.collisions) {
    json c{{"robot_steps", r.robot_steps}, {"events", r.events}};
    if (r.threshold) {
      c["threshold"] = *r.threshold;
      Writer{c}("min_distance", dist(r.min_distance));
    }
    col[r.name] = c;
  }
  col["dynamic"]["threshold_note"] = "r_c + r_beta of each obstacle (other-group robots: 2 r_c)";
  return col;
}

json sensing_json(const SensingResult& s, double dt) {
  json j = object_of(s, sensing_fields);
  const SensingStats& st = s.stats;
  const int64_t used = st.heard + st.held;
  j["delay"] = s.options.delay_steps * dt;
  j["loss_rate"] =
      st.heard + st.lost > 0 ? static_cast<double>(st.lost) / static_cast<double>(st.heard + st.lost) : 0.0;
  j["mean_age"] = used > 0 ? st.sum_age / static_cast<double>(used) : 0.0;
  return j;
}

json timing_json(const TimingResult& t) {
  json tm = object_of(t, timing_fields);
  tm["note"] = "wall-clock figures vary between runs; everything else is deterministic";
  if (t.control_budget) {
    tm["control_budget"] = *t.control_budget;
    tm["over_budget_robot_steps"] = t.over_budget_robot_steps;
  }
  return tm;
}

}  // namespace

std::string to_json(const RunMetrics& m) {
  json j = object_of(m, run_fields);
  j["schema"] = m.schema;
  j["robots"] = json::array();
  for (const RobotResult& r : m.robots) j["robots"].push_back(object_of(r, robot_fields));
  json groups = json::object();
  for (const GroupResult& g : m.groups) groups[g.name] = object_of(g, group_fields);
  j["groups"] = groups;
  j["overall"] = object_of(m.overall, overall_fields);
  j["collisions"] = collisions_json(m);
  j["collision_events"] = m.collision_events;
  j["success"] = m.success;
  j["controller_stats"] = object_of(m.controller_stats, controller_fields);
  if (m.sensing) j["sensing"] = sensing_json(*m.sensing, m.dt);
  j["timing"] = timing_json(m.timing);
  if (!m.transport_name.empty())
    j["transport"] = m.transport_json.empty() ? json{{"name", m.transport_name}} : json::parse(m.transport_json);
  return j.dump(2) + "\n";
}

namespace {

// A fresh R with its fields read out of `j`.
template <class R, class Fields>
R result_of(const json& j, const Fields& fields) {
  R r;
  Reader rd{j};
  fields(rd, r);
  return r;
}

void collisions_of(const json& j, RunMetrics& m) {
  const json& col = j.at("collisions");
  for (RuleResult& r : m.collisions) {
    const json& c = col.at(r.name);
    Reader rd{c};
    rd("robot_steps", r.robot_steps, "events", r.events);
    r.threshold = std::nullopt;
    r.min_distance = kNever;
    if (c.contains("threshold")) rd("threshold", opt(r.threshold));
    if (c.contains("min_distance")) rd("min_distance", dist(r.min_distance));
  }
}

void timing_of(const json& tm, TimingResult& t) {
  t = result_of<TimingResult>(tm, timing_fields);
  if (tm.contains("control_budget")) {
    t.control_budget = tm["control_budget"].get<double>();
    t.over_budget_robot_steps = tm.at("over_budget_robot_steps").get<int64_t>();
  }
}

SensingResult sensing_of(const json& se, double dt) {
  SensingResult r = result_of<SensingResult>(se, sensing_fields);
  r.options.delay_steps = static_cast<int>(std::lround(se.at("delay").get<double>() / dt));
  r.stats.sum_age = se.at("mean_age").get<double>() * static_cast<double>(r.stats.heard + r.stats.held);
  return r;
}

void rest_of(const json& j, RunMetrics& m) {
  collisions_of(j, m);
  m.collision_events = j.at("collision_events").get<int64_t>();
  m.success = j.at("success").get<bool>();
  m.controller_stats = result_of<ControllerStats>(j.at("controller_stats"), controller_fields);
  timing_of(j.at("timing"), m.timing);
  if (j.contains("transport")) {
    m.transport_name = j["transport"].value("name", std::string("transport"));
    m.transport_json = j["transport"].dump();
  }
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
    Reader top{j};
    run_fields(top, m);
    for (const json& r : j.at("robots")) m.robots.push_back(result_of<RobotResult>(r, robot_fields));
    for (const auto& [name, g] : j.at("groups").items()) {
      m.groups.push_back(result_of<GroupResult>(g, group_fields));
      m.groups.back().name = name;
    }
    m.overall = result_of<OverallResult>(j.at("overall"), overall_fields);
    rest_of(j, m);
    if (j.contains("sensing")) m.sensing = sensing_of(j["sensing"], m.dt);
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
