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

std::vector<std::string> split_dots(const std::string& p) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : p) {
    if (c == '.') {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  parts.push_back(cur);
  return parts;
}

bool parse_number(const std::string& s, double& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end && *end == '\0' && std::isfinite(out);
}

std::string num(double x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return format_double(x);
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

SpaceFile parse_node(const ConfigNode& root, const std::string& origin) {
  SpaceFile f;
  f.file = origin;
  const ConfigNode* list = &root;
  if (root.is_map()) {
    check_keys(root, {"preset", "parameters"}, "");
    if (const ConfigNode* p = root.get("preset")) {
      if (!p->is_scalar()) throw ConfigError(p->loc, "preset", "expected a preset name");
      f.preset = p->scalar;
    }
    list = root.get("parameters");
    if (!list) throw ConfigError(root.loc, "", "a search space needs `parameters:` (a list of {path, lower, upper, scale})");
  }
  if (!list->is_seq())
    throw ConfigError(list->loc, "parameters", "expected a list of {path, lower, upper, scale} entries");
  if (list->items.empty()) throw ConfigError(list->loc, "parameters", "the search space has no parameter");
  std::set<std::string> seen;
  for (size_t i = 0; i < list->items.size(); ++i) {
    const ConfigNode& e = list->items[i];
    const std::string where = "parameters[" + std::to_string(i) + "]";
    if (!e.is_map()) throw ConfigError(e.loc, where, "expected {path: ..., lower: ..., upper: ..., scale: linear|log}");
    check_keys(e, {"path", "lower", "upper", "scale"}, where);
    SpaceEntry s;
    s.loc = e.loc;
    const ConfigNode* path = e.get("path");
    if (!path || !path->is_scalar() || path->scalar.empty())
      throw ConfigError(e.loc, where, "missing `path:` (e.g. groups.*.controller.energies.inter_robot.k_a)");
    s.path = path->scalar;
    s.loc = path->loc;
    if (!seen.insert(s.path).second) throw ConfigError(path->loc, where + ".path", "path '" + s.path + "' is listed twice");
    for (const char* key : {"lower", "upper"}) {
      const ConfigNode* b = e.get(key);
      if (!b) continue;
      double v = 0;
      if (!b->is_scalar() || !parse_number(b->scalar, v))
        throw ConfigError(b->loc, where + "." + key, std::string("expected a finite number for `") + key + "`");
      if (std::string(key) == "lower") {
        s.has_lower = true;
        s.lower = v;
        s.lower_loc = b->loc;
      } else {
        s.has_upper = true;
        s.upper = v;
        s.upper_loc = b->loc;
      }
    }
    if (const ConfigNode* sc = e.get("scale")) {
      if (!sc->is_scalar() || (sc->scalar != "linear" && sc->scalar != "log"))
        throw ConfigError(sc->loc, where + ".scale", "scale must be `linear` or `log`");
      s.log = sc->scalar == "log";
    }
    f.entries.push_back(s);
  }
  return f;
}

struct Match {
  const ParamSpec* spec = nullptr;
  double value = 0.0;
  const Value* target = nullptr;  // the scene's value itself: two entries must not reach the same one
};

// Walks the validated parameters and their declarations together, the way
// apply_override walks the YAML tree (maps by key; lists by index, name, type or *).
void walk(const Params& params, const std::vector<ParamSpec>& specs, const std::vector<std::string>& seg, size_t k,
          const std::string& done, const std::string& owner, const Registry& reg, std::vector<Match>& out,
          const SourceLoc& loc) {
  const std::string& name = seg[k];
  const bool last = k + 1 == seg.size();
  const std::string here = done.empty() ? name : done + "." + name;
  const ParamSpec* spec = nullptr;
  for (const auto& s : specs)
    if (s.name == name) spec = &s;
  if (!spec) {
    std::vector<std::string> names;
    for (const auto& s : specs) names.push_back(s.name);
    std::string msg = "no parameter '" + name + "' in " + owner;
    const std::string hint = nearest_name(name, names);
    if (!hint.empty()) msg += "; did you mean '" + hint + "'?";
    msg += " (declared:";
    for (const auto& n : names) msg += " " + n;
    msg += ")";
    throw ConfigError(loc, here, msg);
  }
  const Value* v = params.find(name);
  if (!v) throw ConfigError(loc, here, "'" + here + "' has no value in the scene");
  if (last) {
    if (spec->type != ParamType::Double && spec->type != ParamType::Int)
      throw ConfigError(loc, here, "'" + here + "' is a " + std::string(to_string(spec->type)) +
                                       ", only numbers (double or int) can be tuned");
    if (!spec->tunable) throw ConfigError(loc, here, "'" + here + "' is declared not tunable");
    out.push_back(Match{spec, spec->type == ParamType::Int ? static_cast<double>(v->i) : v->d, v});
    return;
  }
  const std::string& next = seg[k + 1];
  auto select = [&](size_t count, const std::function<std::vector<std::string>(size_t)>& labels) {
    std::vector<size_t> idx;
    if (next == "*") {
      for (size_t i = 0; i < count; ++i) idx.push_back(i);
    } else if (!next.empty() && std::all_of(next.begin(), next.end(), ::isdigit)) {
      size_t i = 0;
      const auto [end, ec] = std::from_chars(next.data(), next.data() + next.size(), i);
      if (ec != std::errc() || end != next.data() + next.size() || i >= count)
        throw ConfigError(loc, here, "index " + next + " is past the end of '" + here + "' (" + std::to_string(count) +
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
      if (idx.empty()) throw ConfigError(loc, here, "no element named '" + next + "' in '" + here + "' (have: " + have + ")");
    }
    if (idx.empty()) throw ConfigError(loc, here, "'" + here + "' is empty in the scene");
    return idx;
  };
  switch (spec->type) {
    case ParamType::Section:
      walk(v->records.at(0), spec->fields, seg, k + 1, here, "'" + here + "'", reg, out, loc);
      return;
    case ParamType::Records: {
      if (k + 2 >= seg.size()) throw ConfigError(loc, here, "the path ends at an element of '" + here + "', not a number");
      const auto idx = select(v->records.size(), [&](size_t i) {
        const Value* n = v->records[i].find("name");
        return std::vector<std::string>{n && !n->s.empty() ? n->s : std::to_string(i)};
      });
      for (size_t i : idx)
        walk(v->records[i], spec->fields, seg, k + 2, here + "." + next, "'" + here + "." + next + "'", reg, out, loc);
      return;
    }
    case ParamType::Plugin:
    case ParamType::PluginList: {
      std::vector<const PluginEntry*> entries;
      size_t step = 1;
      if (spec->type == ParamType::Plugin) {
        if (v->plugins.empty()) throw ConfigError(loc, here, "'" + here + "' is not set in the scene");
        entries.push_back(&v->plugins[0]);
      } else {
        if (k + 2 >= seg.size()) throw ConfigError(loc, here, "the path ends at an entry of '" + here + "', not a number");
        const auto idx = select(v->plugins.size(), [&](size_t i) {
          return std::vector<std::string>{v->plugins[i].name, v->plugins[i].type};
        });
        for (size_t i : idx) entries.push_back(&v->plugins[i]);
        step = 2;
      }
      for (const PluginEntry* e : entries) {
        const PluginInfo* info = reg.find(spec->plugin_kind, e->type);
        if (!info) throw ConfigError(loc, here, "no " + spec->plugin_kind + " plugin '" + e->type + "' is loaded");
        const std::string h = step == 1 ? here : here + "." + next;
        walk(e->params, info->parameters, seg, k + step, h, spec->plugin_kind + " '" + e->type + "'", reg, out, loc);
      }
      return;
    }
    default:
      throw ConfigError(loc, here, "'" + here + "' is a single value, it has no key '" + next + "'");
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

SearchSpace resolve_space(const SpaceFile& file, const LoadedScene& scene, const Registry& registry) {
  SearchSpace s;
  s.file = file.file;
  s.preset = file.preset;
  std::map<const Value*, const SpaceEntry*> claimed;
  for (const auto& e : file.entries) {
    const auto seg = split_dots(e.path);
    for (const auto& p : seg)
      if (p.empty()) throw ConfigError(e.loc, e.path, "empty path segment in '" + e.path + "'");
    std::vector<Match> matches;
    walk(scene.params, scene_schema(), seg, 0, "", "the scene", registry, matches, e.loc);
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
    Dimension d;
    d.path = e.path;
    d.loc = e.loc;
    d.log = e.log;
    d.integer = spec.type == ParamType::Int;
    d.unit = spec.unit;
    d.declared = spec.bounds_str();
    if (d.declared.empty()) d.declared = "(-inf, inf)";
    const std::string decl = "declared bounds " + d.declared + " of '" + spec.name + "'";
    auto below = [&](double x) { return spec.lower_open ? x <= spec.lower : x < spec.lower; };
    auto above = [&](double x) { return spec.upper_open ? x >= spec.upper : x > spec.upper; };
    // Defaults: the declared bounds; an open finite end is moved inside by 0.1 % of the declared range.
    const double span = spec.upper - spec.lower;
    if (e.has_lower) {
      if (below(e.lower) || above(e.lower))
        throw ConfigError(e.lower_loc, e.path + ".lower", "lower " + num(e.lower) + " is outside the " + decl);
      d.lower = e.lower;
    } else {
      if (!std::isfinite(spec.lower))
        throw ConfigError(e.loc, e.path, "no `lower:` given and the " + decl + " have no finite lower end; give `lower:`");
      if (spec.lower_open && !std::isfinite(span))
        throw ConfigError(e.loc, e.path, "no `lower:` given and the " + decl + " are open at the lower end; give `lower:`");
      d.lower = spec.lower_open ? spec.lower + 1e-3 * span : spec.lower;
    }
    if (e.has_upper) {
      if (below(e.upper) || above(e.upper))
        throw ConfigError(e.upper_loc, e.path + ".upper", "upper " + num(e.upper) + " is outside the " + decl);
      d.upper = e.upper;
    } else {
      if (!std::isfinite(spec.upper))
        throw ConfigError(e.loc, e.path, "no `upper:` given and the " + decl + " have no finite upper end; give `upper:`");
      if (spec.upper_open && !std::isfinite(span))
        throw ConfigError(e.loc, e.path, "no `upper:` given and the " + decl + " are open at the upper end; give `upper:`");
      d.upper = spec.upper_open ? spec.upper - 1e-3 * span : spec.upper;
    }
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
    s.dims.push_back(d);
  }
  return s;
}

}  // namespace gibbsflock::tuning
