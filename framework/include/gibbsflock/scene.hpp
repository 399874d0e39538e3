// A scene: the YAML file, its presets and overrides, validated against the
// host's scene schema and the plugins' declarations.
#pragma once
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "gibbsflock/config.hpp"
#include "gibbsflock/params.hpp"
#include "gibbsflock/provenance.hpp"

namespace gibbsflock {

class Registry;

struct SceneOptions {
  std::string controller;               // --controller PRESET: replaces every group's controller
  std::vector<Override> overrides;      // --set, applied in order after presets
  std::optional<uint64_t> seed;         // --seed
  bool allow_libraries = true;          // honour `library:` keys (off for untrusted input, e.g. fuzzing)
  // Preset name -> file, looked up before the preset folders (compare --tuned: two tunes of
  // one controller each name their own `<controller>_tuned.yaml` under a distinct name).
  std::map<std::string, std::string> preset_files;
  // Group name -> preset for that group instead of `controller` (a tune's per-group presets).
  std::map<std::string, std::string> group_controllers;
};

// The host's own declarations: top-level keys and group records.
const std::vector<ParamSpec>& scene_schema();

struct LoadedScene {
  std::string file;     // the scene file as given
  std::string dir;      // its folder
  ConfigNode tree;      // after presets and overrides
  Params params;        // validated, defaults filled in
  std::vector<std::string> presets_used;  // preset files that were substituted
  std::vector<PluginProvenance> plugins;  // the plugin types it names and their libraries
};

// Finds a controller preset: `controllers/NAME.yaml` beside the scene, then
// GIBBSFLOCK_PRESET_PATH, then the shipped presets. Empty if not found.
std::string find_preset(const std::string& name, const std::string& scene_dir);
std::vector<std::string> known_presets(const std::string& scene_dir);

// Loads, substitutes presets, applies overrides, loads `library:` plugins into
// the registry, validates, and runs the host's cross-field checks. Throws ConfigError.
LoadedScene load_scene(const std::string& file, const SceneOptions& options, Registry& registry);
LoadedScene load_scene_text(const std::string& text, const std::string& origin, const std::string& dir,
                            const SceneOptions& options, Registry& registry);

// The effective configuration as YAML (every default written out).
std::string effective_config_yaml(const LoadedScene& scene);

}  // namespace gibbsflock
