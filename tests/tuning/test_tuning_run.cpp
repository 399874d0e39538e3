// `gibbsflock tune` end to end on short runs: a small real tune ends no worse
// than its start, the same inputs give the same history, a resume re-uses the
// recorded evaluations and reproduces the uninterrupted run, the preset loads,
// and `compare --tuned` puts default and tuned side by side.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/plugin_test.hpp"

namespace fs = std::filesystem;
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

}  // namespace

TEST(TuningRun, ShortTuneEndsNoWorseThanItsStartAndWritesEverything) {
  const fs::path dir = fs::path(temp_dir("tune_short")) / "grf";
  std::string out;
  ASSERT_EQ(run_cli("tune " + kShort + " --holdout 11-12 --budget 10 --out " + dir.string(), &out), 0) << out;
  const json doc = read_json(dir / "tuning.json");
  ASSERT_EQ(doc["evaluations"].size(), 10u);
  EXPECT_TRUE(doc["complete"].get<bool>());
  const double start = doc["evaluations"][0]["objective"].get<double>();
  EXPECT_EQ(doc["evaluations"][0]["stage"], "start");
  EXPECT_LE(doc["best"]["objective"].get<double>(), start);
  // Every evaluation carries its parameters and per-seed metrics.
  for (const auto& e : doc["evaluations"]) {
    EXPECT_EQ(e["params"].size(), 9u);
    ASSERT_EQ(e["seeds"].size(), 2u);
    EXPECT_TRUE(e["seeds"][0]["metrics"].contains("r_dev"));
  }
  EXPECT_EQ(doc["holdout"]["seeds"].size(), 2u);
  EXPECT_TRUE(fs::exists(dir / "report.md"));
  EXPECT_TRUE(fs::exists(dir / "holdout" / "tuned" / "seed11" / "metrics.json"));
  EXPECT_FALSE(fs::exists(dir / "work"));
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

  // compare --tuned: default and tuned side by side.
  const fs::path cmp = dir.parent_path() / "cmp";
  ASSERT_EQ(run_cli("compare " + kDoors + " --set time.duration=10 --tuned " + dir.string() + " --seeds 1 --quiet --no-figures --out " +
                        cmp.string(),
                    &out),
            0)
      << out;
  const json c = read_json(cmp / "comparison.json");
  EXPECT_EQ(c["controllers"], json({"grf_heuristic", "grf_heuristic_tuned"}));

  // An existing folder is refused without --resume or --force.
  EXPECT_EQ(run_cli("tune " + kShort + " --holdout none --budget 10 --out " + dir.string(), &out), 5) << out;
  EXPECT_NE(out.find("--resume"), std::string::npos);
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
