// gibbsflock validate FILE: checks a scene (builds everything a run would) or a controller preset.
#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "gibbsflock/cli/common.hpp"
#include "gibbsflock/config.hpp"
#include "gibbsflock/registry.hpp"
#include "gibbsflock/simulator.hpp"

namespace gibbsflock::cli {

namespace {

int run_validate(const SceneArgs& a, Registry& registry) {
  const ConfigNode top = load_yaml_file(a.file);
  if (top.is_map() && top.get("type") && !top.get("groups")) {
    if (!a.controller.empty() || !a.sets.empty() || a.seed >= 0)
      throw ConfigError(SourceLoc{a.file, 0, 0}, "", "--controller, --set and --seed apply to scenes, not to a preset");
    validate_plugin(top, "controller", registry, "");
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
