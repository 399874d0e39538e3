// The kit's registry and its YAML builders (gibbsflock/testing/make.hpp).
#include "gibbsflock/testing/make.hpp"

#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>

#include "gibbsflock/config.hpp"

namespace gibbsflock::testing {

namespace {
struct KitRegistry {
  std::mutex mu;
  std::optional<std::vector<std::string>> dirs;  // use_plugin_dirs(); none: the usual search path
  std::unique_ptr<Registry> registry;
};
KitRegistry& kit() {
  static KitRegistry* k = new KitRegistry();  // never destroyed: plugins may outlive static destructors
  return *k;
}
}  // namespace

void use_plugin_dirs(std::vector<std::string> dirs) {
  KitRegistry& k = kit();
  std::lock_guard<std::mutex> lock(k.mu);
  if (k.registry && k.dirs != dirs)
    throw std::logic_error("gibbsflock::testing::use_plugin_dirs: the registry is already loaded from other folders");
  k.dirs = std::move(dirs);
}

Registry& plugin_registry() {
  KitRegistry& k = kit();
  std::lock_guard<std::mutex> lock(k.mu);
  if (!k.registry) {
    auto r = std::make_unique<Registry>();
    r->load_directories(k.dirs ? *k.dirs : Registry::default_search_path({}));
    k.registry = std::move(r);
  }
  return *k.registry;
}

Owned<Plugin> make_plugin(const std::string& kind, const std::string& yaml, const SceneInfo& scene) {
  Registry& registry = plugin_registry();
  const ConfigNode node = parse_yaml_string(yaml, "<test>");
  const PluginEntry entry = validate_plugin(node, kind, registry, "test");
  HostBuildContext ctx(registry, scene);
  return ctx.create_plugin(entry);
}

}  // namespace gibbsflock::testing
