// A run names, for every plugin type it used, the library that supplied it: path, SHA-256,
// plugin ABI and build fingerprint, in config.yaml (comments) and metrics.json (`provenance`).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "gibbsflock/metrics.hpp"
#include "gibbsflock/registry.hpp"
#include "gibbsflock/run.hpp"
#include "gibbsflock/scene.hpp"
#include "gibbsflock/sha256.hpp"
#include "support/plugin_test.hpp"

using namespace gibbsflock;
using gibbsflock::testing::read_file;
using gibbsflock::testing::registry;

namespace {
const std::string kScenes = std::string(GIBBSFLOCK_SOURCE_DIR) + "/scenarios";
// Two robots with an inline controller; goal_position is disabled, so it is not built.
const char* kScene = R"(name: prov
time: {dt: 0.05, duration: 0.5}
arena: {min: [0, -3, 0], max: [16, 3, 3]}
obstacles:
  - {type: boxes, boxes: [{center: [8, 0, 1], size: [1, 1, 1]}]}
groups:
  - name: a
    count: 2
    start: [2, 0, 1.5]
    goal: [3, 0, 1.5]
    reference: {type: waypoints, speed: 0.2, points: [[2, 0, 1.5], [3, 0, 1.5]]}
    controller:
      type: apf_heuristic
      energies:
        - {type: goal_velocity, k_rv: 15}
        - {type: inter_robot}
        - {type: goal_position, enabled: false}
)";

std::vector<std::pair<std::string, std::string>> kinds_and_types(const std::vector<PluginProvenance>& p) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& e : p) out.emplace_back(e.kind, e.type);
  return out;
}
}  // namespace

TEST(Provenance, NamesEveryBuiltPluginTypeOnceInKindTypeOrder) {
  const LoadedScene s = load_scene_text(kScene, "scene.yaml", kScenes, {}, registry());
  using KT = std::pair<std::string, std::string>;
  EXPECT_EQ(kinds_and_types(s.plugins),
            (std::vector<KT>{{"controller", "apf_heuristic"}, {"energy", "goal_velocity"}, {"energy", "inter_robot"},
                             {"obstacle", "boxes"}, {"reference", "waypoints"}, {"sensing", "exact"}}));
  for (const PluginProvenance& p : s.plugins) {
    const PluginInfo* info = registry().find(p.kind, p.type);
    ASSERT_NE(info, nullptr);
    EXPECT_EQ(p.library, info->library_path);
    EXPECT_EQ(p.sha256, sha256_file_hex(info->library_path)) << p.type;  // the file's own digest
    EXPECT_EQ(p.abi, GIBBSFLOCK_PLUGIN_ABI_VERSION);
    EXPECT_EQ(p.fingerprint, GIBBSFLOCK_BUILD_FINGERPRINT);
  }
}

TEST(Provenance, ConfigAndMetricsNameTheLibrariesAndReadBack) {
  const LoadedScene s = load_scene_text(kScene, "scene.yaml", kScenes, {}, registry());
  RunOptions o;
  o.out_dir = gibbsflock::testing::temp_dir("prov");
  run_scene(s, registry(), o);
  const PluginInfo* inter = registry().find("energy", "inter_robot");
  ASSERT_NE(inter, nullptr);
  const std::string config = read_file(o.out_dir + "/config.yaml");
  const std::string line = "\n# plugin energy inter_robot: " + inter->library_path + " sha256 " +
                           sha256_file_hex(inter->library_path) + " abi " +
                           std::to_string(GIBBSFLOCK_PLUGIN_ABI_VERSION) + " fingerprint " +
                           GIBBSFLOCK_BUILD_FINGERPRINT + "\n";
  EXPECT_NE(config.find(line), std::string::npos) << config;
  EXPECT_EQ(config.find("# plugin energy goal_position"), std::string::npos);  // the disabled term is not built
  // Comments: config.yaml still loads as the same scene.
  EXPECT_EQ(load_scene(o.out_dir + "/config.yaml", {}, registry()).plugins.size(), s.plugins.size());

  const std::string text = read_file(o.out_dir + "/metrics.json");
  const nlohmann::json m = nlohmann::json::parse(text);
  ASSERT_EQ(m.at("provenance").at("plugins").size(), 6u);
  const nlohmann::json& e = m["provenance"]["plugins"][2];
  EXPECT_EQ(e.at("kind"), "energy");
  EXPECT_EQ(e.at("type"), "inter_robot");
  EXPECT_EQ(e.at("library"), inter->library_path);
  EXPECT_EQ(e.at("sha256"), sha256_file_hex(inter->library_path));
  EXPECT_EQ(e.at("abi"), GIBBSFLOCK_PLUGIN_ABI_VERSION);
  EXPECT_EQ(e.at("fingerprint"), GIBBSFLOCK_BUILD_FINGERPRINT);
  // Read back and written again: the same bytes.
  EXPECT_EQ(to_json(metrics_from_json(text, "metrics.json")), text);
}
