// The configuration tree: YAML read into nodes that remember their file and
// line, preset substitution, `--set` overrides, and validation against the
// plugins' declarations.
#pragma once
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "gibbsflock/params.hpp"

namespace gibbsflock {

class Registry;

struct ConfigEntry;

struct ConfigNode {
  enum class Kind { Null, Scalar, Sequence, Map };
  Kind kind = Kind::Null;
  std::string scalar;
  bool quoted = false;  // a quoted scalar is always a string
  std::vector<ConfigNode> items;                             // Sequence
  std::vector<ConfigEntry> entries;                          // Map (document order)
  std::vector<SourceLoc> key_locs;                           // Map: where each key was written
  SourceLoc loc;

  bool is_map() const { return kind == Kind::Map; }
  bool is_seq() const { return kind == Kind::Sequence; }
  bool is_scalar() const { return kind == Kind::Scalar; }
  const ConfigNode* get(const std::string& key) const;
  ConfigNode* get(const std::string& key);
  void set(const std::string& key, ConfigNode value, const SourceLoc& key_loc);
  void erase(const std::string& key);
};

// One key of a mapping (a struct, not std::pair, so that the recursive type is legal).
struct ConfigEntry {
  std::string first;
  ConfigNode second;
};

// Reads a YAML file; a syntax error becomes ConfigError with the file and line.
ConfigNode load_yaml_file(const std::string& path);
ConfigNode parse_yaml_string(const std::string& text, const std::string& origin);

// `--set path=value`: the path addresses maps by key and sequences by index,
// by an element's `name:` (or `type:` when it has no name), or `*` for all.
struct Override {
  std::string path;
  std::string value;  // parsed as YAML
  std::string origin() const { return "--set " + path + "=" + value; }
};
Override parse_override(const std::string& text);  // throws ConfigError on "no '='"
// "a.b.c" -> {a, b, c}, split at every '.': empty segments are kept for the caller to refuse
// (overrides and tuning space entries share this path syntax).
std::vector<std::string> split_path(const std::string& path);
void apply_override(ConfigNode& root, const Override& o);

// Validates `node` (a mapping) against `specs` into Params; plugin entries are
// validated against the registry's declarations. `path` names the node.
Params validate_section(const ConfigNode& node, const std::vector<ParamSpec>& specs,
                        const Registry& registry, const std::string& path);
PluginEntry validate_plugin(const ConfigNode& node, const std::string& kind, const Registry& registry,
                            const std::string& path);

// The host's two YAML writers: validated values (defaults filled in, numbers as
// format_double), and a configuration tree as read (scalars keep their text; maps
// and sequences of scalars in flow style, like the shipped presets).
std::string emit_params_yaml(const Params& params);
std::string emit_config_yaml(const ConfigNode& node);
// A number written so that it reads back to the same double.
std::string format_double(double x);

// The nearest name by edit distance, for "did you mean" hints ("" if none is close).
std::string nearest_name(const std::string& word, const std::vector<std::string>& names);

}  // namespace gibbsflock
