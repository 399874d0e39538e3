#include "gibbsflock/testing/plugin_cases.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <set>

namespace fs = std::filesystem;

namespace gibbsflock::testing {

namespace {

std::string where(const SourceLoc& loc) { return loc.str(); }

ConfigNode scalar(const std::string& text, const SourceLoc& loc) {
  ConfigNode n;
  n.kind = ConfigNode::Kind::Scalar;
  n.scalar = text;
  n.loc = loc;
  return n;
}

// An entry of the examples file: a mapping, or the path of a file holding one.
ConfigNode example_entry(const ConfigNode& item, const std::string& type, const fs::path& dir) {
  ConfigNode entry;
  if (item.is_scalar()) {
    const fs::path file = fs::path(item.scalar).is_absolute() ? fs::path(item.scalar) : dir / item.scalar;
    entry = load_yaml_file(file.lexically_normal().string());
  } else if (item.is_map() || item.kind == ConfigNode::Kind::Null) {
    entry = item;
    if (entry.kind == ConfigNode::Kind::Null) entry.kind = ConfigNode::Kind::Map;
  } else {
    throw ConfigError(item.loc, type, "an example is a mapping of parameters or the path of a YAML file");
  }
  if (!entry.is_map()) throw ConfigError(entry.loc, type, "an example entry must be a mapping");
  if (const ConfigNode* t = entry.get("type")) {
    if (!t->is_scalar() || t->scalar != type)
      throw ConfigError(t->loc, type, "this example is listed under '" + type + "' but has type '" + t->scalar + "'");
  } else {
    entry.set("type", scalar(type, entry.loc), entry.loc);
  }
  return entry;
}

std::string gtest_name(const std::string& s) {
  std::string out;
  for (char c : s) out += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return out.empty() ? "_" : out;
}

}  // namespace

void PrintTo(const PluginCase& c, std::ostream* os) { *os << c.kind << " " << c.type << " (" << c.origin << ")"; }

Examples read_examples(const std::string& path) {
  const ConfigNode root = load_yaml_file(path);
  Examples out;
  if (root.kind == ConfigNode::Kind::Null) return out;
  if (!root.is_map()) throw ConfigError(root.loc, "", "an examples file is a mapping from plugin type to entries");
  const fs::path dir = fs::path(path).parent_path();
  for (const ConfigEntry& e : root.entries) {
    const ConfigNode& list = e.second;
    auto& entries = out[e.first];
    if (list.is_seq()) {
      for (const ConfigNode& item : list.items) entries.emplace_back(example_entry(item, e.first, dir), where(item.loc));
    } else {
      entries.emplace_back(example_entry(list, e.first, dir), where(list.loc));
    }
  }
  return out;
}

void add_examples(Examples& into, const Examples& more) {
  for (const auto& [type, entries] : more) {
    auto& list = into[type];
    list.insert(list.end(), entries.begin(), entries.end());
  }
}

bool library_in(const PluginInfo& info, const std::vector<std::string>& dirs) {
  if (dirs.empty()) return true;
  std::error_code ec;
  const fs::path lib = fs::weakly_canonical(info.library_path, ec).parent_path();
  for (const auto& d : dirs) {
    const fs::path dir = fs::weakly_canonical(d, ec);
    if (!ec && dir == lib) return true;
  }
  return false;
}

std::vector<PluginCase> plugin_cases(const Registry& registry, const std::string& kind,
                                     const std::vector<std::string>& dirs, const Examples& examples) {
  std::vector<PluginCase> out;
  std::set<std::string> labels;
  for (const std::string& type : registry.types_of(kind)) {
    const PluginInfo* info = registry.find(kind, type);
    if (!info || !library_in(*info, dirs)) continue;
    std::vector<std::pair<ConfigNode, std::string>> entries;
    if (auto it = examples.find(type); it != examples.end() && !it->second.empty()) {
      entries = it->second;
    } else {
      ConfigNode entry;
      entry.kind = ConfigNode::Kind::Map;
      entry.loc.file = "<declared defaults>";
      entry.set("type", scalar(type, entry.loc), entry.loc);
      entries.emplace_back(entry, "declared defaults");
    }
    for (size_t k = 0; k < entries.size(); ++k) {
      PluginCase c;
      c.kind = kind;
      c.type = type;
      std::string label = gtest_name(type) + (k == 0 ? "" : "_" + std::to_string(k + 1));
      while (!labels.insert(label).second) label += "_";
      c.label = label;
      c.entry = entries[k].first;
      c.origin = entries[k].second;
      out.push_back(std::move(c));
    }
  }
  return out;
}

PluginEntry validate_entry(const Registry& registry, const std::string& kind, const ConfigNode& entry) {
  return validate_plugin(entry, kind, registry, "contract");
}

Owned<Plugin> make_plugin(const Registry& registry, const std::string& kind, const ConfigNode& entry,
                          const SceneInfo& scene) {
  const PluginEntry e = validate_entry(registry, kind, entry);
  HostBuildContext ctx(registry, scene);
  return ctx.create_plugin(e);
}

}  // namespace gibbsflock::testing
