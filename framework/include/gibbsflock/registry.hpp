// The plugin registry: finds plugin libraries, checks their manifest, and
// creates objects by (kind, type).
#pragma once
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "gibbsflock/plugin.hpp"

namespace gibbsflock {

class PluginLoadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct PluginInfo {
  std::string kind;
  std::string type;
  std::string summary;
  std::string library_path;
  std::string sha256;       // of the library file when it was loaded (a run's provenance)
  std::string fingerprint;  // the library's build fingerprint (equal to the host's, or it was refused)
  uint32_t abi_version = 0;
  std::vector<ParamSpec> parameters;  // the plugin's, then its kind's (Registry::kind_parameters)
  const FactoryEntry* entry = nullptr;
  std::shared_ptr<const void> library;  // the dlopen handle, shared by every object
};

class Registry {
 public:
  // Search order: explicit paths (--plugin-path), GIBBSFLOCK_PLUGIN_PATH
  // (colon separated), the plugin folder beside the running executable, the
  // build tree's plugin folder (only when the executable lies in that build
  // tree), the install prefix's. The current directory is never searched implicitly.
  static std::vector<std::string> default_search_path(const std::vector<std::string>& explicit_paths);

  // Loads every libgibbsflock_*.so in the folders, in order. A file name seen
  // in an earlier folder shadows later ones; the same type from two libraries
  // is refused naming both (throws). A library that fails its handshake is
  // recorded in load_failures().
  void load_directories(const std::vector<std::string>& dirs);
  // Loads one library file; throws PluginLoadError with the reason.
  void load_library(const std::string& path);

  // What the host declares for every plugin of a kind, after the plugin's own
  // declarations (an energy's `enabled`); none for most kinds.
  static const std::vector<ParamSpec>& kind_parameters(const std::string& kind);

  const PluginInfo* find(const std::string& kind, const std::string& type) const;
  // Throws ConfigError listing the known types of that kind (and naming the kind a type of
  // another kind has), or PluginLoadError when the library that supplies the type was found
  // but refused (another compiler, ABI version): exit code 3, not "unknown type".
  const PluginInfo& require(const std::string& kind, const std::string& type, const SourceLoc& loc,
                            const std::string& path) const;
  std::vector<const PluginInfo*> all() const;
  std::vector<std::string> types_of(const std::string& kind) const;
  const std::vector<std::string>& searched_directories() const { return searched_; }
  // Libraries found while scanning folders that could not be loaded (path, reason).
  // They do not stop other plugins from loading, but every "unknown type" error lists them.
  const std::vector<std::pair<std::string, std::string>>& load_failures() const { return failures_; }

  // Creates an unconfigured object.
  Owned<Plugin> instantiate(const PluginInfo& info) const;

 private:
  std::map<std::pair<std::string, std::string>, PluginInfo> plugins_;
  std::map<std::string, std::string> loaded_files_;  // file name -> path
  std::vector<std::string> searched_;
  std::vector<std::pair<std::string, std::string>> failures_;
  std::map<std::pair<std::string, std::string>, std::string> refused_;  // (kind, type) -> why its library was refused

  void remember_refused_types(const Manifest& m, const std::string& why);
  std::string refusal_for(const std::string& kind, const std::string& type) const;
};

// The host's build context: creates nested plugins through the registry and
// configures them with their validated parameters.
class HostBuildContext : public BuildContext {
 public:
  HostBuildContext(const Registry& registry, SceneInfo scene) : registry_(registry), scene_(std::move(scene)) {}
  const SceneInfo& scene() const override { return scene_; }
  // For facts known only once every group is read (robot counts, obstacle bounds).
  void set_scene(SceneInfo scene) { scene_ = std::move(scene); }
  // On: every sampler and energy built is wrapped so that each call runs twice and is
  // compared (plugin_checks.hpp; `run --check-plugins`).
  void set_check_plugins(bool on) { check_plugins_ = on; }
  Owned<Plugin> create_plugin(const PluginEntry& entry) const override;
  std::shared_ptr<void> group_shared(const std::string& key,
                                     const std::function<std::shared_ptr<void>()>& make) const override;

 private:
  const Registry& registry_;
  SceneInfo scene_;
  mutable std::map<std::string, std::shared_ptr<void>> shared_;
  bool check_plugins_ = false;
};

}  // namespace gibbsflock
