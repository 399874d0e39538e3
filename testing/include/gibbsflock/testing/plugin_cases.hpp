// Which plugins the contract suites run on, and with which entries: every
// plugin of a kind found in the folders under test, built from its example
// entries (an examples file) or, when it has none, from its declared defaults.
#pragma once
#include <map>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "gibbsflock/config.hpp"
#include "gibbsflock/plugin.hpp"
#include "gibbsflock/registry.hpp"

namespace gibbsflock::testing {

// One plugin entry the suites run on.
struct PluginCase {
  std::string kind;
  std::string type;
  std::string label;   // a GoogleTest name: the type, then _2, _3, ... for further entries
  ConfigNode entry;    // {type: T, ...}
  std::string origin;  // "declared defaults", or the file and line of the example
};
void PrintTo(const PluginCase& c, std::ostream* os);  // for GoogleTest: kind, type and origin

// Example entries by plugin type. The file is a YAML mapping from a type name
// to a list of entries; an entry is a mapping of parameters (`type:` may be
// left out) or the path of a YAML file holding one entry (a preset), relative
// to the examples file. A type listed there is run with exactly those entries.
using Examples = std::map<std::string, std::vector<std::pair<ConfigNode, std::string>>>;
Examples read_examples(const std::string& path);  // throws ConfigError naming file and line
void add_examples(Examples& into, const Examples& more);

// True when the plugin's library lies in one of `dirs` (always, when dirs is empty).
bool library_in(const PluginInfo& info, const std::vector<std::string>& dirs);

// The cases of one kind, sorted by type: every plugin of `kind` in `registry`
// whose library lies in `dirs`, with its examples or its declared defaults.
std::vector<PluginCase> plugin_cases(const Registry& registry, const std::string& kind,
                                     const std::vector<std::string>& dirs, const Examples& examples);

// Validates an entry against the plugin's declaration and builds it through a
// HostBuildContext (nested plugins from the same registry), as a run does.
PluginEntry validate_entry(const Registry& registry, const std::string& kind, const ConfigNode& entry);
Owned<Plugin> make_plugin(const Registry& registry, const std::string& kind, const ConfigNode& entry,
                          const SceneInfo& scene);
template <class I>
Owned<I> make(const Registry& registry, const ConfigNode& entry, const SceneInfo& scene) {
  Owned<Plugin> p = make_plugin(registry, I::kKind, entry, scene);
  PluginDeleter d = p.get_deleter();
  return Owned<I>(static_cast<I*>(p.release()), std::move(d));
}

}  // namespace gibbsflock::testing
