// The tuned preset files of `gibbsflock tune` and what tuning.json says about them
// (which group runs which preset; whether every group started from one default).
#include <filesystem>

#include "gibbsflock/config.hpp"
#include "gibbsflock/run.hpp"
#include "gibbsflock/tuning/report.hpp"
#include "tune_internal.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace gibbsflock::tuning {

namespace {

std::string preset_header(const TunedPresetInput& in) {
  const fs::path out(in.opt.out);
  const SearchSpace& space = in.setup.space;
  std::string header = "# " + in.base_name + " tuned by `gibbsflock tune` on " + in.scene_name + " (training seeds " +
                       seeds_compact(in.seeds) + "; " + in.opt.out + "/tuning.json, report.md).\n";
  header += "# Use: GIBBSFLOCK_PRESET_PATH=" + (out / "controllers").string() + " gibbsflock run " + in.opt.scene +
            " --controller " + in.tuned_name + "\n";
  for (size_t i = 0; i < space.size(); ++i)
    header += "# " + space.dims[i].path + ": " + format_double(space.dims[i].start) + " -> " +
              space.dims[i].format(space.to_physical(in.best_u)[i]) + "\n";
  return header;
}

// Did every group start from the preset `base_name`? Not when the tune ran the scene's own
// controllers (no --controller, no `preset:` in the space) and the groups' controllers differ, nor
// when a --set gave a group another controller: then no single default exists to set beside the
// tuned preset, and compare --tuned refuses.
bool default_is_uniform(const TunedPresetInput& in) {
  bool set_replaces_controller = false;  // e.g. --set groups.orange.controller=olfati_saber
  for (const auto& ov : in.setup.base.overrides) {
    const std::string& p = ov.path;
    const auto a = p.find('.'), b = a == std::string::npos ? a : p.find('.', a + 1);
    if (p.compare(0, a, "groups") == 0 && b != std::string::npos && p.substr(b + 1) == "controller") set_replaces_controller = true;
  }
  if (set_replaces_controller) return false;
  if (!in.controller.empty()) return true;
  try {
    SceneOptions ob = in.setup.base;
    ob.controller = in.base_name;
    const LoadedScene plain = load_scene(in.opt.scene, ob, in.registry);
    const ConfigNode* pg = plain.tree.get("groups");
    const ConfigNode* sg = in.scene.tree.get("groups");
    bool uniform = pg && sg && pg->is_seq() && sg->is_seq() && pg->items.size() == sg->items.size();
    for (size_t gi = 0; uniform && gi < sg->items.size(); ++gi) {
      const ConfigNode* a = sg->items[gi].get("controller");
      const ConfigNode* b = pg->items[gi].get("controller");
      uniform = a && b && emit_config_yaml(*a) == emit_config_yaml(*b);
    }
    return uniform;
  } catch (const ConfigError&) {
    return false;  // base_name is no preset (inline controllers)
  }
}

}  // namespace

void write_tuned_presets(const TunedPresetInput& in, json& preset) {
  SceneOptions tuned_opts = in.setup.base;
  for (const auto& ov : in.setup.space.overrides(in.best_u)) tuned_opts.overrides.push_back(ov);
  const LoadedScene tuned_scene = load_scene(in.opt.scene, tuned_opts, in.registry);
  const ConfigNode* groups = tuned_scene.tree.get("groups");
  std::vector<std::pair<std::string, std::string>> presets;  // (file name, yaml)
  const std::string header = preset_header(in);
  const std::string& tuned_name = in.tuned_name;
  json group_presets = json::array();  // which tuned preset each group runs (compare --tuned reads it)
  if (groups && groups->is_seq() && !groups->items.empty()) {
    std::string first;
    for (size_t gi = 0; gi < groups->items.size(); ++gi) {
      const ConfigNode* c = groups->items[gi].get("controller");
      if (!c) continue;
      validate_plugin(*c, "controller", in.registry, "controller");
      const std::string yaml = emit_config_yaml(*c);
      const ConfigNode* n = groups->items[gi].get("name");
      const std::string g = n && n->is_scalar() ? n->scalar : std::to_string(gi);
      if (gi == 0) {
        first = yaml;
        presets.emplace_back(tuned_name + ".yaml", header + yaml);
        group_presets.push_back({{"group", g}, {"preset", tuned_name}});
      } else if (yaml != first) {
        presets.emplace_back(tuned_name + "_" + g + ".yaml", header + "# (group " + g + ": differs from the first group)\n" + yaml);
        group_presets.push_back({{"group", g}, {"preset", tuned_name + "_" + g}});
      } else {
        group_presets.push_back({{"group", g}, {"preset", tuned_name}});
      }
    }
  }
  const fs::path out(in.opt.out);
  std::error_code ec;
  fs::create_directories(out / "controllers", ec);
  for (const auto& [file, yaml] : presets) write_file_atomic((out / "controllers" / file).string(), yaml);
  if (presets.size() > 1) preset["per_group"] = true;
  preset["groups"] = group_presets;
  preset["default_uniform"] = default_is_uniform(in);
}

}  // namespace gibbsflock::tuning
