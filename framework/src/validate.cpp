// Validation of configuration trees against declared parameters. Nothing the
// user wrote wrongly is defaulted: unknown keys, wrong types, out-of-bounds and
// non-finite numbers are errors that name the file, line and YAML path.
#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <cstdlib>

#include "gibbsflock/config.hpp"
#include "gibbsflock/registry.hpp"

namespace gibbsflock {

namespace {

std::string join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

std::string describe_node(const ConfigNode& n) {
  switch (n.kind) {
    case ConfigNode::Kind::Null: return "nothing";
    case ConfigNode::Kind::Scalar: return "'" + n.scalar + "'";
    case ConfigNode::Kind::Sequence: return "a list";
    case ConfigNode::Kind::Map: return "a mapping";
  }
  return "?";
}

[[noreturn]] void type_error(const ConfigNode& n, const std::string& path, const std::string& expected) {
  throw ConfigError(n.loc, path, "expected " + expected + ", found " + describe_node(n));
}

double parse_number(const ConfigNode& n, const std::string& path, const std::string& expected) {
  if (!n.is_scalar() || n.quoted) type_error(n, path, expected);
  const std::string& s = n.scalar;
  static const char* nonfinite[] = {".nan", ".NaN", ".NAN", ".inf", ".Inf", ".INF", "-.inf", "-.Inf", "-.INF", "+.inf",
                                    "nan",  "NaN",  "inf",  "-inf", "+inf", "infinity", "-infinity"};
  for (const char* w : nonfinite)
    if (s == w) throw ConfigError(n.loc, path, "expected a finite number, found '" + s + "'");
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE) type_error(n, path, expected);
  if (!std::isfinite(x)) throw ConfigError(n.loc, path, "expected a finite number, found '" + s + "'");
  return x;
}

void check_bounds(double x, const ParamSpec& spec, const ConfigNode& n, const std::string& path) {
  const bool below = spec.lower_open ? !(x > spec.lower) : !(x >= spec.lower);
  const bool above = spec.upper_open ? !(x < spec.upper) : !(x <= spec.upper);
  if (below || above)
    throw ConfigError(n.loc, path, "value " + n.scalar + " is out of bounds " + spec.bounds_str() +
                                       (spec.unit.empty() ? "" : " " + spec.unit));
}

std::string element_path(const std::string& path, const ConfigNode& item, size_t k) {
  if (item.is_map()) {
    if (const ConfigNode* nm = item.get("name"); nm && nm->is_scalar() && !nm->scalar.empty()) return path + "." + nm->scalar;
  }
  return path + "[" + std::to_string(k) + "]";
}

bool parse_bool(const ConfigNode& n, const std::string& path) {
  if (!n.is_scalar() || n.quoted || (n.scalar != "true" && n.scalar != "false" && n.scalar != "True" &&
                                     n.scalar != "False"))
    type_error(n, path, "true or false");
  return n.scalar == "true" || n.scalar == "True";
}

int64_t parse_int(const ConfigNode& n, const ParamSpec& spec, const std::string& path) {
  if (!n.is_scalar() || n.quoted) type_error(n, path, "an integer");
  int64_t x = 0;
  const auto* b = n.scalar.data();
  const auto r = std::from_chars(b, b + n.scalar.size(), x);
  if (r.ec != std::errc() || r.ptr != b + n.scalar.size()) type_error(n, path, "an integer");
  check_bounds(static_cast<double>(x), spec, n, path);
  return x;
}

const std::string& parse_choice(const ConfigNode& n, const ParamSpec& spec, const std::string& path) {
  if (!n.is_scalar()) type_error(n, path, spec.bounds_str());
  bool ok = false;
  for (const auto& c : spec.choices) ok = ok || c == n.scalar;
  if (!ok) {
    const std::string hint = nearest_name(n.scalar, spec.choices);
    throw ConfigError(n.loc, path, "expected " + spec.bounds_str() + ", found '" + n.scalar + "'" +
                                       (hint.empty() ? "" : "; did you mean '" + hint + "'?"));
  }
  return n.scalar;
}

std::vector<double> parse_vector(const ConfigNode& n, const ParamSpec& spec, const std::string& path) {
  const std::string what = spec.size > 0 ? "a list of " + std::to_string(spec.size) + " numbers" : "a list of numbers";
  if (!n.is_seq()) type_error(n, path, what);
  if (spec.size > 0 && static_cast<int>(n.items.size()) != spec.size)
    throw ConfigError(n.loc, path, "expected " + what + ", found " + std::to_string(n.items.size()));
  std::vector<double> out;
  for (size_t k = 0; k < n.items.size(); ++k) {
    const std::string ep = path + "[" + std::to_string(k) + "]";
    const double x = parse_number(n.items[k], ep, "a number");
    check_bounds(x, spec, n.items[k], ep);
    out.push_back(x);
  }
  return out;
}

std::vector<std::string> parse_strings(const ConfigNode& n, const std::string& path) {
  if (!n.is_seq()) type_error(n, path, "a list of strings, e.g. [a, b]");
  std::vector<std::string> out;
  for (size_t k = 0; k < n.items.size(); ++k) {
    if (!n.items[k].is_scalar()) type_error(n.items[k], path + "[" + std::to_string(k) + "]", "a string");
    out.push_back(n.items[k].scalar);
  }
  return out;
}

std::vector<std::vector<double>> parse_points(const ConfigNode& n, const ParamSpec& spec, const std::string& path) {
  if (!n.is_seq()) type_error(n, path, "a list of points");
  std::vector<std::vector<double>> out;
  for (size_t k = 0; k < n.items.size(); ++k) {
    const ConfigNode& pt = n.items[k];
    const std::string pp = path + "[" + std::to_string(k) + "]";
    if (!pt.is_seq() || (spec.size > 0 && static_cast<int>(pt.items.size()) != spec.size))
      type_error(pt, pp, "a point of " + std::to_string(spec.size) + " numbers");
    std::vector<double> row;
    for (size_t j = 0; j < pt.items.size(); ++j) {
      const std::string ep = pp + "[" + std::to_string(j) + "]";
      row.push_back(parse_number(pt.items[j], ep, "a number"));
    }
    out.push_back(std::move(row));
  }
  return out;
}

// A list of entries that must be mappings, each validated by `validate` at its
// element path; `label` names an element (path + label(item, k)).
template <class Out, class Label, class Validate>
std::vector<Out> validate_list(const ConfigNode& n, const std::string& path, const std::string& what,
                               const std::string& element, Label label, Validate validate) {
  std::vector<Out> out;
  if (n.kind == ConfigNode::Kind::Null) return out;
  if (!n.is_seq()) type_error(n, path, what);
  for (size_t k = 0; k < n.items.size(); ++k) {
    const ConfigNode& item = n.items[k];
    const std::string ep = label(item, k);
    if (!item.is_map()) type_error(item, ep, element);
    out.push_back(validate(item, ep));
  }
  return out;
}

// A plugin list's element: by its name, else its type, else its index.
std::string plugin_label(const std::string& path, const ConfigNode& item, size_t k) {
  if (item.is_map()) {
    const ConfigNode* nm = item.get("name");
    const ConfigNode* ty = item.get("type");
    if (nm && nm->is_scalar()) return path + "." + nm->scalar;
    if (ty && ty->is_scalar()) return path + "." + ty->scalar;
  }
  return path + "[" + std::to_string(k) + "]";
}

std::vector<PluginEntry> validate_plugin_list(const ConfigNode& n, const ParamSpec& spec, const Registry& reg,
                                              const std::string& path) {
  std::vector<PluginEntry> plugins = validate_list<PluginEntry>(
      n, path, "a list of plugin entries", "a plugin entry {type: ...}",
      [&](const ConfigNode& item, size_t k) { return plugin_label(path, item, k); },
      [&](const ConfigNode& item, const std::string& ep) { return validate_plugin(item, spec.plugin_kind, reg, ep); });
  // Two entries with the same instance name could not be addressed apart.
  for (size_t a = 0; a < plugins.size(); ++a)
    for (size_t b = a + 1; b < plugins.size(); ++b)
      if (plugins[a].name == plugins[b].name)
        throw ConfigError(plugins[b].loc, path, "two entries are named '" + plugins[b].name +
                                                    "'; give one of them a distinct `name:`");
  return plugins;
}

Value validate_value(const ConfigNode& n, const ParamSpec& spec, const Registry& reg, const std::string& path) {
  Value v;
  v.type = spec.type;
  v.loc = n.loc;
  switch (spec.type) {
    case ParamType::Bool: v.b = parse_bool(n, path); break;
    case ParamType::Int: v.i = parse_int(n, spec, path); break;
    case ParamType::Double:
      v.d = parse_number(n, path, "a number");
      check_bounds(v.d, spec, n, path);
      break;
    case ParamType::String:
      if (!n.is_scalar()) type_error(n, path, "a string");
      v.s = n.scalar;
      break;
    case ParamType::Choice: v.s = parse_choice(n, spec, path); break;
    case ParamType::Vector: v.vec = parse_vector(n, spec, path); break;
    case ParamType::Strings: v.strings = parse_strings(n, path); break;
    case ParamType::Points: v.points = parse_points(n, spec, path); break;
    case ParamType::Section:
      if (!n.is_map() && n.kind != ConfigNode::Kind::Null) type_error(n, path, "a mapping");
      v.records.push_back(validate_section(n, spec.fields, reg, path));
      break;
    case ParamType::Records:
      v.records = validate_list<Params>(
          n, path, "a list of mappings", "a mapping",
          [&](const ConfigNode& item, size_t k) { return element_path(path, item, k); },
          [&](const ConfigNode& item, const std::string& ep) { return validate_section(item, spec.fields, reg, ep); });
      break;
    case ParamType::Plugin:
      if (!n.is_map()) type_error(n, path, "a plugin entry {type: ...}");
      v.plugins.push_back(validate_plugin(n, spec.plugin_kind, reg, path));
      break;
    case ParamType::PluginList: v.plugins = validate_plugin_list(n, spec, reg, path); break;
  }
  return v;
}

Value default_value(const ParamSpec& spec, const Registry& reg, const std::string& path, const SourceLoc& loc) {
  Value v = spec.default_value;
  v.type = spec.type;
  v.defaulted = true;
  v.loc = loc;
  if (spec.type == ParamType::Section) {
    ConfigNode empty;
    empty.kind = ConfigNode::Kind::Map;
    empty.loc = loc;
    v.records.clear();
    v.records.push_back(validate_section(empty, spec.fields, reg, path));
  }
  return v;
}

}  // namespace

Params validate_section(const ConfigNode& node, const std::vector<ParamSpec>& specs, const Registry& reg,
                        const std::string& path) {
  Params out;
  out.loc = node.loc;
  out.path = path;
  if (!node.is_map() && node.kind != ConfigNode::Kind::Null) type_error(node, path, "a mapping");
  std::vector<std::string> names;
  const ParamSpec* any_key = nullptr;  // ParamSpec::kAnyKey: every other key is valid
  for (const auto& s : specs) {
    if (s.name == ParamSpec::kAnyKey) any_key = &s;
    else names.push_back(s.name);
  }
  std::vector<size_t> extra;  // the keys only any_key takes, in document order
  for (size_t k = 0; k < node.entries.size(); ++k) {
    const std::string& key = node.entries[k].first;
    bool known = false;
    for (const auto& s : specs) known = known || (s.name == key && s.name != ParamSpec::kAnyKey);
    if (!known && any_key) {
      extra.push_back(k);
    } else if (!known) {
      const std::string hint = nearest_name(key, names);
      std::string msg = "unknown key '" + key + "'";
      if (!hint.empty()) msg += "; did you mean '" + hint + "'?";
      else if (names.empty()) msg += "; this entry takes no parameters";
      else {
        msg += "; valid keys: ";
        for (size_t j = 0; j < names.size(); ++j) msg += (j ? ", " : "") + names[j];
      }
      throw ConfigError(node.key_locs[k], join(path, key), msg);
    }
  }
  for (const auto& spec : specs) {
    if (&spec == any_key) continue;
    const std::string p = join(path, spec.name);
    if (const ConfigNode* child = node.get(spec.name)) {
      out.items.emplace_back(spec.name, validate_value(*child, spec, reg, p));
    } else if (spec.required) {
      throw ConfigError(node.loc, p, std::string("missing required key '") + spec.name + "' (" + to_string(spec.type) +
                                         (spec.unit.empty() ? "" : ", " + spec.unit) + "): " + spec.doc);
    } else {
      out.items.emplace_back(spec.name, default_value(spec, reg, p, node.loc));
    }
  }
  for (size_t k : extra) {
    ParamSpec spec = *any_key;
    spec.name = node.entries[k].first;
    out.items.emplace_back(spec.name, validate_value(node.entries[k].second, spec, reg, join(path, spec.name)));
  }
  return out;
}

PluginEntry validate_plugin(const ConfigNode& node, const std::string& kind, const Registry& reg, const std::string& path) {
  if (!node.is_map()) type_error(node, path, "a plugin entry {type: ...}");
  const ConfigNode* type = node.get("type");
  if (!type) throw ConfigError(node.loc, path, "missing required key 'type' (the " + kind + " plugin to use)");
  if (!type->is_scalar()) type_error(*type, join(path, "type"), "a plugin type name");
  const PluginInfo& info = reg.require(kind, type->scalar, type->loc, join(path, "type"));
  PluginEntry e;
  e.kind = kind;
  e.type = type->scalar;
  e.loc = node.loc;
  e.name = e.type;
  ConfigNode rest = node;
  rest.erase("type");
  if (const ConfigNode* nm = node.get("name")) {
    if (!nm->is_scalar() || nm->scalar.empty()) type_error(*nm, join(path, "name"), "an instance name");
    e.name = nm->scalar;
    rest.erase("name");
  }
  if (const ConfigNode* lib = node.get("library")) {
    if (!lib->is_scalar()) type_error(*lib, join(path, "library"), "a library path");
    e.library = lib->scalar;
    rest.erase("library");
  }
  e.params = validate_section(rest, info.parameters, reg, path);
  return e;
}

std::string format_double(double x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  std::string s(buf, r.ptr);
  // Keep numbers recognisable as floats when read back (1 -> 1.0).
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

namespace {
void emit_params(YAML::Emitter& em, const Params& p);

void emit_value(YAML::Emitter& em, const Value& v) {
  switch (v.type) {
    case ParamType::Bool: em << (v.b ? "true" : "false"); break;
    case ParamType::Int: em << v.i; break;
    case ParamType::Double: em << format_double(v.d); break;
    case ParamType::String:
    case ParamType::Choice: em << YAML::DoubleQuoted << v.s; break;
    case ParamType::Vector:
      em << YAML::Flow << YAML::BeginSeq;
      for (double x : v.vec) em << format_double(x);
      em << YAML::EndSeq;
      break;
    case ParamType::Strings:
      em << YAML::Flow << YAML::BeginSeq;
      for (const auto& x : v.strings) em << YAML::DoubleQuoted << x;
      em << YAML::EndSeq;
      break;
    case ParamType::Points:
      em << YAML::BeginSeq;
      for (const auto& row : v.points) {
        em << YAML::Flow << YAML::BeginSeq;
        for (double x : row) em << format_double(x);
        em << YAML::EndSeq;
      }
      em << YAML::EndSeq;
      break;
    case ParamType::Section: emit_params(em, v.records.at(0)); break;
    case ParamType::Records:
      em << YAML::BeginSeq;
      for (const auto& r : v.records) emit_params(em, r);
      em << YAML::EndSeq;
      break;
    case ParamType::Plugin:
    case ParamType::PluginList: {
      const bool list = v.type == ParamType::PluginList;
      if (list) em << YAML::BeginSeq;
      for (const auto& e : v.plugins) {
        em << YAML::BeginMap << YAML::Key << "type" << YAML::Value << e.type;
        if (e.name != e.type) em << YAML::Key << "name" << YAML::Value << e.name;
        if (!e.library.empty()) em << YAML::Key << "library" << YAML::Value << e.library;
        for (const auto& [k, val] : e.params.items) {
          em << YAML::Key << k << YAML::Value;
          emit_value(em, val);
        }
        em << YAML::EndMap;
      }
      if (list) em << YAML::EndSeq;
      if (!list && v.plugins.empty()) em << YAML::Null;
      break;
    }
  }
}

void emit_params(YAML::Emitter& em, const Params& p) {
  em << YAML::BeginMap;
  for (const auto& [k, v] : p.items) {
    em << YAML::Key << k << YAML::Value;
    emit_value(em, v);
  }
  em << YAML::EndMap;
}

// A tree as read: scalars keep their text (and their quotes); sequences of scalars
// and maps of scalars in flow style, like the shipped presets.
void emit_node(YAML::Emitter& em, const ConfigNode& n) {
  switch (n.kind) {
    case ConfigNode::Kind::Null: em << YAML::Null; break;
    case ConfigNode::Kind::Scalar:
      if (n.quoted) em << YAML::DoubleQuoted << n.scalar;
      else em << n.scalar;
      break;
    case ConfigNode::Kind::Sequence: {
      bool flat = true;
      for (const auto& i : n.items) flat = flat && i.is_scalar();
      if (flat) em << YAML::Flow;
      em << YAML::BeginSeq;
      for (const auto& i : n.items) emit_node(em, i);
      em << YAML::EndSeq;
      break;
    }
    case ConfigNode::Kind::Map: {
      bool flat = true;
      for (const auto& [k, v] : n.entries) flat = flat && (v.is_scalar() || v.kind == ConfigNode::Kind::Null);
      if (flat) em << YAML::Flow;
      em << YAML::BeginMap;
      for (const auto& [k, v] : n.entries) {
        em << YAML::Key << k << YAML::Value;
        emit_node(em, v);
      }
      em << YAML::EndMap;
      break;
    }
  }
}
}  // namespace

std::string emit_params_yaml(const Params& params) {
  YAML::Emitter em;
  emit_params(em, params);
  return std::string(em.c_str()) + "\n";
}

std::string emit_config_yaml(const ConfigNode& node) {
  YAML::Emitter em;
  emit_node(em, node);
  return std::string(em.c_str()) + "\n";
}

}  // namespace gibbsflock
