// The `enabled` switch the host declares for every energy entry: a disabled
// term runs exactly as if its entry were not listed (grf_predictive and
// apf_heuristic), the switch is declared once for the kind (shown by
// --describe, written into config.yaml, never tunable), and anything but
// true/false is a configuration error at its file and line.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>

#include "gibbsflock/config.hpp"
#include "gibbsflock/run.hpp"
#include "gibbsflock/scene.hpp"
#include "support/plugin_test.hpp"

using namespace gibbsflock;

namespace {

const std::string kDoors = std::string(GIBBSFLOCK_SOURCE_DIR) + "/scenarios/doors.yaml";

std::string preset_text(const std::string& name) {
  return gibbsflock::testing::read_file(std::string(GIBBSFLOCK_SOURCE_DIR) + "/scenarios/controllers/" + name + ".yaml");
}

// The preset with the energy line of `type` dropped, or given `extra` keys.
std::string edit_energy(const std::string& preset, const std::string& type, const std::string& extra, bool drop) {
  std::istringstream in(preset);
  std::string out, line;
  bool found = false;
  while (std::getline(in, line)) {
    if (line.find("{type: " + type + ",") != std::string::npos) {
      found = true;
      if (drop) continue;
      line.replace(line.find("{type: " + type + ","), type.size() + 8, "{type: " + type + ", " + extra + ",");
    }
    out += line + "\n";
  }
  EXPECT_TRUE(found) << type;
  return out;
}

std::string write(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// doors.yaml for 6 s with every group on the preset file `preset`; the result folder.
std::string run_doors(const std::string& preset, const std::string& dir) {
  SceneOptions o;
  o.controller = "under_test";
  o.preset_files["under_test"] = preset;
  o.overrides.push_back(parse_override("time.duration=6"));
  const LoadedScene scene = load_scene(kDoors, o, gibbsflock::testing::registry());
  RunOptions r;
  r.out_dir = dir;
  r.force = true;
  run_scene(scene, gibbsflock::testing::registry(), r);
  return dir;
}

void expect_disabled_is_absent(const std::string& preset_name, const std::string& energy) {
  const std::string dir = gibbsflock::testing::temp_dir("energy_enabled_" + preset_name);
  const std::string preset = preset_text(preset_name);
  const std::string without = write(dir, "without.yaml", edit_energy(preset, energy, "", true));
  const std::string disabled = write(dir, "disabled.yaml", edit_energy(preset, energy, "enabled: false", false));
  const std::string a = run_doors(without, dir + "/without");
  const std::string b = run_doors(disabled, dir + "/disabled");
  const std::string traj = gibbsflock::testing::read_file(a + "/trajectory.csv");
  ASSERT_FALSE(traj.empty());
  EXPECT_TRUE(traj == gibbsflock::testing::read_file(b + "/trajectory.csv"))
      << preset_name << ": disabling " << energy << " is not the same as leaving it out";
  // And the term matters: with it switched on the run differs.
  const std::string on = write(dir, "on.yaml", edit_energy(preset, energy, "enabled: true", false));
  EXPECT_FALSE(traj == gibbsflock::testing::read_file(run_doors(on, dir + "/on") + "/trajectory.csv"));
  // The effective configuration keeps the switched-off entry, switched off.
  const std::string config = gibbsflock::testing::read_file(b + "/config.yaml");
  EXPECT_NE(config.find("enabled: false"), std::string::npos) << config;
}

TEST(EnergyEnabled, ADisabledTermOfGrfPredictiveIsAsIfNotListed) {
  expect_disabled_is_absent("grf_heuristic", "inter_robot");  // pairwise: also changes which pairs exist
}

TEST(EnergyEnabled, ADisabledTermOfApfHeuristicIsAsIfNotListed) {
  expect_disabled_is_absent("apf_heuristic", "goal_position");
}

TEST(EnergyEnabled, DeclaredOnceForTheKindNotTunable) {
  Registry& reg = gibbsflock::testing::registry();
  for (const std::string& type : reg.types_of("energy")) {
    const PluginInfo* info = reg.find("energy", type);
    ASSERT_NE(info, nullptr);
    ASSERT_FALSE(info->parameters.empty()) << type;
    const ParamSpec& last = info->parameters.back();
    EXPECT_EQ(last.name, "enabled") << type;
    EXPECT_EQ(last.type, ParamType::Bool);
    EXPECT_TRUE(last.default_value.b);
    EXPECT_FALSE(last.tunable);
  }
  for (const char* kind : {"controller", "sampler", "obstacle", "reference", "sensing"})
    EXPECT_TRUE(Registry::kind_parameters(kind).empty()) << kind;
  std::string out;
  ASSERT_EQ(gibbsflock::testing::run_cli("plugins --describe goal_velocity", &out), 0) << out;
  EXPECT_NE(out.find("enabled"), std::string::npos) << out;
}

// A scene whose purple group runs apf_heuristic with `enabled: VALUE` on its
// first energy; the error must name the file and the line of that key.
void expect_config_error(const std::string& value) {
  const std::string dir = gibbsflock::testing::temp_dir("energy_enabled_bad");
  std::string text = gibbsflock::testing::read_file(kDoors);
  const std::string key = "    controller: grf_heuristic\n";
  const size_t at = text.find(key);
  ASSERT_NE(at, std::string::npos);
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
  text.replace(at, key.size(),
               "    controller:\n      type: apf_heuristic\n      energies:\n        - type: goal_position\n"
               "          enabled: " + value + "\n");
  const std::string file = write(dir, "bad_enabled.yaml", text);
  try {
    load_scene(file, SceneOptions{}, gibbsflock::testing::registry());
    FAIL() << "enabled: " << value << " was accepted";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.loc().file, file);
    EXPECT_EQ(e.loc().line, line + 4) << what;
    EXPECT_NE(what.find(file + ":" + std::to_string(line + 4) + ":"), std::string::npos) << what;
    EXPECT_NE(what.find("goal_position.enabled"), std::string::npos) << what;
    EXPECT_NE(what.find("expected true or false"), std::string::npos) << what;
  }
}

TEST(EnergyEnabled, OnlyTrueOrFalse) {
  expect_config_error("1");
  expect_config_error("\"no\"");
}

}  // namespace
