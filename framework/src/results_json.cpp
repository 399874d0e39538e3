// The results as JSON, written in one place at the edge: metrics.json
// (docs/results.md) and scene.json (the geometry, for figures and replays).
#include <cmath>
#include <nlohmann/json.hpp>

#include "gibbsflock/metrics.hpp"
#include "gibbsflock/run.hpp"
#include "gibbsflock/simulator.hpp"

namespace gibbsflock {

namespace {
using nlohmann::json;
// What is read keeps the file's order (the groups'); what is written has every key in name order but the groups.
using ordered_json = nlohmann::ordered_json;

json vec(const Vec3& v) { return json{v.x(), v.y(), v.z()}; }

// Each result's fields are named once, as key/value pairs in a `*_fields(io, r)` function that
// both directions walk: Writer puts them into a JSON object, Reader takes them out of one, so
// that metrics.json and its reader cannot drift apart. JSON has no infinity: a distance never
// observed (dist) is null, and so is an optional number without a value (opt). The other
// wrappers: a field added later (added), an optional value whose key is left out without one
// (if_set), a nested object (obj; of a std::optional: left out without one), an optional object
// that is null without one (obj_or_null), an array of objects (each), a mean written from a sum
// and read back into one (mean_of), and a figure derived from others, written only (derived).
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
template <class O>
struct IfSet {
  O& value;  // std::optional<T>
};
template <class O>
IfSet<O> if_set(O& o) {
  return {o};
}
template <class S, class F>
struct Obj {
  S& value;  // a result, or a std::optional of one
  const F& fields;
};
template <class S, class F>
Obj<S, F> obj(S& s, const F& fields) {
  return {s, fields};
}
template <class O, class F>
struct ObjOrNull {
  O& value;  // std::optional of a result
  const F& fields;
};
template <class O, class F>
ObjOrNull<O, F> obj_or_null(O& o, const F& fields) {
  return {o, fields};
}
template <class V, class F>
struct Each {
  V& value;  // std::vector of results
  const F& fields;
};
template <class V, class F>
Each<V, F> each(V& v, const F& fields) {
  return {v, fields};
}
template <class D>
struct MeanOf {
  D& sum;
  double count;  // of what was summed: the mean is 0 without any
};
template <class D>
MeanOf<D> mean_of(D& sum, double count) {
  return {sum, count};
}
struct Derived {
  double value;
};
Derived derived(double value) { return {value}; }

// The sum whose mean over `count` is exactly `mean`, so that a file read back is written again byte for
// byte. mean * count is one in practice; the sum that gave the mean lies within 2 ulps of it in any case.
double sum_for_mean(double mean, double count) {
  const double guess = mean * count;
  if (!(count > 0) || guess / count == mean) return guess;
  double up = guess, down = guess;
  for (int k = 0; k < 4; ++k) {
    up = std::nextafter(up, kNever);
    down = std::nextafter(down, -kNever);
    if (up / count == mean) return up;
    if (down / count == mean) return down;
  }
  return guess;
}

template <class R, class Fields>
json object_of(const R& r, const Fields& fields);
template <class R, class Fields>
R result_of(const ordered_json& j, const Fields& fields);

struct Writer {
  json& j;
  template <class T>
  void field(const char* key, const T& v) {
    j[key] = v;
  }
  void field(const char* key, Dist<const double> d) { j[key] = std::isfinite(d.value) ? json(d.value) : json(nullptr); }
  void field(const char* key, Added<const double> a) { j[key] = a.value; }
  void field(const char* key, Opt<const std::optional<double>> o) { j[key] = o.value ? json(*o.value) : json(nullptr); }
  template <class T>
  void field(const char* key, IfSet<const std::optional<T>> o) {
    if (o.value) j[key] = *o.value;
  }
  template <class S, class F>
  void field(const char* key, Obj<const S, F> o) {
    j[key] = object_of(o.value, o.fields);
  }
  template <class S, class F>
  void field(const char* key, Obj<const std::optional<S>, F> o) {
    if (o.value) j[key] = object_of(*o.value, o.fields);
  }
  template <class S, class F>
  void field(const char* key, ObjOrNull<const std::optional<S>, F> o) {
    j[key] = o.value ? object_of(*o.value, o.fields) : json(nullptr);
  }
  template <class S, class F>
  void field(const char* key, Each<const std::vector<S>, F> e) {
    json a = json::array();
    for (const S& s : e.value) a.push_back(object_of(s, e.fields));
    j[key] = a;
  }
  void field(const char* key, MeanOf<const double> m) { j[key] = m.count > 0 ? m.sum / m.count : 0.0; }
  void field(const char* key, Derived d) { j[key] = d.value; }
  template <class T, class... Rest>
  void operator()(const char* key, const T& v, const Rest&... rest) {
    field(key, v);
    if constexpr (sizeof...(Rest) > 0) (*this)(rest...);
  }
};

struct Reader {
  const ordered_json& j;
  template <class T>
  void field(const char* key, T& v) {
    v = j.at(key).get<T>();
  }
  void field(const char* key, Added<double> a) { a.value = j.contains(key) ? j.at(key).get<double>() : 0.0; }
  void field(const char* key, Dist<double> d) {
    const ordered_json& v = j.at(key);
    d.value = v.is_number() ? v.get<double>() : kNever;
  }
  void field(const char* key, Opt<std::optional<double>> o) {
    const ordered_json& v = j.at(key);
    o.value = v.is_number() ? std::optional<double>(v.get<double>()) : std::nullopt;
  }
  template <class T>
  void field(const char* key, IfSet<std::optional<T>> o) {
    o.value = j.contains(key) ? std::optional<T>(j.at(key).get<T>()) : std::nullopt;
  }
  template <class S, class F>
  void field(const char* key, Obj<S, F> o) {
    o.value = result_of<S>(j.at(key), o.fields);
  }
  template <class S, class F>
  void field(const char* key, Obj<std::optional<S>, F> o) {
    o.value = j.contains(key) ? std::optional<S>(result_of<S>(j.at(key), o.fields)) : std::nullopt;
  }
  template <class S, class F>
  void field(const char* key, ObjOrNull<std::optional<S>, F> o) {
    const ordered_json& v = j.at(key);
    o.value = v.is_null() ? std::nullopt : std::optional<S>(result_of<S>(v, o.fields));
  }
  template <class S, class F>
  void field(const char* key, Each<std::vector<S>, F> e) {
    e.value.clear();
    for (const ordered_json& item : j.at(key)) e.value.push_back(result_of<S>(item, e.fields));
  }
  void field(const char* key, MeanOf<double> m) { m.sum = sum_for_mean(j.at(key).get<double>(), m.count); }
  void field(const char*, Derived) {}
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

// A sensing model's counters (metrics.json's `sensing` block, and the transport's). The loss rate is
// derived, the mean age read back into the sum of ages.
const auto sensing_count_fields = [](auto& io, auto& s) {
  io("states_heard", s.heard, "states_lost", s.lost, "states_held", s.held, "states_dropped", s.dropped,
     "max_age_seen", s.max_age);
  const int64_t heard_or_lost = s.heard + s.lost;
  io("mean_age", mean_of(s.sum_age, static_cast<double>(s.heard + s.held)), "loss_rate",
     derived(heard_or_lost > 0 ? static_cast<double>(s.lost) / static_cast<double>(heard_or_lost) : 0.0));
};

// Without the delay in seconds (derived from the steps).
const auto sensing_fields = [](auto& io, auto& s) {
  io("position_noise", s.options.position_noise, "velocity_noise", s.options.velocity_noise, "packet_loss",
     s.options.packet_loss, "max_age", s.options.max_age, "extrapolate", s.options.extrapolate, "obstacle_noise",
     s.options.obstacle_noise);
  sensing_count_fields(io, s.stats);
};

// ---- the transport's block ----

const auto mean_max_fields = [](auto& io, auto& m) {
  io("mean", m.mean, "max", m.max, "p95_of_oldest_per_command", if_set(m.p95_of_oldest_per_command));
};

const auto event_fields = [](auto& io, auto& e) {
  io("kind", e.kind, "robot", e.robot, "step", e.step, "t", e.t, "detail", e.detail);
};

const auto node_loss_fields = [](auto& io, auto& l) { io("step", l.step, "t", l.t, "reason", l.reason); };

const auto node_report_fields = [](auto& io, auto& n) {
  io("states_received", n.states_received, "state_rate_hz", n.state_rate_hz, "states_used", n.states_used,
     "states_held", n.states_held, "states_lost", n.states_lost, "robots_dropped", n.robots_dropped,
     "state_age_ticks", obj(n.state_age_ticks, mean_max_fields), "state_age_ms", obj(n.state_age_ms, mean_max_fields),
     "sensing", obj(n.sensing, sensing_count_fields));
};

const auto robot_link_fields = [](auto& io, auto& r) {
  io("robot", r.robot, "commands", r.commands, "braked_steps", r.braked_steps, "timeouts", if_set(r.timeouts),
     "stale_steps", if_set(r.stale_steps), "command_age_ticks", obj(r.command_age_ticks, mean_max_fields),
     "command_latency_ms", obj(r.command_latency_ms, mean_max_fields), "lost", obj_or_null(r.lost, node_loss_fields),
     "node", obj(r.node, node_report_fields));
};

const auto link_fields = [](auto& io, auto& l) {
  io("mode", l.mode, "domain", l.domain, "timeout", if_set(l.timeout), "timeouts", if_set(l.timeouts), "rate",
     if_set(l.rate), "hold", if_set(l.hold), "late_ticks", if_set(l.late_ticks), "stale_robot_steps",
     if_set(l.stale_robot_steps), "command_age_ticks", obj(l.command_age_ticks, mean_max_fields));
  io("robots", l.robots, "wall_seconds", l.wall_seconds, "wait_per_step", l.wait_per_step, "ticks_published",
     l.ticks_published, "states_published", l.states_published, "state_publish_rate_hz", l.state_publish_rate_hz,
     "commands_received", l.commands_received, "command_rate_hz", l.command_rate_hz, "braked_robot_steps",
     l.braked_robot_steps, "command_latency_ms", obj(l.command_latency_ms, mean_max_fields), "lost_nodes",
     l.lost_nodes, "node_state_rate_hz", l.node_state_rate_hz);
  io("states_received_by_nodes", l.states_received_by_nodes, "states_used", l.states_used, "states_held",
     l.states_held, "states_lost", l.states_lost, "loss_rate", l.loss_rate, "robots_dropped", l.robots_dropped,
     "state_age_ticks", obj(l.state_age_ticks, mean_max_fields), "state_age_ms", obj(l.state_age_ms, mean_max_fields),
     "sensing", obj(l.sensing, sensing_count_fields), "events", each(l.events, event_fields), "per_robot",
     each(l.per_robot, robot_link_fields));
};

// The name, and the link's figures beside it when the transport has them.
const auto transport_name_fields = [](auto& io, auto& t) { io("name", t.name); };

// The run's own figures, before its robots and groups.
const auto run_fields = [](auto& io, auto& m) {
  io("scene", m.scene, "seed", m.seed, "dt", m.dt, "steps", m.steps, "simulated_time", m.simulated_time);
};

const auto provenance_fields = [](auto& io, auto& p) {
  io("kind", p.kind, "type", p.type, "library", p.library, "sha256", p.sha256, "abi", p.abi, "fingerprint",
     p.fingerprint);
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
  j["delay"] = s.options.delay_steps * dt;
  return j;
}

json transport_json(const TransportStats& t) {
  json j = object_of(t, transport_name_fields);
  if (t.link) j.update(object_of(*t.link, link_fields));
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
  j["groups"] = json::object();  // its place among the keys; written below in the run's order
  j["overall"] = object_of(m.overall, overall_fields);
  j["collisions"] = collisions_json(m);
  j["collision_events"] = m.collision_events;
  j["success"] = m.success;
  j["controller_stats"] = object_of(m.controller_stats, controller_fields);
  if (m.sensing) j["sensing"] = sensing_json(*m.sensing, m.dt);
  j["timing"] = timing_json(m.timing);
  if (m.transport) j["transport"] = transport_json(*m.transport);
  if (!m.plugins.empty()) Writer{j["provenance"]}("plugins", each(m.plugins, provenance_fields));
  ordered_json out(j);
  ordered_json& groups = out["groups"];
  for (const GroupResult& g : m.groups) groups[g.name] = ordered_json(object_of(g, group_fields));
  return out.dump(2) + "\n";
}

namespace {

// A fresh R with its fields read out of `j`.
template <class R, class Fields>
R result_of(const ordered_json& j, const Fields& fields) {
  R r;
  Reader rd{j};
  fields(rd, r);
  return r;
}

void collisions_of(const ordered_json& j, RunMetrics& m) {
  const ordered_json& col = j.at("collisions");
  for (RuleResult& r : m.collisions) {
    const ordered_json& c = col.at(r.name);
    Reader rd{c};
    rd("robot_steps", r.robot_steps, "events", r.events);
    r.threshold = std::nullopt;
    r.min_distance = kNever;
    if (c.contains("threshold")) rd("threshold", opt(r.threshold));
    if (c.contains("min_distance")) rd("min_distance", dist(r.min_distance));
  }
}

void timing_of(const ordered_json& tm, TimingResult& t) {
  t = result_of<TimingResult>(tm, timing_fields);
  if (tm.contains("control_budget")) {
    t.control_budget = tm["control_budget"].get<double>();
    t.over_budget_robot_steps = tm.at("over_budget_robot_steps").get<int64_t>();
  }
}

SensingResult sensing_of(const ordered_json& se, double dt) {
  SensingResult r = result_of<SensingResult>(se, sensing_fields);
  r.options.delay_steps = static_cast<int>(std::lround(se.at("delay").get<double>() / dt));
  return r;
}

TransportStats transport_of(const ordered_json& j) {
  TransportStats t = result_of<TransportStats>(j, transport_name_fields);
  if (j.size() > 1) t.link = result_of<LinkStats>(j, link_fields);
  return t;
}

void rest_of(const ordered_json& j, RunMetrics& m) {
  collisions_of(j, m);
  m.collision_events = j.at("collision_events").get<int64_t>();
  m.success = j.at("success").get<bool>();
  m.controller_stats = result_of<ControllerStats>(j.at("controller_stats"), controller_fields);
  timing_of(j.at("timing"), m.timing);
  if (j.contains("transport")) m.transport = transport_of(j.at("transport"));
  if (j.contains("provenance")) Reader{j.at("provenance")}("plugins", each(m.plugins, provenance_fields));
}

}  // namespace

RunMetrics metrics_from_json(const std::string& text, const std::string& origin) {
  try {
    const ordered_json j = ordered_json::parse(text);
    const int schema = j.value("schema", 0);
    if (schema > kResultsSchema)
      throw std::runtime_error("results schema " + std::to_string(schema) + " is newer than this build's (" +
                               std::to_string(kResultsSchema) + ")");
    RunMetrics m;
    m.schema = schema;
    Reader top{j};
    run_fields(top, m);
    for (const ordered_json& r : j.at("robots")) m.robots.push_back(result_of<RobotResult>(r, robot_fields));
    for (const auto& [name, g] : j.at("groups").items()) {
      m.groups.push_back(result_of<GroupResult>(g, group_fields));
      m.groups.back().name = name;
    }
    m.overall = result_of<OverallResult>(j.at("overall"), overall_fields);
    rest_of(j, m);
    if (j.contains("sensing")) m.sensing = sensing_of(j.at("sensing"), m.dt);
    return m;
  } catch (const std::exception& e) {
    throw std::runtime_error(origin + ": not a gibbsflock metrics.json: " + e.what());
  }
}

std::string scene_geometry_json(const SceneRuntime& scene) {
  const SceneSettings& s = scene.settings();
  json j;
  j["arena"] = {{"min", vec(s.info.arena_min)}, {"max", vec(s.info.arena_max)}};
  json shapes = json::array();
  for (const auto& sh : scene.world().shapes()) shapes.push_back(json::parse(sh->describe()));
  j["static"] = shapes;
  json sources = json::array();
  for (const auto& src : scene.sources())
    sources.push_back({{"type", src->type_name()}, {"name", src->instance_name()}, {"shapes", json::parse(src->describe())}});
  j["sources"] = sources;
  json openings = json::array();
  for (const auto& o : scene.world().openings())
    openings.push_back({{"tag", o.tag},
                        {"center", vec(o.center)},
                        {"normal", vec(o.normal)},
                        {"width_axis", vec(o.width_axis)},
                        {"width", o.width},
                        {"height", o.height}});
  j["openings"] = openings;
  json group_list = json::array();
  for (const auto& g : scene.groups())
    group_list.push_back({{"name", g.name}, {"count", g.count}, {"start", vec(g.start)}, {"goal", vec(g.goal)},
                      {"controller", g.controller_type}});
  j["groups"] = group_list;
  j["robot_radius"] = s.info.limits.radius;
  return j.dump(2) + "\n";
}

}  // namespace gibbsflock
