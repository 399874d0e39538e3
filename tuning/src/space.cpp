#include "gibbsflock/tuning/space.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <map>
#include <set>

namespace gibbsflock::tuning {

namespace {

std::string num(double x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return format_double(x);
}

// The space file's format, validated by the host like a scene section (unknown keys,
// types, choices: file, line, YAML path and the expected form).
const std::vector<ParamSpec>& space_file_schema() {
  constexpr double inf = std::numeric_limits<double>::infinity();
  static const std::vector<ParamSpec> s = {
      ParamSpec::string("preset", "", "the controller preset the space is written for"),
      ParamSpec::records("parameters",
                         {ParamSpec::string("path", "", "a --set path to a declared number, e.g. "
                                                        "groups.*.controller.energies.inter_robot.k_a")
                              .make_required(),
                          ParamSpec::real("lower", 0.0, "", -inf, inf, "lower bound (default: the declared one)"),
                          ParamSpec::real("upper", 0.0, "", -inf, inf, "upper bound (default: the declared one)"),
                          ParamSpec::choice("scale", "linear", {"linear", "log"}, "how the optimiser sees the range")},
                         "the tuned parameters, {path, lower, upper, scale}")
          .make_required(),
  };
  return s;
}

SpaceFile parse_node(const ConfigNode& root, const std::string& origin) {
  ConfigNode doc = root;
  if (root.is_seq()) {  // a bare list of entries
    doc = ConfigNode{};
    doc.kind = ConfigNode::Kind::Map;
    doc.loc = root.loc;
    doc.set("parameters", root, root.loc);
  }
  static const Registry no_plugins;
  const Params p = validate_section(doc, space_file_schema(), no_plugins, "");
  SpaceFile f;
  f.file = origin;
  f.preset = p.get_string("preset");
  const Value& list = p.at("parameters");
  if (list.records.empty()) throw ConfigError(list.loc, "parameters", "the search space has no parameter");
  std::set<std::string> seen;
  for (size_t i = 0; i < list.records.size(); ++i) {
    const Params& e = list.records[i];
    SpaceEntry s;
    const Value& path = e.at("path");
    s.path = path.s;
    s.loc = path.loc;
    if (s.path.empty())
      throw ConfigError(path.loc, e.path + ".path", "empty `path:` (e.g. groups.*.controller.energies.inter_robot.k_a)");
    if (!seen.insert(s.path).second) throw ConfigError(path.loc, e.path + ".path", "path '" + s.path + "' is listed twice");
    if (const Value& b = e.at("lower"); !b.defaulted) {
      s.has_lower = true;
      s.lower = b.d;
      s.lower_loc = b.loc;
    }
    if (const Value& b = e.at("upper"); !b.defaulted) {
      s.has_upper = true;
      s.upper = b.d;
      s.upper_loc = b.loc;
    }
    s.log = e.get_string("scale") == "log";
    f.entries.push_back(s);
  }
  return f;
}

struct Match {
  const ParamSpec* spec = nullptr;
  double value = 0.0;
  const Value* target = nullptr;  // the scene's value itself: two entries must not reach the same one
};

// One path being walked: its segments, the registry, where the matches go and the entry's line.
struct Walk {
  const std::vector<std::string>& seg;
  const Registry& reg;
  std::vector<Match>& out;
  const SourceLoc& loc;
};

const ParamSpec& find_spec(const Walk& w, const std::vector<ParamSpec>& specs, const std::string& name,
                           const std::string& here, const std::string& owner) {
  for (const auto& s : specs)
    if (s.name == name) return s;
  std::vector<std::string> names;
  for (const auto& s : specs) names.push_back(s.name);
  std::string msg = "no parameter '" + name + "' in " + owner;
  const std::string hint = nearest_name(name, names);
  if (!hint.empty()) msg += "; did you mean '" + hint + "'?";
  msg += " (declared:";
  for (const auto& n : names) msg += " " + n;
  msg += ")";
  throw ConfigError(w.loc, here, msg);
}

// The elements of a list that segment `next` selects: `*`, an index, or a label (name or type).
std::vector<size_t> select(const Walk& w, const std::string& next, const std::string& here, size_t count,
                           const std::function<std::vector<std::string>(size_t)>& labels) {
  std::vector<size_t> idx;
  if (next == "*") {
    for (size_t i = 0; i < count; ++i) idx.push_back(i);
  } else if (!next.empty() && std::all_of(next.begin(), next.end(), ::isdigit)) {
    size_t i = 0;
    const auto [end, ec] = std::from_chars(next.data(), next.data() + next.size(), i);
    if (ec != std::errc() || end != next.data() + next.size() || i >= count)
      throw ConfigError(w.loc, here, "index " + next + " is past the end of '" + here + "' (" + std::to_string(count) +
                                         " elements)");
    idx.push_back(i);
  } else {
    std::string have;
    for (size_t i = 0; i < count; ++i) {
      const auto l = labels(i);
      if (std::find(l.begin(), l.end(), next) != l.end()) idx.push_back(i);
      if (!have.empty()) have += ", ";
      have += l.front();
    }
    if (idx.empty()) throw ConfigError(w.loc, here, "no element named '" + next + "' in '" + here + "' (have: " + have + ")");
  }
  if (idx.empty()) throw ConfigError(w.loc, here, "'" + here + "' is empty in the scene");
  return idx;
}

void walk(const Walk& w, const Params& params, const std::vector<ParamSpec>& specs, size_t k, const std::string& done,
          const std::string& owner);

// A Plugin or PluginList value: on into the declarations of each selected entry's plugin.
void walk_plugins(const Walk& w, const ParamSpec& spec, const Value& v, size_t k, const std::string& here) {
  std::vector<const PluginEntry*> entries;
  size_t step = 1;
  const std::string next = w.seg[k + 1];
  if (spec.type == ParamType::Plugin) {
    if (v.plugins.empty()) throw ConfigError(w.loc, here, "'" + here + "' is not set in the scene");
    entries.push_back(&v.plugins[0]);
  } else {
    if (k + 2 >= w.seg.size()) throw ConfigError(w.loc, here, "the path ends at an entry of '" + here + "', not a number");
    const auto idx = select(w, next, here, v.plugins.size(), [&](size_t i) {
      return std::vector<std::string>{v.plugins[i].name, v.plugins[i].type};
    });
    for (size_t i : idx) entries.push_back(&v.plugins[i]);
    step = 2;
  }
  for (const PluginEntry* e : entries) {
    const PluginInfo* info = w.reg.find(spec.plugin_kind, e->type);
    if (!info) throw ConfigError(w.loc, here, "no " + spec.plugin_kind + " plugin '" + e->type + "' is loaded");
    const std::string h = step == 1 ? here : here + "." + next;
    walk(w, e->params, info->parameters, k + step, h, spec.plugin_kind + " '" + e->type + "'");
  }
}

// Walks the validated parameters and their declarations together, the way
// apply_override walks the YAML tree (maps by key; lists by index, name, type or *).
void walk(const Walk& w, const Params& params, const std::vector<ParamSpec>& specs, size_t k, const std::string& done,
          const std::string& owner) {
  const std::string& name = w.seg[k];
  const bool last = k + 1 == w.seg.size();
  const std::string here = done.empty() ? name : done + "." + name;
  const ParamSpec* spec = &find_spec(w, specs, name, here, owner);
  const Value* v = params.find(name);
  if (!v) throw ConfigError(w.loc, here, "'" + here + "' has no value in the scene");
  if (last) {
    if (spec->type != ParamType::Double && spec->type != ParamType::Int)
      throw ConfigError(w.loc, here, "'" + here + "' is a " + std::string(to_string(spec->type)) +
                                         ", only numbers (double or int) can be tuned");
    if (!spec->tunable) throw ConfigError(w.loc, here, "'" + here + "' is declared not tunable");
    w.out.push_back(Match{spec, spec->type == ParamType::Int ? static_cast<double>(v->i) : v->d, v});
    return;
  }
  const std::string& next = w.seg[k + 1];
  switch (spec->type) {
    case ParamType::Section:
      walk(w, v->records.at(0), spec->fields, k + 1, here, "'" + here + "'");
      return;
    case ParamType::Records: {
      if (k + 2 >= w.seg.size()) throw ConfigError(w.loc, here, "the path ends at an element of '" + here + "', not a number");
      const auto idx = select(w, next, here, v->records.size(), [&](size_t i) {
        const Value* n = v->records[i].find("name");
        return std::vector<std::string>{n && !n->s.empty() ? n->s : std::to_string(i)};
      });
      for (size_t i : idx) walk(w, v->records[i], spec->fields, k + 2, here + "." + next, "'" + here + "." + next + "'");
      return;
    }
    case ParamType::Plugin:
    case ParamType::PluginList:
      walk_plugins(w, *spec, *v, k, here);
      return;
    default:
      throw ConfigError(w.loc, here, "'" + here + "' is a single value, it has no key '" + next + "'");
  }
}

}  // namespace

double Dimension::to_unit(double x) const {
  if (log) return (std::log(x) - std::log(lower)) / (std::log(upper) - std::log(lower));
  return (x - lower) / (upper - lower);
}

double Dimension::from_unit(double u) const {
  u = std::clamp(u, 0.0, 1.0);
  if (u == start_u) return start;  // the scene's own number, free of exp/log round-off
  double x = log ? std::exp(std::log(lower) + u * (std::log(upper) - std::log(lower))) : lower + u * (upper - lower);
  x = std::clamp(x, lower, upper);  // exp/log round-off
  if (integer) x = std::clamp(std::round(x), std::ceil(lower), std::floor(upper));
  return x;
}

std::string Dimension::format(double x) const {
  if (integer) return std::to_string(static_cast<long long>(std::llround(x)));
  return format_double(x);
}

std::vector<double> SearchSpace::start_unit() const {
  std::vector<double> u;
  for (const auto& d : dims) u.push_back(d.start_u);
  return u;
}

std::vector<double> SearchSpace::to_physical(const std::vector<double>& u) const {
  std::vector<double> x;
  for (size_t i = 0; i < dims.size(); ++i) x.push_back(dims[i].from_unit(u.at(i)));
  return x;
}

std::vector<Override> SearchSpace::overrides(const std::vector<double>& u) const {
  std::vector<Override> o;
  const auto x = to_physical(u);
  for (size_t i = 0; i < dims.size(); ++i) o.push_back(Override{dims[i].path, dims[i].format(x[i])});
  return o;
}

bool SearchSpace::start_is_scene() const {
  const auto u = start_unit();
  for (size_t i = 0; i < dims.size(); ++i) {
    const auto& d = dims[i];
    if (d.start_clamped || !d.start_uniform) return false;
    if (d.from_unit(u[i]) != d.start) return false;  // the unit round trip must give the scene's number back
  }
  return true;
}

SpaceFile parse_space_file(const std::string& file) { return parse_node(load_yaml_file(file), file); }

SpaceFile parse_space_text(const std::string& text, const std::string& origin) {
  return parse_node(parse_yaml_string(text, origin), origin);
}

namespace {

// One end of a dimension's range: the entry's own (inside the declared bounds), or else the
// declared end, moved inside by 0.1 % of the declared range when it is open.
double range_end(const SpaceEntry& e, const ParamSpec& spec, const std::string& decl, bool upper) {
  const std::string end = upper ? "upper" : "lower";
  const double declared = upper ? spec.upper : spec.lower;
  const bool open = upper ? spec.upper_open : spec.lower_open;
  if (upper ? e.has_upper : e.has_lower) {
    const double x = upper ? e.upper : e.lower;
    const bool below = spec.lower_open ? x <= spec.lower : x < spec.lower;
    const bool above = spec.upper_open ? x >= spec.upper : x > spec.upper;
    if (below || above)
      throw ConfigError(upper ? e.upper_loc : e.lower_loc, e.path + "." + end,
                        end + " " + num(x) + " is outside the " + decl);
    return x;
  }
  const double span = spec.upper - spec.lower;
  const std::string none = "no `" + end + ":` given and the " + decl;
  if (!std::isfinite(declared))
    throw ConfigError(e.loc, e.path, none + " have no finite " + end + " end; give `" + end + ":`");
  if (open && !std::isfinite(span))
    throw ConfigError(e.loc, e.path, none + " are open at the " + end + " end; give `" + end + ":`");
  if (!open) return declared;
  return upper ? declared - 1e-3 * span : declared + 1e-3 * span;
}

// The dimension of entry `e` over the parameters it matched (one declaration, checked by the caller).
Dimension make_dimension(const SpaceEntry& e, const std::vector<Match>& matches) {
  const ParamSpec& spec = *matches.front().spec;
  Dimension d;
  d.path = e.path;
  d.loc = e.loc;
  d.log = e.log;
  d.integer = spec.type == ParamType::Int;
  d.unit = spec.unit;
  d.declared = spec.bounds_str();
  if (d.declared.empty()) d.declared = "(-inf, inf)";
  const std::string decl = "declared bounds " + d.declared + " of '" + spec.name + "'";
  d.lower = range_end(e, spec, decl, false);
  d.upper = range_end(e, spec, decl, true);
  if (!(d.lower < d.upper))
    throw ConfigError(e.has_upper ? e.upper_loc : e.loc, e.path,
                      "upper " + num(d.upper) + " must exceed lower " + num(d.lower));
  if (d.integer && std::ceil(d.lower) > std::floor(d.upper))
    throw ConfigError(e.loc, e.path, "no integer lies between the bounds");
  if (d.log && !(d.lower > 0))
    throw ConfigError(e.has_lower ? e.lower_loc : e.loc, e.path,
                      "scale: log needs lower > 0 (lower is " + num(d.lower) + ")");
  d.start = matches.front().value;
  for (const auto& m : matches) d.start_uniform = d.start_uniform && m.value == d.start;
  if (d.start < d.lower || d.start > d.upper) {
    d.start_clamped = true;
    d.start = std::clamp(d.start, d.lower, d.upper);
  }
  if (d.integer) d.start = std::round(d.start);
  d.start_u = std::clamp(d.to_unit(d.start), 0.0, 1.0);
  return d;
}

}  // namespace

SearchSpace resolve_space(const SpaceFile& file, const LoadedScene& scene, const Registry& registry) {
  SearchSpace s;
  s.file = file.file;
  s.preset = file.preset;
  std::map<const Value*, const SpaceEntry*> claimed;
  for (const auto& e : file.entries) {
    const auto seg = split_path(e.path);
    for (const auto& p : seg)
      if (p.empty()) throw ConfigError(e.loc, e.path, "empty path segment in '" + e.path + "'");
    std::vector<Match> matches;
    walk(Walk{seg, registry, matches, e.loc}, scene.params, scene_schema(), 0, "", "the scene");
    for (const auto& m : matches) {
      const auto [it, fresh] = claimed.emplace(m.target, &e);
      if (!fresh)
        throw ConfigError(e.loc, e.path, "reaches a parameter that '" + it->second->path + "' (line " +
                                             std::to_string(it->second->loc.line) +
                                             ") already tunes; each value may be tuned by one entry only");
    }
    const ParamSpec& spec = *matches.front().spec;
    for (const auto& m : matches)
      if (m.spec->lower != spec.lower || m.spec->upper != spec.upper || m.spec->type != spec.type)
        throw ConfigError(e.loc, e.path, "the path matches parameters with different declarations");
    s.dims.push_back(make_dimension(e, matches));
  }
  return s;
}

}  // namespace gibbsflock::tuning
