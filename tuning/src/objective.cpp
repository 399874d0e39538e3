#include "gibbsflock/tuning/objective.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <nlohmann/json.hpp>

#include "gibbsflock/bind.hpp"
#include "gibbsflock/config.hpp"
#include "gibbsflock/registry.hpp"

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
  // Groups in name order, whatever order they came in (the sum below is order-sensitive).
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

std::vector<std::string> metric_names() {
  std::vector<std::string> names;
  for (const auto& [n, doc] : metric_catalogue()) names.push_back(n);
  return names;
}

// The fields that scale a term's badness: good/bad (minimize, maximize) or target/tolerance
// (target). Each pair is given with its sense and refused with the other (check_term), so
// their defaults only fill the members and are not recorded (objective_json).
const ParamBindings<Term>& scale_bindings() {
  constexpr double inf = std::numeric_limits<double>::infinity();
  static const ParamBindings<Term> b{
      {ParamSpec::real("good", 0.0, "", -inf, inf, "minimize / maximize: badness 0 here"), &Term::good},
      {ParamSpec::real("bad", 1.0, "", -inf, inf, "minimize / maximize: badness 1 here"), &Term::bad},
      {ParamSpec::real("target", 0.0, "", -inf, inf, "target: the wanted value"), &Term::target},
      {ParamSpec::real("tolerance", 1.0, "", 0.0, inf, "target: badness 1 this far from it").open_lower(),
       &Term::tolerance},
  };
  return b;
}

// A term's fields (one record of `terms`).
const ParamBindings<Term>& term_bindings() {
  constexpr double inf = std::numeric_limits<double>::infinity();
  static const ParamBindings<Term> b{
      {ParamSpec::choice("metric", "", metric_names(), "the run metric").make_required(), &Term::metric},
      {ParamSpec::choice("sense", "minimize", {"minimize", "maximize", "target"}, "what is good"),
       [](Term& t, const std::string& sense) {
         t.sense = sense == "maximize" ? Sense::Maximize : sense == "target" ? Sense::Target : Sense::Minimize;
       }},
      Binding<Term>(scale_bindings().specs(),
                    [](const Params& p, Term& t, const BuildContext*) { scale_bindings().apply(p, t); }),
      {ParamSpec::real("weight", 1.0, "", 0.0, inf, "product: exponent; sum and ceres: weight"), &Term::weight},
  };
  return b;
}

// The cross-field rules of one term read from its validated record t.
void check_term(const Term& term, const Params& t) {
  auto given = [&](const char* k) { return !t.at(k).defaulted; };
  const std::string& sense = t.get_string("sense");
  if (term.sense == Sense::Target) {
    if (!given("target") || !given("tolerance"))
      throw ConfigError(t.loc, t.path, "sense: target needs `target:` and `tolerance:`");
    if (given("good") || given("bad"))
      throw ConfigError(t.loc, t.path, "sense: target takes `target:` and `tolerance:`, not good/bad");
    return;
  }
  if (!given("good") || !given("bad")) throw ConfigError(t.loc, t.path, "sense: " + sense + " needs `good:` and `bad:`");
  if (given("target") || given("tolerance"))
    throw ConfigError(t.loc, t.path, "`target:`/`tolerance:` belong to sense: target");
  const std::string values = " (good " + format_double(term.good) + ", bad " + format_double(term.bad) + ")";
  if (term.sense == Sense::Minimize && !(term.good < term.bad))
    throw ConfigError(t.at("bad").loc, t.path + ".bad", "sense: minimize needs good < bad" + values);
  if (term.sense == Sense::Maximize && !(term.good > term.bad))
    throw ConfigError(t.at("bad").loc, t.path + ".bad", "sense: maximize needs good > bad" + values);
}

void read_terms(Objective& o, const Value& terms) {
  if (terms.records.empty())
    throw ConfigError(terms.loc, "terms", "an objective needs `terms:`, a non-empty list of {metric, sense, ...}");
  for (const Params& t : terms.records) {
    Term term = term_bindings().read(t);
    term.loc = t.loc;
    check_term(term, t);
    o.terms.push_back(std::move(term));
  }
}

const ParamBindings<Objective>& safety_bindings() {
  constexpr double inf = std::numeric_limits<double>::infinity();
  const Objective d;
  static const ParamBindings<Objective> b{
      {ParamSpec::real("severity_weight", d.severity_weight, "", 0.0, inf, "ranks colliding candidates"),
       &Objective::severity_weight},
      {ParamSpec::real("margin", d.safety_margin, "m", 0.0, inf, "ceres: clearance beyond each rule"),
       &Objective::safety_margin},
      {ParamSpec::real("weight", d.safety_weight, "", 0.0, inf, "ceres: weight of the safety residuals"),
       &Objective::safety_weight},
  };
  return b;
}

const ParamBindings<Objective>& ceres_bindings() {
  const Objective d;
  static const ParamBindings<Objective> b{
      {ParamSpec::choice("loss", d.loss, {"huber", "cauchy", "none"}, "robust loss per seed"), &Objective::loss},
      {ParamSpec::positive("loss_scale", d.loss_scale, "", "scale of the robust loss"), &Objective::loss_scale},
  };
  return b;
}

// The objective file's format, validated by the host like a scene section (unknown keys,
// types, choices and bounds: file, line, YAML path and the expected form), and where each
// value goes.
const ParamBindings<Objective>& objective_bindings() {
  const Objective d;
  static const ParamBindings<Objective> b{
      {ParamSpec::choice("mode", "product", {"product", "sum"}, "product of [0,1] factors, or a weighted sum"),
       [](Objective& o, const std::string& mode) {
         o.mode = mode == "sum" ? Objective::Mode::Sum : Objective::Mode::Product;
       }},
      {ParamSpec::choice("aggregate", "mean", {"mean", "worst"}, "over the seeds"),
       [](Objective& o, const std::string& aggregate) {
         o.aggregate = aggregate == "worst" ? Objective::Aggregate::Worst : Objective::Aggregate::Mean;
       }},
      {ParamSpec::real("floor", d.floor, "", 0.0, 1.0, "product: the smallest value of a factor").open_upper(),
       &Objective::floor},
      {ParamSpec::records("terms", term_bindings().specs(),
                          "the scored metrics, {metric, sense, good, bad} or {metric, sense: target, target, tolerance}")
           .make_required(),
       &read_terms},
      {ParamSpec::section("safety", safety_bindings().specs(), "the safety rules' weight"),
       [](Objective& o, const Params& safety) { safety_bindings().apply(safety, o); }},
      {ParamSpec::section("ceres", ceres_bindings().specs(), "the least-squares backend"),
       [](Objective& o, const Params& ceres) { ceres_bindings().apply(ceres, o); }},
  };
  return b;
}

Objective parse_node(const ConfigNode& root, const std::string& origin) {
  static const Registry no_plugins;
  Objective o;
  o.values = validate_section(root, objective_bindings().specs(), no_plugins, "");
  o.file = origin;
  objective_bindings().apply(o.values, o);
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

namespace {

// Validated values as JSON, less the defaulted ones of `unrecorded` (in any section or record).
json values_json(const Params& p, const std::vector<ParamSpec>& unrecorded) {
  auto skipped = [&](const std::string& key, const Value& v) {
    auto named = [&](const ParamSpec& s) { return s.name == key; };
    return v.defaulted && std::any_of(unrecorded.begin(), unrecorded.end(), named);
  };
  json j = json::object();
  for (const auto& [key, v] : p.items) {
    if (skipped(key, v)) continue;
    switch (v.type) {
      case ParamType::Double: j[key] = v.d; break;
      case ParamType::String:
      case ParamType::Choice: j[key] = v.s; break;
      case ParamType::Section: j[key] = values_json(v.records.at(0), unrecorded); break;
      case ParamType::Records:
        j[key] = json::array();
        for (const Params& r : v.records) j[key].push_back(values_json(r, unrecorded));
        break;
      default: throw std::logic_error("objective_json: " + p.path + "." + key + " is a " + to_string(v.type));
    }
  }
  return j;
}

}  // namespace

json objective_json(const Objective& obj) { return values_json(obj.values, scale_bindings().specs()); }

}  // namespace gibbsflock::tuning
