#include "gibbsflock/params.hpp"

#include <cmath>
#include <sstream>

namespace gibbsflock {

Value::Value() = default;
Value::~Value() = default;
Value::Value(const Value&) = default;
Value::Value(Value&&) noexcept = default;
Value& Value::operator=(const Value&) = default;
Value& Value::operator=(Value&&) noexcept = default;

std::string SourceLoc::str() const {
  std::ostringstream os;
  os << (file.empty() ? "<input>" : file);
  if (line > 0) {
    os << ":" << line;
    if (column > 0) os << ":" << column;
  }
  return os.str();
}

static std::string compose(const SourceLoc& loc, const std::string& path, const std::string& message) {
  std::string s = loc.str() + ": ";
  if (!path.empty()) s += path + ": ";
  return s + message;
}

ConfigError::ConfigError(const SourceLoc& loc, const std::string& path, const std::string& message)
    : std::runtime_error(compose(loc, path, message)), loc_(loc), path_(path), message_(message) {}

const char* to_string(ParamType t) {
  switch (t) {
    case ParamType::Bool: return "bool";
    case ParamType::Int: return "integer";
    case ParamType::Double: return "number";
    case ParamType::String: return "string";
    case ParamType::Choice: return "choice";
    case ParamType::Vector: return "list of numbers";
    case ParamType::Strings: return "list of strings";
    case ParamType::Points: return "list of points";
    case ParamType::Section: return "mapping";
    case ParamType::Records: return "list of mappings";
    case ParamType::Plugin: return "plugin entry";
    case ParamType::PluginList: return "list of plugin entries";
  }
  return "?";
}

namespace {
ParamSpec base(std::string name, ParamType t, std::string unit, std::string doc) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = t;
  s.unit = std::move(unit);
  s.doc = std::move(doc);
  s.default_value.type = t;
  s.default_value.defaulted = true;
  return s;
}
// A declaration whose type the builder's return type states.
template <ParamType PT>
ParamSpecOf<PT> as_typed(ParamSpec s) {
  ParamSpecOf<PT> out;
  static_cast<ParamSpec&>(out) = std::move(s);
  return out;
}
std::string num(double x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  std::ostringstream os;
  os.precision(12);
  os << x;
  return os.str();
}
}  // namespace

ParamSpecOf<ParamType::Double> ParamSpec::real(std::string name, double def, std::string unit, double lo, double hi, std::string doc) {
  ParamSpec s = base(std::move(name), ParamType::Double, std::move(unit), std::move(doc));
  s.default_value.d = def;
  s.lower = lo;
  s.upper = hi;
  return as_typed<ParamType::Double>(std::move(s));
}
ParamSpecOf<ParamType::Double> ParamSpec::positive(std::string name, double def, std::string unit, std::string doc) {
  ParamSpec s = real(std::move(name), def, std::move(unit), 0.0, std::numeric_limits<double>::infinity(), std::move(doc));
  s.lower_open = true;
  return as_typed<ParamType::Double>(std::move(s));
}
ParamSpecOf<ParamType::Int> ParamSpec::integer(std::string name, int64_t def, int64_t lo, int64_t hi, std::string doc) {
  ParamSpec s = base(std::move(name), ParamType::Int, "", std::move(doc));
  s.default_value.i = def;
  s.lower = static_cast<double>(lo);
  s.upper = static_cast<double>(hi);
  return as_typed<ParamType::Int>(std::move(s));
}
ParamSpecOf<ParamType::Bool> ParamSpec::boolean(std::string name, bool def, std::string doc) {
  ParamSpec s = base(std::move(name), ParamType::Bool, "", std::move(doc));
  s.default_value.b = def;
  s.tunable = false;
  return as_typed<ParamType::Bool>(std::move(s));
}
ParamSpecOf<ParamType::String> ParamSpec::string(std::string name, std::string def, std::string doc) {
  ParamSpec s = base(std::move(name), ParamType::String, "", std::move(doc));
  s.default_value.s = std::move(def);
  s.tunable = false;
  return as_typed<ParamType::String>(std::move(s));
}
ParamSpecOf<ParamType::Choice> ParamSpec::choice(std::string name, std::string def, std::vector<std::string> choices, std::string doc) {
  ParamSpec s = base(std::move(name), ParamType::Choice, "", std::move(doc));
  s.default_value.s = std::move(def);
  s.choices = std::move(choices);
  s.tunable = false;
  return as_typed<ParamType::Choice>(std::move(s));
}
ParamSpecOf<ParamType::Vector> ParamSpec::vector(std::string name, std::vector<double> def, int size, std::string unit, std::string doc) {
  ParamSpec s = base(std::move(name), ParamType::Vector, std::move(unit), std::move(doc));
  s.default_value.vec = std::move(def);
  s.size = size;
  s.tunable = false;
  return as_typed<ParamType::Vector>(std::move(s));
}
ParamSpecOf<ParamType::Strings> ParamSpec::string_list(std::string name, std::vector<std::string> def, std::string doc) {
  ParamSpec s = base(std::move(name), ParamType::Strings, "", std::move(doc));
  s.default_value.strings = std::move(def);
  s.tunable = false;
  return as_typed<ParamType::Strings>(std::move(s));
}
ParamSpecOf<ParamType::Points> ParamSpec::point_list(std::string name, int size, std::string unit, std::string doc) {
  ParamSpec s = base(std::move(name), ParamType::Points, std::move(unit), std::move(doc));
  s.size = size;
  s.tunable = false;
  return as_typed<ParamType::Points>(std::move(s));
}
// A declaration with nested fields (Section, Records) or plugin entries (Plugin, PluginList): never tuned.
static ParamSpec nested(std::string name, ParamType type, std::string doc) {
  ParamSpec s = base(std::move(name), type, "", std::move(doc));
  s.tunable = false;
  return s;
}
ParamSpecOf<ParamType::Section> ParamSpec::section(std::string name, std::vector<ParamSpec> fields, std::string doc) {
  ParamSpec s = nested(std::move(name), ParamType::Section, std::move(doc));
  s.fields = std::move(fields);
  return as_typed<ParamType::Section>(std::move(s));
}
ParamSpecOf<ParamType::Records> ParamSpec::records(std::string name, std::vector<ParamSpec> fields, std::string doc) {
  ParamSpec s = nested(std::move(name), ParamType::Records, std::move(doc));
  s.fields = std::move(fields);
  return as_typed<ParamType::Records>(std::move(s));
}
ParamSpecOf<ParamType::Plugin> ParamSpec::plugin(std::string name, std::string kind, std::string doc) {
  ParamSpec s = nested(std::move(name), ParamType::Plugin, std::move(doc));
  s.plugin_kind = std::move(kind);
  s.required = true;
  return as_typed<ParamType::Plugin>(std::move(s));
}
ParamSpecOf<ParamType::PluginList> ParamSpec::plugin_list(std::string name, std::string kind, std::string doc) {
  ParamSpec s = nested(std::move(name), ParamType::PluginList, std::move(doc));
  s.plugin_kind = std::move(kind);
  return as_typed<ParamType::PluginList>(std::move(s));
}

std::string ParamSpec::bounds_str() const {
  if (type == ParamType::Choice) {
    std::string s = "one of ";
    for (size_t k = 0; k < choices.size(); ++k) s += (k ? ", " : "") + choices[k];
    return s;
  }
  if (type != ParamType::Double && type != ParamType::Int && type != ParamType::Vector && type != ParamType::Points) return "";
  if (std::isinf(lower) && std::isinf(upper)) return "";
  return std::string(lower_open || std::isinf(lower) ? "(" : "[") + num(lower) + ", " + num(upper) +
         (upper_open || std::isinf(upper) ? ")" : "]");
}

std::string ParamSpec::default_str() const {
  if (required) return "(required)";
  const Value& v = default_value;
  switch (type) {
    case ParamType::Bool: return v.b ? "true" : "false";
    case ParamType::Int: return std::to_string(v.i);
    case ParamType::Double: return num(v.d);
    case ParamType::String:
    case ParamType::Choice: return v.s.empty() ? "\"\"" : v.s;
    case ParamType::Vector: {
      std::string s = "[";
      for (size_t k = 0; k < v.vec.size(); ++k) s += (k ? ", " : "") + num(v.vec[k]);
      return s + "]";
    }
    case ParamType::Strings: {
      std::string s = "[";
      for (size_t k = 0; k < v.strings.size(); ++k) s += (k ? ", " : "") + v.strings[k];
      return s + "]";
    }
    case ParamType::Points:
    case ParamType::Records:
    case ParamType::PluginList: return "[]";
    case ParamType::Section: return "{}";
    case ParamType::Plugin: return "(required)";
  }
  return "";
}

const Value* Params::find(const std::string& name) const {
  for (const auto& [k, v] : items)
    if (k == name) return &v;
  return nullptr;
}
const Value& Params::at(const std::string& name) const {
  const Value* v = find(name);
  if (!v) throw std::logic_error("parameter '" + name + "' is not declared at " + path);
  return *v;
}
// The declared value `name` of `p`, which must be of one of `types` (a plugin
// reading its own declarations wrongly is a programming error).
static const Value& typed(const Params& p, const std::string& name, std::initializer_list<ParamType> types) {
  const Value& v = p.at(name);
  for (ParamType t : types)
    if (v.type == t) return v;
  throw std::logic_error("parameter '" + name + "' at " + p.path + " is a " + to_string(v.type));
}
double Params::get_double(const std::string& name) const {
  const Value& v = typed(*this, name, {ParamType::Double, ParamType::Int});
  return v.type == ParamType::Int ? static_cast<double>(v.i) : v.d;
}
int64_t Params::get_int(const std::string& name) const { return typed(*this, name, {ParamType::Int}).i; }
bool Params::get_bool(const std::string& name) const { return typed(*this, name, {ParamType::Bool}).b; }
const std::string& Params::get_string(const std::string& name) const {
  return typed(*this, name, {ParamType::String, ParamType::Choice}).s;
}
const std::vector<double>& Params::get_vector(const std::string& name) const {
  return typed(*this, name, {ParamType::Vector}).vec;
}
Vec3 Params::get_vec3(const std::string& name) const {
  const auto& x = get_vector(name);
  if (x.size() != 3) throw std::logic_error("parameter '" + name + "' at " + path + " is not a 3-vector");
  return Vec3(x[0], x[1], x[2]);
}
const std::vector<std::string>& Params::get_strings(const std::string& name) const {
  return typed(*this, name, {ParamType::Strings}).strings;
}
const std::vector<std::vector<double>>& Params::get_points(const std::string& name) const {
  return typed(*this, name, {ParamType::Points}).points;
}
const Params& Params::get_section(const std::string& name) const {
  // A nested plugin entry reads as the section of its parameters (the scene's
  // `sensing:` was a host section before it named a sensing plugin).
  if (const Value* v = find(name); v && v->type == ParamType::Plugin && !v->plugins.empty()) return v->plugins[0].params;
  return typed(*this, name, {ParamType::Section}).records.at(0);
}
const std::vector<Params>& Params::get_records(const std::string& name) const {
  return typed(*this, name, {ParamType::Records}).records;
}
const PluginEntry& Params::get_plugin(const std::string& name) const {
  return typed(*this, name, {ParamType::Plugin}).plugins.at(0);
}
const std::vector<PluginEntry>& Params::get_plugins(const std::string& name) const {
  return typed(*this, name, {ParamType::PluginList}).plugins;
}
void Params::fail(const std::string& name, const std::string& message) const {
  const Value* v = find(name);
  SourceLoc where = (v && !v->defaulted) ? v->loc : loc;
  throw ConfigError(where, path.empty() ? name : path + "." + name, message);
}

}  // namespace gibbsflock
