// Plugins built from inline YAML through the real registry, validation and
// configure, as a run builds them: `make<Energy>("{type: my_term, k: 2}")`.
// Part of gibbsflock::testing (testing/README.md); a project's tests get it
// with gibbsflock_add_plugin_test (docs/plugins.md, "Testing a plugin").
#pragma once
#include <string>
#include <vector>

#include "gibbsflock/plugin.hpp"
#include "gibbsflock/registry.hpp"
#include "gibbsflock/testing/builders.hpp"  // default_scene()

namespace gibbsflock::testing {

// The registry the builders below use, loaded on first use: exactly the folders given
// to use_plugin_dirs(), else the usual search path (Registry::default_search_path:
// GIBBSFLOCK_PLUGIN_PATH, which gibbsflock_add_plugin_test sets to the project's
// plugin folders and the installed gibbsflock's, then the defaults).
Registry& plugin_registry();
// Loads exactly `dirs` instead; call it before the first use of plugin_registry()
// (a later call with other folders throws std::logic_error).
void use_plugin_dirs(std::vector<std::string> dirs);

// Builds a plugin entry of `kind` from inline YAML, validated against the plugin's
// declaration, and configures it with `scene` (nested plugins from plugin_registry()).
// Throws ConfigError as a scene would (a YAML path and a line in "<test>").
Owned<Plugin> make_plugin(const std::string& kind, const std::string& yaml, const SceneInfo& scene = default_scene());

template <class I>
Owned<I> make(const std::string& yaml, const SceneInfo& scene = default_scene()) {
  Owned<Plugin> p = make_plugin(I::kKind, yaml, scene);
  PluginDeleter d = p.get_deleter();
  return Owned<I>(static_cast<I*>(p.release()), std::move(d));
}

}  // namespace gibbsflock::testing
