// `gibbsflock tune` end to end on short runs: the preset a small real tune writes,
// re-run independently by `compare --tuned` on the training seeds, scores the best
// objective the tune reported and no worse than its start (strictly better from a
// colliding start); the same inputs give the same history, a resume re-uses the
// recorded evaluations and reproduces the uninterrupted run, the preset loads, and
// `compare --tuned` tells two tunes of one controller apart and runs per-group presets.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "gibbsflock/scene.hpp"
#include "gibbsflock/tuning/objective.hpp"
#include "support/plugin_test.hpp"

namespace fs = std::filesystem;
using gibbsflock::testing::read_file;
using gibbsflock::testing::run_cli;
using gibbsflock::testing::temp_dir;
using nlohmann::json;

namespace {

const std::string kSrc = GIBBSFLOCK_SOURCE_DIR;
const std::string kDoors = kSrc + "/scenarios/doors.yaml";
// Short doors runs (20 s of the 80 s), two training seeds.
const std::string kShort = kDoors + " --space grf_heuristic --set time.duration=20 --seeds 1-2 --threads 2 --quiet --no-figures";

json read_json(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return json::parse(ss.str());
}

// (u, objective) of every evaluation: the tuning history.
std::vector<std::pair<std::vector<double>, double>> history(const fs::path& dir) {
  std::vector<std::pair<std::vector<double>, double>> h;
  const json doc = read_json(dir / "tuning.json");
  for (const auto& e : doc["evaluations"])
    h.emplace_back(e["u"].get<std::vector<double>>(), e["objective"].get<double>());
  return h;
}

// The default objective of `label`'s runs in a comparison folder over `seeds`, computed here from
// their metrics.json (independently of the tuner), for doors with the --set overrides `sets`.
double objective_of(const fs::path& cmp, const std::string& label, const std::vector<int>& seeds,
                    const std::vector<std::string>& sets) {
  namespace gt = gibbsflock::tuning;
  gibbsflock::SceneOptions o;
  for (const auto& s : sets) o.overrides.push_back(gibbsflock::parse_override(s));
  const gt::SceneFacts facts = gt::scene_facts(gibbsflock::load_scene(kDoors, o, gibbsflock::testing::registry()));
  const gt::Objective objective = gt::parse_objective_file(kSrc + "/tuning/objectives/default.yaml");
  std::vector<gt::MetricValues> runs;
  for (int seed : seeds) {
    const std::string text = read_file((cmp / label / ("seed" + std::to_string(seed)) / "metrics.json").string());
    EXPECT_FALSE(text.empty()) << label << " seed " << seed;
    runs.push_back(gt::extract_metrics(gibbsflock::metrics_from_json(text, label), facts));
  }
  return gt::score(objective, runs).objective;
}

// Equal within 1e-9 relative.
void expect_same_objective(double recomputed, double reported, const std::string& what) {
  EXPECT_NEAR(recomputed, reported, 1e-9 * std::max(1.0, std::abs(reported))) << what;
}

// A group's controller parameter as a run's config.yaml recorded it.
double config_value(const fs::path& run, size_t group, const std::string& key) {
  return YAML::LoadFile((run / "config.yaml").string())["groups"][group]["controller"][key].as<double>();
}

}  // namespace

TEST(TuningRun, ShortTuneWritesAPresetThatReproducesItsBestAndWritesEverything) {
  const fs::path dir = fs::path(temp_dir("tune_short")) / "grf";
  std::string out;
  ASSERT_EQ(run_cli("tune " + kShort + " --holdout 11-12 --budget 10 --out " + dir.string(), &out), 0) << out;
  const json doc = read_json(dir / "tuning.json");
  ASSERT_EQ(doc["evaluations"].size(), 10u);
  EXPECT_TRUE(doc["complete"].get<bool>());
  const double start = doc["evaluations"][0]["objective"].get<double>();
  const double best = doc["best"]["objective"].get<double>();
  EXPECT_EQ(doc["evaluations"][0]["stage"], "start");
  // Every evaluation carries its parameters and per-seed metrics.
  for (const auto& e : doc["evaluations"]) {
    EXPECT_EQ(e["params"].size(), 9u);
    ASSERT_EQ(e["seeds"].size(), 2u);
    EXPECT_TRUE(e["seeds"][0]["metrics"].contains("r_dev"));
  }
  EXPECT_EQ(doc["holdout"]["seeds"].size(), 2u);
  EXPECT_TRUE(fs::exists(dir / "report.md"));
  EXPECT_TRUE(fs::exists(dir / "holdout" / "tuned" / "seed11" / "metrics.json"));
  // The evaluations ran with no sink: the folder holds the tune's own outputs and the held-out runs only.
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    EXPECT_TRUE(name == "tuning.json" || name == "report.md" || name == "fig_convergence.png" || name == "controllers" ||
                name == "holdout")
        << name;
  }
  std::ifstream rep(dir / "report.md");
  std::stringstream rs;
  rs << rep.rdbuf();
  EXPECT_NE(rs.str().find("tuned (held-out)"), std::string::npos);
  EXPECT_NE(rs.str().find("GIBBSFLOCK_PRESET_PATH="), std::string::npos);

  // The preset is found by name through GIBBSFLOCK_PRESET_PATH and validates in the scene.
  const fs::path preset = dir / "controllers" / "grf_heuristic_tuned.yaml";
  ASSERT_TRUE(fs::exists(preset));
  setenv("GIBBSFLOCK_PRESET_PATH", (dir / "controllers").c_str(), 1);
  EXPECT_EQ(run_cli("validate " + kDoors + " --controller grf_heuristic_tuned", &out), 0) << out;
  unsetenv("GIBBSFLOCK_PRESET_PATH");

  // compare --tuned: default and tuned side by side. Re-run that way on the training seeds, the
  // written preset scores exactly the best objective the tune reported, the default scores the
  // start's, and the tuned one is no worse than the default.
  const fs::path cmp = dir.parent_path() / "cmp";
  ASSERT_EQ(run_cli("compare " + kDoors + " --set time.duration=20 --tuned " + dir.string() +
                        " --seeds 1-2 --threads 2 --quiet --no-figures --out " + cmp.string(),
                    &out),
            0)
      << out;
  const json c = read_json(cmp / "comparison.json");
  EXPECT_EQ(c["controllers"], json({"grf_heuristic", "grf_heuristic_tuned"}));
  const double tuned_again = objective_of(cmp, "grf_heuristic_tuned", {1, 2}, {"time.duration=20"});
  const double default_again = objective_of(cmp, "grf_heuristic", {1, 2}, {"time.duration=20"});
  expect_same_objective(tuned_again, best, "the tuned preset re-run vs the tune's best");
  expect_same_objective(default_again, start, "the default re-run vs the tune's start");
  EXPECT_LE(tuned_again, default_again);

  // An existing folder is refused without --resume or --force.
  EXPECT_EQ(run_cli("tune " + kShort + " --holdout none --budget 10 --out " + dir.string(), &out), 5) << out;
  EXPECT_NE(out.find("--resume"), std::string::npos);
}

// Vasarhelyi's paper gains collide on doors (objective >= 2): a 30-evaluation tune must find a
// collision-free point, and its preset, re-run by compare on the training seeds, must score it.
TEST(TuningRun, TuneFromACollidingStartEndsCollisionFreeAndItsPresetScoresTheBest) {
  const fs::path dir = fs::path(temp_dir("tune_colliding")) / "va";
  std::string out;
  ASSERT_EQ(run_cli("tune " + kDoors + " --space vasarhelyi --seeds 1-2 --holdout none --budget 30 --threads 2 --quiet"
                    " --no-figures --out " + dir.string(),
                    &out),
            0)
      << out;
  const json doc = read_json(dir / "tuning.json");
  const double start = doc["evaluations"][0]["objective"].get<double>();
  const double best = doc["best"]["objective"].get<double>();
  EXPECT_TRUE(doc["evaluations"][0]["collided"].get<bool>());
  EXPECT_GE(start, 2.0);
  EXPECT_LT(best, 1.0);  // collision-free, so strictly better than the start
  const fs::path cmp = dir.parent_path() / "cmp";
  ASSERT_EQ(run_cli("compare " + kDoors + " --tuned " + dir.string() + " --seeds 1-2 --threads 2 --quiet --no-figures --out " +
                        cmp.string(),
                    &out),
            0)
      << out;
  expect_same_objective(objective_of(cmp, "vasarhelyi_tuned", {1, 2}, {}), best, "the tuned preset re-run vs the tune's best");
  expect_same_objective(objective_of(cmp, "vasarhelyi", {1, 2}, {}), start, "the default re-run vs the tune's start");
}

// Two tunes of one controller get two columns (labelled by their folders), each running its own
// preset; a tune whose groups got different values runs each group's preset; a tune whose groups
// started from different controllers is refused.
TEST(TuningRun, CompareTunedTellsTunesOfOneControllerApartAndRunsPerGroupPresets) {
  const fs::path root = temp_dir("tune_compare");
  std::string out;
  // Budget 1: only the start, clamped into the bounds, so the tuned k_track is known.
  const std::string tune = "tune " + kDoors + " --set time.duration=5 --seeds 1 --holdout none --budget 1 --quiet --no-figures";
  auto space = [&](const std::string& name, const std::string& params) {
    std::ofstream(root / name) << "preset: vasarhelyi\nparameters:\n" << params;
    return (root / name).string();
  };
  const std::string low = space("low.yaml", "  - {path: groups.*.controller.k_track, lower: 0.1, upper: 0.3}\n");
  const std::string high = space("high.yaml", "  - {path: groups.*.controller.k_track, lower: 1, upper: 3}\n");
  ASSERT_EQ(run_cli(tune + " --space " + low + " --out " + (root / "a").string(), &out), 0) << out;
  ASSERT_EQ(run_cli(tune + " --space " + high + " --out " + (root / "b").string(), &out), 0) << out;
  const fs::path cmp = root / "cmp";
  ASSERT_EQ(run_cli("compare " + kDoors + " --set time.duration=5 --tuned " + (root / "a").string() + "," + (root / "b").string() +
                        " --seeds 1 --quiet --no-figures --out " + cmp.string(),
                    &out),
            0)
      << out;
  EXPECT_EQ(read_json(cmp / "comparison.json")["controllers"], json({"vasarhelyi", "vasarhelyi_tuned_a", "vasarhelyi_tuned_b"}));
  EXPECT_DOUBLE_EQ(config_value(cmp / "vasarhelyi" / "seed1", 0, "k_track"), 0.5);
  EXPECT_DOUBLE_EQ(config_value(cmp / "vasarhelyi_tuned_a" / "seed1", 0, "k_track"), 0.3);
  EXPECT_DOUBLE_EQ(config_value(cmp / "vasarhelyi_tuned_b" / "seed1", 0, "k_track"), 1.0);

  // Per group: purple's k_track ends at 0.3, orange's at 1; each group runs its own preset.
  const std::string split = space("split.yaml", "  - {path: groups.purple.controller.k_track, lower: 0.1, upper: 0.3}\n"
                                                "  - {path: groups.orange.controller.k_track, lower: 1, upper: 3}\n");
  ASSERT_EQ(run_cli(tune + " --space " + split + " --out " + (root / "g").string(), &out), 0) << out;
  const json g = read_json(root / "g" / "tuning.json");
  EXPECT_TRUE(g["preset"]["per_group"].get<bool>());
  EXPECT_EQ(g["preset"]["groups"][1]["preset"], "vasarhelyi_tuned_orange");
  const fs::path cmp_g = root / "cmp_g";
  ASSERT_EQ(run_cli("compare " + kDoors + " --set time.duration=5 --tuned " + (root / "g").string() +
                        " --seeds 1 --quiet --no-figures --out " + cmp_g.string(),
                    &out),
            0)
      << out;
  EXPECT_DOUBLE_EQ(config_value(cmp_g / "vasarhelyi_tuned" / "seed1", 0, "k_track"), 0.3);
  EXPECT_DOUBLE_EQ(config_value(cmp_g / "vasarhelyi_tuned" / "seed1", 1, "k_track"), 1.0);
  EXPECT_DOUBLE_EQ(config_value(cmp_g / "vasarhelyi" / "seed1", 1, "k_track"), 0.5);

  // Groups that started from different controllers: there is no single default to compare with.
  const std::string purple = space("purple.yaml", "  - {path: groups.purple.controller.k_track, lower: 0.1, upper: 0.3}\n");
  ASSERT_EQ(run_cli(tune + " --space " + purple + " --set groups.orange.controller=olfati_saber --out " + (root / "m").string(), &out), 0)
      << out;
  EXPECT_EQ(run_cli("compare " + kDoors + " --set time.duration=5 --tuned " + (root / "m").string() +
                        " --seeds 1 --quiet --no-figures --out " + (root / "cmp_m").string(),
                    &out),
            2);
  EXPECT_NE(out.find("did not all start from one controller"), std::string::npos) << out;
}

TEST(TuningRun, SameInputsSameHistoryAndResumeReproducesIt) {
  const fs::path root = temp_dir("tune_determinism");
  std::string out;
  const std::string common = "tune " + kShort + " --holdout none --tuner-seed 3 ";
  ASSERT_EQ(run_cli(common + "--budget 12 --out " + (root / "a").string(), &out), 0) << out;
  ASSERT_EQ(run_cli(common + "--budget 12 --out " + (root / "b").string(), &out), 0) << out;
  EXPECT_EQ(history(root / "a"), history(root / "b"));
  // A different tuner seed takes another path.
  ASSERT_EQ(run_cli("tune " + kShort + " --holdout none --tuner-seed 4 --budget 12 --out " + (root / "d").string(), &out), 0);
  EXPECT_NE(history(root / "a"), history(root / "d"));

  // Interrupted after 7 evaluations (tuning.json is saved along the way): the same command with --resume
  // re-uses the 7 recorded evaluations and ends with the history of the uninterrupted run.
  fs::create_directories(root / "c");
  json partial = read_json(root / "a" / "tuning.json");
  partial["evaluations"].erase(partial["evaluations"].begin() + 7, partial["evaluations"].end());
  partial["complete"] = false;
  std::ofstream(root / "c" / "tuning.json") << partial.dump(1);
  ASSERT_EQ(run_cli(common + "--budget 12 --resume --out " + (root / "c").string(), &out), 0) << out;
  EXPECT_EQ(history(root / "c"), history(root / "a"));
  std::ifstream rep(root / "c" / "report.md");
  std::stringstream rs;
  rs << rep.rdbuf();
  EXPECT_NE(rs.str().find("5 simulated now, 7 re-used from tuning.json"), std::string::npos) << rs.str().substr(0, 1200);
  // A larger budget continues a finished run: every evaluation asked for again is re-used.
  ASSERT_EQ(run_cli(common + "--budget 16 --resume --out " + (root / "c").string(), &out), 0) << out;
  const auto longer = history(root / "c");
  ASSERT_EQ(longer.size(), 16u);
  EXPECT_EQ(longer[0], history(root / "a")[0]);

  // A resume with other inputs is refused, naming what differs.
  EXPECT_EQ(run_cli("tune " + kDoors + " --space grf_heuristic --set time.duration=20 --seeds 1-3 --threads 2 --quiet"
                    " --no-figures --holdout none --tuner-seed 3 --budget 12 --resume --out " + (root / "c").string(),
                    &out),
            2);
  EXPECT_NE(out.find("settings.seeds"), std::string::npos) << out;
}

TEST(TuningRun, CeresBackendOnAShortRun) {
  const fs::path dir = fs::path(temp_dir("tune_ceres")) / "ceres";
  const fs::path space = dir.parent_path() / "space.yaml";
  std::ofstream(space) << "preset: grf_heuristic\nparameters:\n"
                          "  - {path: groups.*.controller.energies.inter_robot.k_a, lower: 2, upper: 60, scale: log}\n"
                          "  - {path: groups.*.controller.energies.goal_velocity.k_rv, lower: 3, upper: 75, scale: log}\n";
  std::string out;
  ASSERT_EQ(run_cli("tune " + kDoors + " --space " + space.string() +
                        " --set time.duration=20 --seeds 1-2 --threads 2 --quiet --no-figures --holdout none --backend ceres"
                        " --budget 20 --out " + dir.string(),
                    &out),
            0)
      << out;
  const json doc = read_json(dir / "tuning.json");
  EXPECT_LE(doc["evaluations"].size(), 20u);
  EXPECT_GE(doc["evaluations"].size(), 6u);  // the start, one Jacobian (2d + 1 = 5 points) and more
  EXPECT_LE(doc["best"]["objective"].get<double>(), doc["evaluations"][0]["objective"].get<double>());
  EXPECT_EQ(doc["evaluations"][1]["stage"], "ceres");
}

TEST(TuningRun, BadInputsAreReportedWithTheirLine) {
  const fs::path root = temp_dir("tune_bad");
  const fs::path space = root / "bad_space.yaml";
  std::ofstream(space) << "parameters:\n  - {path: groups.*.controller.energies.inter_robot.k_a, lower: 1, upper: 5}\n"
                          "  - {path: groups.*.controller.energies.inter_robot.k_avv, lower: 1, upper: 5}\n";
  std::string out;
  EXPECT_EQ(run_cli("tune " + kDoors + " --space " + space.string() + " --budget 3 --out " + (root / "x").string(), &out), 2);
  EXPECT_NE(out.find("bad_space.yaml:3:"), std::string::npos) << out;
  EXPECT_NE(out.find("did you mean 'k_av'"), std::string::npos) << out;
  const fs::path obj = root / "bad_objective.yaml";
  std::ofstream(obj) << "mode: product\nterms:\n  - {metric: r_dev, good: 0.2, bad: 0.6}\n  - {metric: u_avg, good: 0.4, bad: 0.1}\n";
  EXPECT_EQ(run_cli("tune " + kDoors + " --space grf_heuristic --objective " + obj.string() + " --budget 3 --out " +
                        (root / "y").string(),
                    &out),
            2);
  EXPECT_NE(out.find("bad_objective.yaml:4:"), std::string::npos) << out;
  EXPECT_EQ(run_cli("tune " + kDoors + " --space grf_heuristic --backend nlopt:LD_MMA --budget 3 --out " + (root / "z").string(), &out), 2);
  EXPECT_NE(out.find("needs gradients"), std::string::npos) << out;
  EXPECT_EQ(run_cli("tune " + kDoors + " --space grf_heuristic --seeds 1-4 --holdout 3-6 --budget 3 --out " + (root / "w").string(), &out), 2);
  EXPECT_NE(out.find("both a training and a held-out seed"), std::string::npos) << out;
}
