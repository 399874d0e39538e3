// Search spaces and objectives: resolution against the plugins' declarations,
// errors with their line, the metrics, and the collision rule of the objective.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "gibbsflock/run.hpp"
#include "gibbsflock/scene.hpp"
#include "gibbsflock/tuning/objective.hpp"
#include "gibbsflock/tuning/space.hpp"
#include "gibbsflock/tuning/tune.hpp"
#include "support/plugin_test.hpp"

using namespace gibbsflock;
using namespace gibbsflock::tuning;

namespace {

Registry& reg() { return gibbsflock::testing::registry(); }

const std::string kDoors = std::string(GIBBSFLOCK_SOURCE_DIR) + "/scenarios/doors.yaml";

LoadedScene doors(const std::string& controller = "") {
  SceneOptions o;
  o.controller = controller;
  return load_scene(kDoors, o, reg());
}

// The ConfigError of resolving `text` against doors (with `controller`).
ConfigError space_error(const std::string& text, const std::string& controller = "") {
  try {
    resolve_space(parse_space_text(text, "space.yaml"), doors(controller), reg());
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return ConfigError(SourceLoc{}, "", "");
}

ConfigError objective_error(const std::string& text) {
  try {
    parse_objective_text(text, "objective.yaml");
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return ConfigError(SourceLoc{}, "", "");
}

#define EXPECT_MESSAGE(err, at_line, text)                                        \
  do {                                                                            \
    const ConfigError e_ = (err);                                                 \
    EXPECT_EQ(e_.loc().line, (at_line)) << e_.what();                             \
    EXPECT_NE(std::string(e_.what()).find(text), std::string::npos) << e_.what(); \
  } while (0)

}  // namespace

TEST(TuningSpace, ResolvesPathsThroughPluginDeclarations) {
  const auto s = resolve_space(parse_space_text(R"(
parameters:
  - {path: groups.*.controller.energies.inter_robot.k_a, lower: 2, upper: 60, scale: log}
  - {path: groups.*.controller.sampler.k_u, lower: 0.05, upper: 0.5}
  - {path: groups.purple.controller.energies.inter_robot.k_t}
)", "s.yaml"), doors(), reg());
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s.dims[0].start, 12.0);
  EXPECT_TRUE(s.dims[0].log);
  EXPECT_EQ(s.dims[1].start, 0.2);
  // k_t declared (0, 2]: the bounds default to the declaration, the open end moved inside by 0.1 % of the range.
  EXPECT_NEAR(s.dims[2].lower, 0.002, 1e-15);
  EXPECT_EQ(s.dims[2].upper, 2.0);
  EXPECT_EQ(s.dims[2].start, 2.0);
  EXPECT_TRUE(s.start_is_scene());
  // The unit cube maps back onto the bounds, log where asked, and the start exactly.
  EXPECT_NEAR(s.dims[0].from_unit(0.0), 2.0, 1e-12);
  EXPECT_NEAR(s.dims[0].from_unit(1.0), 60.0, 1e-9);
  EXPECT_NEAR(s.dims[0].from_unit(0.5), std::sqrt(2.0 * 60.0), 1e-9);
  EXPECT_EQ(s.to_physical(s.start_unit())[0], 12.0);
  const auto o = s.overrides({1.0, 0.5, 0.25});
  EXPECT_EQ(o[0].path, "groups.*.controller.energies.inter_robot.k_a");
  EXPECT_EQ(o[2].value, "0.5015");  // 0.002 + 0.25 * 1.998
}

TEST(TuningSpace, ShippedSpacesResolveAgainstTheirPresets) {
  for (const std::string name : {"grf_heuristic", "olfati_saber", "vasarhelyi"}) {
    const std::string file = find_tuning_file("spaces", name);
    ASSERT_FALSE(file.empty()) << name;
    const SpaceFile f = parse_space_file(file);
    EXPECT_EQ(f.preset, name);
    const auto s = resolve_space(f, doors(f.preset), reg());
    EXPECT_GE(s.size(), 8u) << name;
    EXPECT_TRUE(s.start_is_scene()) << name << ": the preset's values must lie inside the space";
  }
  EXPECT_FALSE(find_tuning_file("objectives", "default").empty());
}

TEST(TuningSpace, ErrorsNameTheLine) {
  EXPECT_MESSAGE(space_error("parameters:\n  - {path: groups.*.controller.energies.inter_robot.k_aa, lower: 1, upper: 2}\n"),
                 2, "did you mean 'k_a'");
  EXPECT_MESSAGE(space_error("parameters:\n  - {path: groups.*.controller.energies.repulsion.k_or, lower: 1, upper: 2}\n"),
                 2, "no element named 'repulsion'");
  EXPECT_MESSAGE(space_error("parameters:\n  - {path: groups.*.controller.energies.inter_robot.k_a, lower: 1, upper: 2}\n"
                             "  - {path: groups.*.controller.energies.inter_robot.k_av}\n"),
                 3, "no `lower:` given and the declared bounds (0, inf) of 'k_av' are open at the lower end");
  EXPECT_MESSAGE(space_error("parameters:\n  - path: groups.*.controller.energies.inter_robot.k_a\n    lower: -1\n    upper: 5\n"),
                 3, "outside the declared bounds");
  EXPECT_MESSAGE(space_error("parameters:\n  - {path: groups.*.controller.sampler.k_u, lower: 0.1, upper: 1.5}\n"), 2,
                 "upper 1.5 is outside the declared bounds (0, 1] of 'k_u'");
  EXPECT_MESSAGE(space_error("parameters:\n  - {path: groups.*.controller.sampler.k_u, lower: 0.5, upper: 0.1}\n"), 2,
                 "must exceed lower");
  EXPECT_MESSAGE(space_error("parameters:\n  - {path: groups.*.controller.energies.inter_robot.k_t, lower: 0, upper: 2}\n"), 2,
                 "lower 0.0 is outside the declared bounds (0, 2] of 'k_t'");
  EXPECT_MESSAGE(space_error("parameters:\n  - {path: groups.*.controller.r0_frict, upper: 0.5, scale: log}\n", "vasarhelyi"), 2,
                 "log needs lower > 0");
  EXPECT_MESSAGE(space_error("parameters:\n  - {path: groups.*.controller.sampler.k_theta, lower: 4, upper: 24}\n"), 2,
                 "declared not tunable");
  EXPECT_MESSAGE(space_error("parameters:\n  - {path: groups.*.controller.sampler.frame}\n"), 2, "only numbers");
  // The `enabled` switch the host declares for every energy is not tunable.
  EXPECT_MESSAGE(space_error("parameters:\n  - {path: groups.*.controller.energies.inter_robot.enabled}\n"), 2,
                 "only numbers");
  EXPECT_MESSAGE(space_error("parameters:\n  - {path: groups.*.controller.energies.inter_robot.k_a, lower: 1, uper: 5}\n"), 2,
                 "did you mean 'upper'");
  EXPECT_MESSAGE(space_error("parameters:\n  - {path: groups.*.controller.energies.inter_robot.k_a, lower: 1}\n"), 2,
                 "no `upper:` given and the declared bounds (0, inf) of 'k_a' have no finite upper end");
  EXPECT_MESSAGE(space_error("parameters:\n  - {path: groups.*.controller.sampler.k_u, scale: logarithmic}\n"), 2,
                 "expected one of linear, log, found 'logarithmic'");
  EXPECT_MESSAGE(space_error("parameters:\n  - {path: groups.*.controller.energies.inter_robot.k_t}\n  - {path: groups.*.controller.energies.inter_robot.k_t}\n"),
                 3, "listed twice");
  EXPECT_MESSAGE(space_error("parameters:\n  - {path: groups.*.controller.c1_alpha, lower: 0.1, upper: 10}\n"), 2,
                 "no parameter 'c1_alpha' in controller 'grf_predictive'");
  EXPECT_MESSAGE(space_error("parameters:\n  - {path: groups.*.controller.c1_alpha, lower: 0}\n", "olfati_saber"), 2, "no finite upper end");
  EXPECT_MESSAGE(space_error("parameters:\n  - {path: groups.*.controller.energies.inter_robot.k_a, lower: abc, upper: 2}\n"), 2,
                 "expected a number, found 'abc'");
  EXPECT_MESSAGE(space_error("preset: grf_heuristic\n"), 1, "missing required key 'parameters'");
  // The file's format is declared (ParamSpec) and validated by the host: unknown keys anywhere, with the YAML path.
  EXPECT_MESSAGE(space_error("preset: grf_heuristic\nparameter:\n  - {path: groups.*.controller.sampler.k_u}\n"), 2,
                 "parameter: unknown key 'parameter'; did you mean 'parameters'?");
  EXPECT_MESSAGE(space_error("parameters:\n  - {path: groups.*.controller.sampler.k_u}\n  - {path: \"\"}\n"), 3,
                 "parameters[1].path: empty `path:`");
  EXPECT_MESSAGE(space_error("parameters:\n  - {path: groups.green.controller.energies.inter_robot.k_t}\n"), 2, "no element named 'green'");
  // Different paths to the same value: the later entry would override the earlier one.
  EXPECT_MESSAGE(space_error("parameters:\n  - {path: groups.*.controller.energies.inter_robot.k_t}\n"
                             "  - {path: groups.purple.controller.energies.inter_robot.k_t}\n"),
                 3, "reaches a parameter that 'groups.*.controller.energies.inter_robot.k_t' (line 2) already tunes");
}

TEST(TuningObjective, ShippedDefaultParses) {
  const Objective o = parse_objective_file(find_tuning_file("objectives", "default"));
  EXPECT_EQ(o.mode, Objective::Mode::Product);
  EXPECT_GE(o.terms.size(), 5u);
}

TEST(TuningObjective, ErrorsNameTheLine) {
  EXPECT_MESSAGE(objective_error("terms:\n  - {metric: r_dv, sense: minimize, good: 0, bad: 1}\n"), 2,
                 "did you mean 'r_dev'");
  EXPECT_MESSAGE(objective_error("mode: product\nterms:\n  - {metric: r_dev, sense: minimize, good: 1, bad: 0.5}\n"), 3,
                 "needs good < bad");
  EXPECT_MESSAGE(objective_error("terms:\n  - {metric: success, sense: maximize, good: 0, bad: 1}\n"), 2, "needs good > bad");
  EXPECT_MESSAGE(objective_error("terms:\n  - {metric: r_dev, sense: target, target: 0.3}\n"), 2, "needs `target:` and `tolerance:`");
  EXPECT_MESSAGE(objective_error("terms:\n  - {metric: r_dev, sense: lower, good: 0, bad: 1}\n"), 2, "expected one of");
  EXPECT_MESSAGE(objective_error("mode: multiply\nterms:\n  - {metric: r_dev, good: 0, bad: 1}\n"), 1, "expected one of");
  EXPECT_MESSAGE(objective_error("terms: []\n"), 1, "non-empty list");
  EXPECT_MESSAGE(objective_error("floor: 1.5\nterms:\n  - {metric: r_dev, good: 0, bad: 1}\n"), 1, "value 1.5 is out of bounds [0, 1)");
  EXPECT_MESSAGE(objective_error("terms:\n  - {metric: r_dev, good: 0, bad: 1, weigth: 2}\n"), 2, "did you mean 'weight'");
  EXPECT_MESSAGE(objective_error("terms:\n  - {metric: r_dev, good: 0, bad: 1}\nceres: {loss: l2}\n"), 3, "expected one of");
  EXPECT_MESSAGE(objective_error("terms:\n  - {metric: r_dev, good: 0, bad: 1}\nsafety:\n  margn: 0.1\n"), 4,
                 "safety.margn: unknown key 'margn'; did you mean 'margin'?");
  EXPECT_MESSAGE(objective_error("terms:\n  - {metric: r_dev, good: 0, bad: 1, weight: -1}\n"), 2,
                 "terms[0].weight: value -1 is out of bounds [0, inf)");
}

TEST(TuningObjective, AnyCollisionIsWorseThanEveryCollisionFreeCandidate) {
  const Objective o = parse_objective_file(find_tuning_file("objectives", "default"));
  MetricValues terrible = {{"r_dev", 5}, {"u_avg", 0.4}, {"L_ratio", 3}, {"time_to_goal_ratio", 1}, {"success", 0},
                         {"margin_min", 0.0}, {"violation_steps", 0}, {"violation_fraction", 0}, {"violation_depth", 0}};
  MetricValues great_but_touching = {{"r_dev", 0.1}, {"u_avg", 0.01}, {"L_ratio", 1.0}, {"time_to_goal_ratio", 0.5},
                                   {"success", 0}, {"margin_min", -1e-4}, {"violation_steps", 1},
                                   {"violation_fraction", 1e-5}, {"violation_depth", 1e-3}};
  const Score a = score(o, {terrible, terrible});
  const Score b = score(o, {great_but_touching, terrible});
  EXPECT_FALSE(a.collided);
  EXPECT_TRUE(b.collided);
  EXPECT_LE(a.objective, 1.0);
  EXPECT_GE(b.objective, 2.0);
  EXPECT_LT(a.objective, b.objective);
  // Among colliding candidates, deeper violations rank worse.
  MetricValues deeper = great_but_touching;
  deeper["violation_depth"] = 0.5;
  EXPECT_GT(score(o, {deeper, terrible}).objective, b.objective);
  // The same holds for a weighted sum.
  const Objective sum = parse_objective_text("mode: sum\nterms:\n  - {metric: r_dev, good: 0, bad: 1, weight: 100}\n", "s");
  EXPECT_LT(score(sum, {terrible}).objective, score(sum, {great_but_touching}).objective);
  EXPECT_LT(score(sum, {great_but_touching}).objective, score(sum, {deeper}).objective);
}

TEST(TuningObjective, ProductScoreAndResiduals) {
  const Objective o = parse_objective_text(R"(
mode: product
terms:
  - {metric: r_dev, sense: minimize, good: 0.2, bad: 0.6}
  - {metric: steady_nn_distance, sense: target, target: 0.42, tolerance: 0.1}
)", "o");
  MetricValues m = {{"r_dev", 0.4}, {"steady_nn_distance", 0.47}, {"margin_inter", 1}, {"margin_static", 1},
                  {"margin_dynamic", 0.0}, {"violation_fraction", 0}, {"violation_steps", 0}};
  const Score s = score(o, {m});
  EXPECT_NEAR(s.score, 0.5 * 0.5, 1e-12);
  EXPECT_NEAR(s.objective, 0.75, 1e-12);
  const auto r = residuals(o, m);
  ASSERT_EQ(r.size(), residual_count(o));
  EXPECT_NEAR(r[0], 0.5, 1e-12);
  EXPECT_NEAR(r[1], 0.5, 1e-12);
  EXPECT_EQ(r[2], 0.0);            // margin_inter beyond the asked clearance
  EXPECT_GT(r[4], 0.0);            // margin_dynamic 0 < 0.05
  m["r_dev"] = 0.1;                // better than good: no residual (one-sided)
  EXPECT_EQ(residuals(o, m)[0], 0.0);
}

TEST(TuningObjective, ReadIntoItsFieldsAndRecordedWithDefaultsAndEachTermsOwnScale) {
  const Objective o = parse_objective_text(R"(
aggregate: worst
terms:
  - {metric: r_dev, good: 0.2, bad: 0.6}
  - {metric: steady_nn_distance, sense: target, target: 0.42, tolerance: 0.1, weight: 2}
safety: {margin: 0.1}
ceres: {loss: cauchy}
)", "o");
  EXPECT_EQ(o.mode, Objective::Mode::Product);
  EXPECT_EQ(o.aggregate, Objective::Aggregate::Worst);
  EXPECT_EQ(o.safety_margin, 0.1);
  EXPECT_EQ(o.severity_weight, 10.0);
  EXPECT_EQ(o.loss, "cauchy");
  ASSERT_EQ(o.terms.size(), 2u);
  EXPECT_EQ(o.terms[0].sense, Sense::Minimize);
  EXPECT_EQ(o.terms[0].bad, 0.6);
  EXPECT_EQ(o.terms[1].sense, Sense::Target);
  EXPECT_EQ(o.terms[1].tolerance, 0.1);
  EXPECT_EQ(o.terms[1].weight, 2.0);
  EXPECT_EQ(o.terms[1].good, 0.0);  // unused by a target term: the member's default
  EXPECT_EQ(o.terms[1].loc.line, 5);
  // tuning.json's record (a resume compares it): every default, and only the scale pair of each sense.
  const nlohmann::json expected = nlohmann::json::parse(R"({
    "mode": "product", "aggregate": "worst", "floor": 0.0,
    "terms": [{"metric": "r_dev", "sense": "minimize", "good": 0.2, "bad": 0.6, "weight": 1.0},
              {"metric": "steady_nn_distance", "sense": "target", "target": 0.42, "tolerance": 0.1, "weight": 2.0}],
    "safety": {"severity_weight": 10.0, "margin": 0.1, "weight": 10.0},
    "ceres": {"loss": "cauchy", "loss_scale": 1.0}})");
  EXPECT_EQ(objective_json(o), expected) << objective_json(o).dump();
}

TEST(TuningObjective, MetricsOfARealRun) {
  // Scene facts and metric extraction on a short doors run.
  SceneOptions so;
  so.overrides.push_back(parse_override("time.duration=5"));
  const LoadedScene scene = load_scene(kDoors, so, reg());
  const SceneFacts f = scene_facts(scene);
  EXPECT_EQ(f.robots, 8);
  EXPECT_EQ(f.steps, 100);
  EXPECT_NEAR(f.straight_length, std::hypot(14.0, 3.0), 1e-9);
  RunOptions ro;
  ro.out_dir = gibbsflock::testing::temp_dir("tuning_metrics");
  ro.force = true;
  const RunResult r = run_scene(scene, reg(), ro);
  const MetricValues m = extract_metrics(r.metrics, f);
  for (const auto& [name, doc] : metric_catalogue()) EXPECT_TRUE(m.count(name)) << name;
  EXPECT_EQ(m.at("success"), 0.0);
  EXPECT_EQ(m.at("time_to_goal"), 5.0);  // never reached: the duration
  EXPECT_NEAR(m.at("L_ratio"), m.at("L_avg") / f.straight_length, 1e-12);
  EXPECT_NEAR(m.at("margin_min"), std::min({m.at("margin_inter"), m.at("margin_static"), m.at("margin_dynamic")}), 1e-12);
}
