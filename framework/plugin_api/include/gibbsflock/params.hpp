// Declared parameters and their validated values.
//
// Every plugin declares its parameters as a list of ParamSpec (name, default,
// unit, bounds, one-line doc), best bound to the members that take them
// (gibbsflock/bind.hpp). The host validates YAML against these declarations,
// so plugins never see YAML and never read an undeclared key.
#pragma once
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "gibbsflock/types.hpp"

namespace gibbsflock {

// Where a value came from: a YAML file position or a command-line override.
struct SourceLoc {
  std::string file;  // file path, or "--set" for overrides
  int line = 0;      // 1-based, 0 if unknown
  int column = 0;    // 1-based
  std::string str() const;
};

// A user-facing configuration error: "file:line:col: path: message".
class ConfigError : public std::runtime_error {
 public:
  ConfigError(const SourceLoc& loc, const std::string& path, const std::string& message);
  const SourceLoc& loc() const { return loc_; }
  const std::string& path() const { return path_; }
  const std::string& bare_message() const { return message_; }

 private:
  SourceLoc loc_;
  std::string path_;
  std::string message_;
};

enum class ParamType {
  Bool,
  Int,
  Double,
  String,
  Choice,      // a string from a fixed list
  Vector,      // list of doubles (optionally of fixed size)
  Strings,     // list of strings (e.g. opening tags)
  Points,      // list of fixed-size double vectors, e.g. waypoints
  Section,     // a mapping with its own declared fields
  Records,     // a list of Sections
  Plugin,      // a nested plugin entry {type: ..., ...}
  PluginList,  // a list of plugin entries
};
const char* to_string(ParamType t);

struct Params;
struct PluginEntry;
template <ParamType PT>
struct ParamSpecOf;

struct Value {
  ParamType type = ParamType::Double;
  bool b = false;
  int64_t i = 0;
  double d = 0.0;
  std::string s;
  std::vector<double> vec;
  std::vector<std::string> strings;
  std::vector<std::vector<double>> points;
  std::vector<Params> records;   // Section: exactly one; Records: any number
  std::vector<PluginEntry> plugins;  // Plugin: exactly one; PluginList: any number
  SourceLoc loc;
  bool defaulted = false;  // filled in from the declaration

  // Out of line (params.cpp): Value, Params and PluginEntry contain each other, and
  // clang with libstdc++ cannot instantiate the implicit members of the recursion
  // wherever a pair<string, Value> is first named.
  Value();
  ~Value();
  Value(const Value&);
  Value(Value&&) noexcept;
  Value& operator=(const Value&);
  Value& operator=(Value&&) noexcept;
};

struct ParamSpec {
  // A declaration with this name takes every key the other declarations do not name, each
  // validated as it says (e.g. any number, for a term whose parameters its own code defines);
  // their values follow the declared ones, in the order written. It has no default.
  static constexpr const char* kAnyKey = "*";

  std::string name;
  ParamType type = ParamType::Double;
  std::string unit;   // "" for dimensionless
  std::string doc;    // one line
  bool required = false;
  Value default_value;  // used when !required and the key is absent
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  bool lower_open = false;  // lower bound excluded
  bool upper_open = false;
  int size = -1;  // Vector: fixed length; Points: length of each point (-1: any)
  std::vector<std::string> choices;  // Choice
  std::vector<ParamSpec> fields;     // Section / Records
  std::string plugin_kind;           // Plugin / PluginList
  bool tunable = true;               // numeric and meaningful to tune

  // Builders (the declarations read like a table). Each returns its declared
  // type in its C++ type (ParamSpecOf), so that a binding (gibbsflock/bind.hpp)
  // checks its member at compile time; it converts to ParamSpec.
  static ParamSpecOf<ParamType::Double> real(std::string name, double def, std::string unit, double lo, double hi,
                                             std::string doc);
  static ParamSpecOf<ParamType::Double> positive(std::string name, double def, std::string unit,
                                                 std::string doc);  // (0, inf)
  static ParamSpecOf<ParamType::Int> integer(std::string name, int64_t def, int64_t lo, int64_t hi, std::string doc);
  static ParamSpecOf<ParamType::Bool> boolean(std::string name, bool def, std::string doc);
  static ParamSpecOf<ParamType::String> string(std::string name, std::string def, std::string doc);
  static ParamSpecOf<ParamType::Choice> choice(std::string name, std::string def, std::vector<std::string> choices,
                                               std::string doc);
  static ParamSpecOf<ParamType::Vector> vector(std::string name, std::vector<double> def, int size, std::string unit,
                                               std::string doc);
  static ParamSpecOf<ParamType::Strings> string_list(std::string name, std::vector<std::string> def, std::string doc);
  static ParamSpecOf<ParamType::Points> point_list(std::string name, int size, std::string unit, std::string doc);
  static ParamSpecOf<ParamType::Section> section(std::string name, std::vector<ParamSpec> fields, std::string doc);
  static ParamSpecOf<ParamType::Records> records(std::string name, std::vector<ParamSpec> fields, std::string doc);
  static ParamSpecOf<ParamType::Plugin> plugin(std::string name, std::string kind, std::string doc);
  static ParamSpecOf<ParamType::PluginList> plugin_list(std::string name, std::string kind, std::string doc);

  ParamSpec& make_required() { required = true; return *this; }
  ParamSpec& open_lower() { lower_open = true; return *this; }
  ParamSpec& open_upper() { upper_open = true; return *this; }
  ParamSpec& not_tunable() { tunable = false; return *this; }
  std::string bounds_str() const;
  std::string default_str() const;
};

// A declaration of type PT, as the builders return it: the chained setters keep
// the type, so `ParamSpec::real(...).open_lower()` still binds to a double.
template <ParamType PT>
struct ParamSpecOf : ParamSpec {
  static constexpr ParamType kType = PT;
  ParamSpecOf& make_required() { ParamSpec::make_required(); return *this; }
  ParamSpecOf& open_lower() { ParamSpec::open_lower(); return *this; }
  ParamSpecOf& open_upper() { ParamSpec::open_upper(); return *this; }
  ParamSpecOf& not_tunable() { ParamSpec::not_tunable(); return *this; }
};

// Validated values of one plugin entry or section, in declaration order.
struct Params {
  std::vector<std::pair<std::string, Value>> items;
  SourceLoc loc;
  std::string path;  // YAML path, e.g. groups.purple.controller.energies.inter_robot

  const Value* find(const std::string& name) const;
  const Value& at(const std::string& name) const;  // throws std::logic_error if undeclared
  double get_double(const std::string& name) const;
  int64_t get_int(const std::string& name) const;
  bool get_bool(const std::string& name) const;
  const std::string& get_string(const std::string& name) const;  // String or Choice
  const std::vector<double>& get_vector(const std::string& name) const;
  const std::vector<std::string>& get_strings(const std::string& name) const;
  Vec3 get_vec3(const std::string& name) const;
  const std::vector<std::vector<double>>& get_points(const std::string& name) const;
  const Params& get_section(const std::string& name) const;  // also a Plugin entry's parameters
  const std::vector<Params>& get_records(const std::string& name) const;
  const PluginEntry& get_plugin(const std::string& name) const;
  const std::vector<PluginEntry>& get_plugins(const std::string& name) const;
  // A ConfigError located at this entry's key `name` (for cross-field checks).
  [[noreturn]] void fail(const std::string& name, const std::string& message) const;
};

// A plugin entry as written in YAML: `{type: T, name: N, <params>...}`.
struct PluginEntry {
  std::string kind;
  std::string type;
  std::string name;  // instance name; defaults to the type
  std::string library;  // optional explicit library path (resolved against the YAML file)
  Params params;
  SourceLoc loc;
};

}  // namespace gibbsflock
