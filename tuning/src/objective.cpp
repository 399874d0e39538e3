#include "gibbsflock/tuning/objective.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "gibbsflock/config.hpp"

namespace gibbsflock::tuning {

using nlohmann::json;

SceneFacts scene_facts(const LoadedScene& scene) {
  SceneFacts f;
  const Params& time = scene.params.get_section("time");
  f.duration = time.get_double("duration");
  f.steps = static_cast<int64_t>(std::ceil(f.duration / time.get_double("dt") - 1e-9));
  f.sensing_radius = scene.params.get_section("robot").get_double("sensing_radius");
  double len = 0;
  int groups = 0;
  for (const Params& g : scene.params.get_records("groups")) {
    len += (g.get_vec3("goal") - g.get_vec3("start")).norm();
    f.robots += static_cast<int>(g.get_int("count"));
    ++groups;
  }
  f.straight_length = groups > 0 && len > 0 ? len / groups : 1.0;
  return f;
}

const std::vector<std::pair<std::string, std::string>>& metric_catalogue() {
  static const std::vector<std::pair<std::string, std::string>> c = {
      {"r_dev", "mean deviation from the reference (m), the paper's r_dev"},
      {"u_avg", "mean commanded |u| (m/s^2), the paper's u_avg"},
      {"u_avg_applied", "mean applied |u| after saturation (m/s^2)"},
      {"L_avg", "mean path length (m), the paper's L_avg"},
      {"L_ratio", "L_avg / mean straight start-goal distance of the groups"},
      {"time_to_goal", "latest group's time to reach its goal (s); the duration when never reached"},
      {"time_to_goal_ratio", "time_to_goal / duration"},
      {"success", "1 when the scene's success rule holds (goal reached, no collision), else 0"},
      {"goal_distance", "largest final robot-goal distance over the groups (m)"},
      {"r_inter_min", "minimum inter-robot distance (m)"},
      {"r_static_min", "minimum clearance to static obstacles (m)"},
      {"r_dynamic_min", "minimum distance to dynamic obstacles (m)"},
      {"margin_inter", "r_inter_min minus the inter-robot rule 2 r_c (m; capped at r_s - rule)"},
      {"margin_static", "r_static_min minus the static rule r_c (m; capped)"},
      {"margin_dynamic", "r_dynamic_min minus the dynamic rule (m; capped; 2 r_c for other-group robots)"},
      {"margin_min", "smallest of the three margins (m)"},
      {"steady_nn_distance", "steady-state nearest-neighbour distance (m), mean over groups"},
      {"collision_events", "violation onsets, all rules"},
      {"events_inter_robot", "inter-robot violation onsets"},
      {"events_static", "static-obstacle violation onsets"},
      {"events_dynamic", "dynamic-obstacle violation onsets"},
      {"events_arena", "arena violation onsets"},
      {"violation_steps", "robot-steps in violation of any rule"},
      {"violation_fraction", "violation_steps / (robots x steps)"},
      {"violation_depth", "sum over the distance rules of (rule - minimum distance)+ / rule"},
      {"candidates_per_robot_step", "sampled candidate controls per robot and step (computational cost)"},
      {"iterations_per_robot_step", "mean-field iterations per robot and step (computational cost)"},
  };
  return c;
}

MetricValues extract_metrics(const RunMetrics& run, const SceneFacts& facts) {
  auto num = [](double v) { return std::isfinite(v) ? v : NAN; };
  MetricValues m;
  const OverallResult& o = run.overall;
  m["r_dev"] = o.r_dev;
  m["u_avg"] = o.u_avg;
  m["u_avg_applied"] = o.u_avg_applied;
  m["L_avg"] = o.L_avg;
  m["r_inter_min"] = num(o.r_inter_min);
  m["r_static_min"] = num(o.r_static_min);
  m["r_dynamic_min"] = num(o.r_dynamic_min);
  m["L_ratio"] = m["L_avg"] / facts.straight_length;
  const double duration = run.simulated_time;
  // Groups in name order, as metrics.json lists them (the sum below is order-sensitive).
  std::vector<const GroupResult*> groups;
  for (const GroupResult& g : run.groups) groups.push_back(&g);
  std::sort(groups.begin(), groups.end(), [](const GroupResult* a, const GroupResult* b) { return a->name < b->name; });
  double ttg = 0, goal = 0, nn = 0;
  int nn_count = 0;
  for (const GroupResult* g : groups) {
    ttg = std::max(ttg, g->time_to_goal.value_or(duration));
    goal = std::max(goal, g->final_max_robot_goal_distance);
    if (g->steady_nn_distance) {
      nn += *g->steady_nn_distance;
      ++nn_count;
    }
  }
  m["time_to_goal"] = ttg;
  m["time_to_goal_ratio"] = duration > 0 ? ttg / duration : NAN;
  m["goal_distance"] = goal;
  m["steady_nn_distance"] = nn_count ? nn / nn_count : NAN;
  m["success"] = run.success ? 1.0 : 0.0;
  double steps = 0, events = 0, depth = 0;
  double margin_min = INFINITY;
  for (const RuleResult& c : run.collisions) {
    const std::string rule = c.name;
    const double e = static_cast<double>(c.events);
    m["events_" + rule] = e;
    events += e;
    steps += static_cast<double>(c.robot_steps);
    if (rule == "arena") continue;
    const double thr = c.threshold.value_or(NAN);
    double d = c.min_distance;
    if (!std::isfinite(d) || d > facts.sensing_radius) d = facts.sensing_radius;  // nothing seen closer than r_s
    const double margin = d - thr;
    m[std::string("margin_") + (rule == "inter_robot" ? "inter" : rule)] = margin;
    margin_min = std::min(margin_min, margin);
    if (thr > 0) depth += std::max(0.0, thr - d) / thr;
  }
  m["margin_min"] = margin_min;
  m["collision_events"] = events;
  m["violation_steps"] = steps;
  const double robots = !run.robots.empty() ? static_cast<double>(run.robots.size()) : std::max(1, facts.robots);
  const double nsteps = std::max<double>(1.0, static_cast<double>(run.steps));
  m["violation_fraction"] = steps / (robots * nsteps);
  m["violation_depth"] = depth;
  m["candidates_per_robot_step"] = run.controller_stats.candidates_per_robot_step;
  m["iterations_per_robot_step"] = run.controller_stats.iterations_per_robot_step;
  return m;
}

double Term::badness(double m) const {
  if (!std::isfinite(m)) return 1.0;
  if (sense == Sense::Target) return std::abs(m - target) / tolerance;
  return (m - good) / (bad - good);
}

namespace {

bool parse_number(const ConfigNode& n, double& out) {
  if (!n.is_scalar() || n.scalar.empty()) return false;
  char* end = nullptr;
  out = std::strtod(n.scalar.c_str(), &end);
  return end && *end == '\0' && std::isfinite(out);
}

void check_keys(const ConfigNode& n, const std::vector<std::string>& allowed, const std::string& path) {
  for (size_t k = 0; k < n.entries.size(); ++k) {
    const std::string& key = n.entries[k].first;
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    std::string msg = "unknown key '" + key + "'";
    const std::string hint = nearest_name(key, allowed);
    if (!hint.empty()) msg += "; did you mean '" + hint + "'?";
    msg += " (allowed:";
    for (const auto& a : allowed) msg += " " + a;
    msg += ")";
    throw ConfigError(n.key_locs[k], path, msg);
  }
}

double number(const ConfigNode& parent, const std::string& key, const std::string& path, double def, bool* present = nullptr) {
  const ConfigNode* n = parent.get(key);
  if (present) *present = n != nullptr;
  if (!n) return def;
  double v = 0;
  if (!parse_number(*n, v)) throw ConfigError(n->loc, path + key, "expected a finite number");
  return v;
}

std::string word(const ConfigNode& parent, const std::string& key, const std::string& path, const std::string& def,
                 const std::vector<std::string>& choices) {
  const ConfigNode* n = parent.get(key);
  if (!n) return def;
  if (!n->is_scalar() || std::find(choices.begin(), choices.end(), n->scalar) == choices.end()) {
    std::string msg = "expected one of:";
    for (const auto& c : choices) msg += " " + c;
    throw ConfigError(n->loc, path + key, msg);
  }
  return n->scalar;
}

Objective parse_node(const ConfigNode& root, const std::string& origin) {
  Objective o;
  o.file = origin;
  if (!root.is_map()) throw ConfigError(root.loc, "", "an objective is a mapping {mode, aggregate, terms, safety, ceres}");
  check_keys(root, {"mode", "aggregate", "floor", "terms", "safety", "ceres"}, "");
  o.mode = word(root, "mode", "", "product", {"product", "sum"}) == "sum" ? Objective::Mode::Sum : Objective::Mode::Product;
  o.aggregate = word(root, "aggregate", "", "mean", {"mean", "worst"}) == "worst" ? Objective::Aggregate::Worst
                                                                                  : Objective::Aggregate::Mean;
  o.floor = number(root, "floor", "", 0.0);
  if (o.floor < 0 || o.floor >= 1) throw ConfigError(root.get("floor")->loc, "floor", "floor must be in [0, 1)");
  if (const ConfigNode* s = root.get("safety")) {
    if (!s->is_map()) throw ConfigError(s->loc, "safety", "expected {severity_weight, margin, weight}");
    check_keys(*s, {"severity_weight", "margin", "weight"}, "safety");
    o.severity_weight = number(*s, "severity_weight", "safety.", o.severity_weight);
    o.safety_margin = number(*s, "margin", "safety.", o.safety_margin);
    o.safety_weight = number(*s, "weight", "safety.", o.safety_weight);
    if (o.severity_weight < 0) throw ConfigError(s->get("severity_weight")->loc, "safety.severity_weight", "must be >= 0");
    if (o.safety_margin < 0) throw ConfigError(s->get("margin")->loc, "safety.margin", "must be >= 0");
    if (o.safety_weight < 0) throw ConfigError(s->get("weight")->loc, "safety.weight", "must be >= 0");
  }
  if (const ConfigNode* c = root.get("ceres")) {
    if (!c->is_map()) throw ConfigError(c->loc, "ceres", "expected {loss, loss_scale}");
    check_keys(*c, {"loss", "loss_scale"}, "ceres");
    o.loss = word(*c, "loss", "ceres.", o.loss, {"huber", "cauchy", "none"});
    o.loss_scale = number(*c, "loss_scale", "ceres.", o.loss_scale);
    if (!(o.loss_scale > 0)) throw ConfigError(c->get("loss_scale")->loc, "ceres.loss_scale", "must be > 0");
  }
  const ConfigNode* terms = root.get("terms");
  if (!terms || !terms->is_seq() || terms->items.empty())
    throw ConfigError(terms ? terms->loc : root.loc, "terms", "an objective needs `terms:`, a non-empty list of {metric, sense, ...}");
  std::vector<std::string> names;
  for (const auto& [n, doc] : metric_catalogue()) names.push_back(n);
  for (size_t i = 0; i < terms->items.size(); ++i) {
    const ConfigNode& t = terms->items[i];
    const std::string where = "terms[" + std::to_string(i) + "]";
    if (!t.is_map()) throw ConfigError(t.loc, where, "expected {metric, sense, good, bad} or {metric, sense: target, target, tolerance}");
    check_keys(t, {"metric", "sense", "good", "bad", "target", "tolerance", "weight"}, where);
    Term term;
    term.loc = t.loc;
    const ConfigNode* m = t.get("metric");
    if (!m || !m->is_scalar()) throw ConfigError(t.loc, where, "missing `metric:`");
    if (std::find(names.begin(), names.end(), m->scalar) == names.end()) {
      std::string msg = "unknown metric '" + m->scalar + "'";
      const std::string hint = nearest_name(m->scalar, names);
      if (!hint.empty()) msg += "; did you mean '" + hint + "'?";
      msg += " (metrics:";
      for (const auto& n : names) msg += " " + n;
      msg += ")";
      throw ConfigError(m->loc, where + ".metric", msg);
    }
    term.metric = m->scalar;
    const std::string sense = word(t, "sense", where + ".", "minimize", {"minimize", "maximize", "target"});
    term.sense = sense == "maximize" ? Sense::Maximize : sense == "target" ? Sense::Target : Sense::Minimize;
    term.weight = number(t, "weight", where + ".", 1.0);
    if (term.weight < 0) throw ConfigError(t.get("weight")->loc, where + ".weight", "weight must be >= 0");
    const std::string p = where + ".";
    if (term.sense == Sense::Target) {
      bool has_t = false, has_tol = false;
      term.target = number(t, "target", p, 0.0, &has_t);
      term.tolerance = number(t, "tolerance", p, 1.0, &has_tol);
      if (!has_t || !has_tol) throw ConfigError(t.loc, where, "sense: target needs `target:` and `tolerance:`");
      if (!(term.tolerance > 0)) throw ConfigError(t.get("tolerance")->loc, p + "tolerance", "tolerance must be > 0");
      if (t.get("good") || t.get("bad"))
        throw ConfigError(t.loc, where, "sense: target takes `target:` and `tolerance:`, not good/bad");
    } else {
      bool has_g = false, has_b = false;
      term.good = number(t, "good", p, 0.0, &has_g);
      term.bad = number(t, "bad", p, 1.0, &has_b);
      if (!has_g || !has_b) throw ConfigError(t.loc, where, "sense: " + sense + " needs `good:` and `bad:`");
      if (t.get("target") || t.get("tolerance"))
        throw ConfigError(t.loc, where, "`target:`/`tolerance:` belong to sense: target");
      if (term.sense == Sense::Minimize && !(term.good < term.bad))
        throw ConfigError(t.get("bad")->loc, p + "bad", "sense: minimize needs good < bad (good " + format_double(term.good) +
                                                            ", bad " + format_double(term.bad) + ")");
      if (term.sense == Sense::Maximize && !(term.good > term.bad))
        throw ConfigError(t.get("bad")->loc, p + "bad", "sense: maximize needs good > bad (good " + format_double(term.good) +
                                                            ", bad " + format_double(term.bad) + ")");
    }
    o.terms.push_back(term);
  }
  return o;
}

}  // namespace

Objective parse_objective_file(const std::string& file) { return parse_node(load_yaml_file(file), file); }
Objective parse_objective_text(const std::string& text, const std::string& origin) {
  return parse_node(parse_yaml_string(text, origin), origin);
}

namespace {
double metric(const MetricValues& m, const std::string& k) {
  const auto it = m.find(k);
  return it == m.end() ? NAN : it->second;
}
}  // namespace

Score score(const Objective& obj, const std::vector<MetricValues>& seeds) {
  Score s;
  if (seeds.empty()) {
    s.objective = INFINITY;
    return s;
  }
  for (const auto& m : seeds) {
    double v = obj.mode == Objective::Mode::Product ? 1.0 : 0.0;
    for (const auto& t : obj.terms) {
      const double b = t.badness(metric(m, t.metric));
      if (obj.mode == Objective::Mode::Product) {
        const double f = obj.floor + (1.0 - obj.floor) * (1.0 - std::clamp(b, 0.0, 1.0));
        v *= std::pow(f, t.weight);
      } else {
        v += t.weight * b;
      }
    }
    s.per_seed.push_back(v);
    const double steps = metric(m, "violation_steps");
    if (steps > 0) s.collided = true;
    s.severity += (std::isfinite(metric(m, "violation_fraction")) ? metric(m, "violation_fraction") : 0.0) +
                  (std::isfinite(metric(m, "violation_depth")) ? metric(m, "violation_depth") : 0.0);
  }
  s.severity /= static_cast<double>(seeds.size());
  double agg = 0;
  if (obj.aggregate == Objective::Aggregate::Mean) {
    for (double v : s.per_seed) agg += v;
    agg /= static_cast<double>(s.per_seed.size());
  } else if (obj.mode == Objective::Mode::Product) {
    agg = *std::min_element(s.per_seed.begin(), s.per_seed.end());  // worst seed: lowest F
  } else {
    agg = *std::max_element(s.per_seed.begin(), s.per_seed.end());  // worst seed: highest cost
  }
  s.score = agg;
  // The ranked value: in [0,1] (product: 1 - F; sum: S / (1 + |S|) in (-1, 1)) without collision.
  double within = 0;   // the same ranking mapped into [0, 1]
  if (obj.mode == Objective::Mode::Product) {
    s.objective = 1.0 - agg;
    within = s.objective;
  } else {
    s.objective = agg / (1.0 + std::abs(agg));
    within = 0.5 * (1.0 + s.objective);
  }
  if (!std::isfinite(s.objective)) {
    s.objective = 1.0;
    within = 1.0;
  }
  // Any violation: above every collision-free candidate (which are all <= 1), ranked by severity.
  if (s.collided) s.objective = 2.0 + obj.severity_weight * s.severity + within;
  return s;
}

size_t residual_count(const Objective& obj) { return obj.terms.size() + 4; }

std::vector<double> residuals(const Objective& obj, const MetricValues& m) {
  std::vector<double> r;
  for (const auto& t : obj.terms) {
    double b = t.badness(metric(m, t.metric));
    // One-sided for minimize/maximize: no residual once the metric is at least as good as `good`.
    if (t.sense == Sense::Target) {
      const double x = metric(m, t.metric);
      b = std::isfinite(x) ? (x - t.target) / t.tolerance : 1.0;
    } else {
      b = std::max(0.0, b);
    }
    r.push_back(std::sqrt(t.weight) * b);
  }
  // Safety: hinge on each distance rule's clearance (asking for `margin` beyond the rule), and the violation fraction.
  const double w = std::sqrt(obj.safety_weight);
  for (const char* k : {"margin_inter", "margin_static", "margin_dynamic"}) {
    const double x = metric(m, k);
    r.push_back(std::isfinite(x) ? w * std::max(0.0, obj.safety_margin - x) / std::max(obj.safety_margin, 1e-3) : w);
  }
  const double vf = metric(m, "violation_fraction");
  r.push_back(std::isfinite(vf) ? w * 10.0 * vf : w);
  return r;
}

std::string objective_json(const Objective& obj) {
  json j;
  j["mode"] = obj.mode == Objective::Mode::Product ? "product" : "sum";
  j["aggregate"] = obj.aggregate == Objective::Aggregate::Mean ? "mean" : "worst";
  j["floor"] = obj.floor;
  j["safety"] = {{"severity_weight", obj.severity_weight}, {"margin", obj.safety_margin}, {"weight", obj.safety_weight}};
  j["ceres"] = {{"loss", obj.loss}, {"loss_scale", obj.loss_scale}};
  json terms = json::array();
  for (const auto& t : obj.terms) {
    json e;
    e["metric"] = t.metric;
    e["sense"] = t.sense == Sense::Minimize ? "minimize" : t.sense == Sense::Maximize ? "maximize" : "target";
    if (t.sense == Sense::Target) {
      e["target"] = t.target;
      e["tolerance"] = t.tolerance;
    } else {
      e["good"] = t.good;
      e["bad"] = t.bad;
    }
    e["weight"] = t.weight;
    terms.push_back(e);
  }
  j["terms"] = terms;
  return j.dump();
}

}  // namespace gibbsflock::tuning
