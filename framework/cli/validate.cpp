// gibbsflock validate FILE: checks a scene (builds everything a run would) or a controller preset
// (its declarations, then its configure checks in a small scene).
#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "gibbsflock/cli/common.hpp"
#include "gibbsflock/config.hpp"
#include "gibbsflock/registry.hpp"
#include "gibbsflock/scene.hpp"
#include "gibbsflock/simulator.hpp"

namespace gibbsflock::cli {

namespace {

// A preset's own cross-field checks run in its `configure`, which needs a scene: it is built as
// the controller of a group of two robots in a scene at every host default (dt 0.05 s, the
// paper's robot limits, no obstacles), as a scene naming it would build it.
constexpr const char* kPresetProbeScene = R"(name: preset_check
arena: {min: [0, -3, 0], max: [16, 3, 3]}
groups:
  - name: probe
    count: 2
    start: [1, 0, 1.5]
    jitter: 0
    goal: [3, 0, 1.5]
    reference: {type: waypoints, speed: 0.25, points: [[1, 0, 1.5], [3, 0, 1.5]]}
    controller: preset_under_check
)";

void configure_preset(const std::string& file, Registry& registry) {
  SceneOptions options;
  options.preset_files["preset_under_check"] = file;
  const LoadedScene scene = load_scene_text(kPresetProbeScene, "<the scene validate builds for " + file + ">",
                                            ".", options, registry);
  Simulation sim(scene, registry, 1);
}

int run_validate(const SceneArgs& a, Registry& registry) {
  const ConfigNode top = load_yaml_file(a.file);
  if (top.is_map() && top.get("type") && !top.get("groups")) {
    if (!a.controller.empty() || !a.sets.empty() || a.seed >= 0)
      throw ConfigError(SourceLoc{a.file, 0, 0}, "", "--controller, --set and --seed apply to scenes, not to a preset");
    validate_plugin(top, "controller", registry, "");
    configure_preset(a.file, registry);
    std::cout << "OK " << a.file << " (controller preset)\n";
    return kOk;
  }
  const LoadedScene scene = load_scene(a.file, scene_options(a), registry);
  Simulation sim(scene, registry, 1);  // builds obstacles, references, controllers and checks the start
  std::cout << "OK " << a.file << " (" << sim.robot_count() << " robots, " << sim.groups().size() << " groups, "
            << sim.world().shapes().size() << " static shapes, " << sim.total_steps() << " steps)\n";
  return kOk;
}

}  // namespace

Command validate_command() {
  return options_command<SceneArgs>(
      "validate", "check a scene (or a controller preset) without running it", kOrderValidate,
      [](CLI::App& cmd, SceneArgs& a) { add_scene_args(&cmd, a); },
      [](const SceneArgs& a, Context& ctx) { return run_validate(a, ctx.registry); });
}

}  // namespace gibbsflock::cli
