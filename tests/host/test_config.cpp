// Scene loading: presets, overrides, and every class of bad input named with
// its file, line and YAML path.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "gibbsflock/config.hpp"
#include "gibbsflock/scene.hpp"
#include "support/plugin_test.hpp"

using namespace gibbsflock;

namespace {
const std::string kScenes = std::string(GIBBSFLOCK_SOURCE_DIR) + "/scenarios";


std::string doors_text() { return gibbsflock::testing::read_file(kScenes + "/doors.yaml"); }

// The error text of loading `text` (empty if it loads).
std::string error_of(const std::string& text, SceneOptions opts = {}) {
  try {
    load_scene_text(text, "scene.yaml", kScenes, opts, gibbsflock::testing::registry());
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

int line_of(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
}

std::string replace_first(std::string s, const std::string& a, const std::string& b) {
  const auto pos = s.find(a);
  EXPECT_NE(pos, std::string::npos) << a;
  return s.replace(pos, a.size(), b);
}

const std::string kMini = R"(name: mini
arena: {min: [0, -3, 0], max: [16, 3, 3]}
groups:
  - name: a
    count: 2
    start: [2, 0, 1]
    goal: [14, 0, 1]
    reference: {type: waypoints, speed: 0.25, points: [[2, 0, 1], [14, 0, 1]]}
    controller: apf_heuristic
)";
}  // namespace

TEST(Config, DoorsLoadsWithPresetsAndDefaults) {
  const LoadedScene s = load_scene(kScenes + "/doors.yaml", {}, gibbsflock::testing::registry());
  EXPECT_EQ(s.params.get_string("name"), "doors");
  const auto& groups = s.params.get_records("groups");
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_EQ(groups[0].get_plugin("controller").type, "grf_predictive");
  EXPECT_EQ(groups[0].path, "groups.purple");
  EXPECT_EQ(s.presets_used.size(), 2u);
}

TEST(Config, SyntaxErrorHasLine) {
  const std::string text = replace_first(kMini, "count: 2", "count: [2");
  const std::string e = error_of(text);
  EXPECT_NE(e.find("scene.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("YAML syntax error"), std::string::npos) << e;
}

TEST(Config, MisspeltKeyInDoorsNamesLineAndSpelling) {
  const std::string text = replace_first(doors_text(), "jitter: 0.05", "jiter: 0.05");
  const std::string e = error_of(text);
  const int line = line_of(text, "jiter");
  EXPECT_NE(e.find("scene.yaml:" + std::to_string(line) + ":"), std::string::npos) << e;
  EXPECT_NE(e.find("groups.purple.jiter"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'jitter'"), std::string::npos) << e;
}

TEST(Config, UnknownKeyInsideAPluginEntry) {
  const std::string text = replace_first(kMini, "controller: apf_heuristic",
                                         "controller: {type: apf_heuristic, energies: [{type: inter_robot, k_aa: 3}]}");
  const std::string e = error_of(text);
  EXPECT_NE(e.find("scene.yaml:" + std::to_string(line_of(text, "k_aa"))), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key 'k_aa'"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'k_a'"), std::string::npos) << e;
  EXPECT_NE(e.find("groups.a.controller.energies.inter_robot.k_aa"), std::string::npos) << e;
}

TEST(Config, WrongType) {
  const std::string e = error_of(replace_first(kMini, "count: 2", "count: two"));
  EXPECT_NE(e.find("groups.a.count: expected an integer, found 'two'"), std::string::npos) << e;
  const std::string e2 = error_of(replace_first(kMini, "start: [2, 0, 1]", "start: [2, 0]"));
  EXPECT_NE(e2.find("expected a list of 3 numbers"), std::string::npos) << e2;
  const std::string e3 = error_of(replace_first(kMini, "count: 2", "count: \"2\""));
  EXPECT_NE(e3.find("expected an integer"), std::string::npos) << e3;
}

TEST(Config, OutOfBounds) {
  const std::string text = replace_first(kMini, "controller: apf_heuristic",
                                         "controller: {type: apf_heuristic, energies: [{type: inter_robot, k_t: 3}]}");
  const std::string e = error_of(text);
  EXPECT_NE(e.find("value 3 is out of bounds (0, 2]"), std::string::npos) << e;
  const std::string e2 = error_of(replace_first(kMini, "name: mini", "name: mini\ntime: {dt: -0.05}"));
  EXPECT_NE(e2.find("time.dt: value -0.05 is out of bounds (0, inf)"), std::string::npos) << e2;
  const std::string e3 = error_of(replace_first(kMini, "count: 2", "count: 0"));
  EXPECT_NE(e3.find("groups.a.count"), std::string::npos) << e3;
  const std::string e4 = error_of(replace_first(kMini, "count: 2", "count: 5000000"));
  EXPECT_NE(e4.find("out of bounds [1, 100000]"), std::string::npos) << e4;
}

TEST(Config, NonFiniteLiteralsRefused) {
  for (const char* lit : {".nan", ".inf", "-.inf", "nan"}) {
    const std::string e = error_of(replace_first(kMini, "name: mini", std::string("name: mini\ntime: {dt: ") + lit + "}"));
    EXPECT_NE(e.find("expected a finite number"), std::string::npos) << lit << ": " << e;
  }
}

TEST(Config, MissingRequiredKey) {
  const std::string e = error_of(replace_first(kMini, "    goal: [14, 0, 1]\n", ""));
  EXPECT_NE(e.find("groups.a.goal: missing required key 'goal'"), std::string::npos) << e;
  const std::string e2 = error_of(replace_first(kMini, "name: mini\n", ""));
  EXPECT_NE(e2.find("missing required key 'name'"), std::string::npos) << e2;
}

TEST(Config, UnknownPresetSuggests) {
  const std::string text = replace_first(kMini, "controller: apf_heuristic", "controller: apf_heuristik");
  const std::string e = error_of(text);
  EXPECT_NE(e.find("scene.yaml:" + std::to_string(line_of(text, "apf_heuristik"))), std::string::npos) << e;
  EXPECT_NE(e.find("unknown controller preset 'apf_heuristik'"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'apf_heuristic'"), std::string::npos) << e;
}

TEST(Config, PresetErrorsNameThePresetFile) {
  const std::string dir = gibbsflock::testing::temp_dir("preset");
  std::filesystem::create_directories(dir + "/controllers");
  std::ofstream(dir + "/controllers/broken.yaml") << "type: apf_heuristic\nenergies:\n  - {type: inter_robot, k_a: -1}\n";
  try {
    load_scene_text(replace_first(kMini, "apf_heuristic", "broken"), dir + "/scene.yaml", dir, {}, gibbsflock::testing::registry());
    FAIL();
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(dir + "/controllers/broken.yaml:3:"), std::string::npos) << m;
  }
}

TEST(Config, OverridesWithWildcardAndNames) {
  SceneOptions o;
  o.overrides = {parse_override("groups.*.count=6"), parse_override("groups.purple.controller.sampler.k_u=0.35"),
                 parse_override("groups.orange.controller.energies.inter_robot.k_a=18")};
  const LoadedScene s = load_scene(kScenes + "/doors.yaml", o, gibbsflock::testing::registry());
  const auto& g = s.params.get_records("groups");
  EXPECT_EQ(g[0].get_int("count"), 6);
  EXPECT_EQ(g[1].get_int("count"), 6);
  EXPECT_DOUBLE_EQ(g[0].get_plugin("controller").params.get_plugin("sampler").params.get_double("k_u"), 0.35);
  EXPECT_DOUBLE_EQ(g[1].get_plugin("controller").params.get_plugin("sampler").params.get_double("k_u"), 0.2);
  EXPECT_DOUBLE_EQ(g[1].get_plugin("controller").params.get_plugins("energies")[0].params.get_double("k_a"), 18.0);
  EXPECT_DOUBLE_EQ(g[0].get_plugin("controller").params.get_plugins("energies")[0].params.get_double("k_a"), 12.0);
}

TEST(Config, BadOverridePathsAreErrors) {
  SceneOptions o;
  o.overrides = {parse_override("groups.pink.count=3")};
  std::string e = error_of(kMini, o);
  EXPECT_NE(e.find("--set groups.pink.count=3"), std::string::npos) << e;
  EXPECT_NE(e.find("no element named 'pink'"), std::string::npos) << e;
  o.overrides = {parse_override("groups.a.cuont=3")};
  e = error_of(kMini, o);
  EXPECT_NE(e.find("unknown key 'cuont'"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'count'"), std::string::npos) << e;
  o.overrides = {parse_override("groups.a.count=lots")};
  e = error_of(kMini, o);
  EXPECT_NE(e.find("expected an integer, found 'lots'"), std::string::npos) << e;
  EXPECT_THROW(parse_override("groups.a.count"), ConfigError);
}

TEST(Config, ControllerOptionReplacesEveryGroup) {
  SceneOptions o;
  o.controller = "apf_heuristic";
  const LoadedScene s = load_scene(kScenes + "/doors.yaml", o, gibbsflock::testing::registry());
  for (const auto& g : s.params.get_records("groups")) EXPECT_EQ(g.get_plugin("controller").type, "apf_heuristic");
}

TEST(Config, CrossFieldChecks) {
  std::string e = error_of(replace_first(kMini, "goal: [14, 0, 1]", "goal: [17, 0, 1]"));
  EXPECT_NE(e.find("goal is outside the arena"), std::string::npos) << e;
  std::string two = kMini + "  - name: a\n    count: 1\n    start: [3, 1, 1]\n    goal: [4, 1, 1]\n"
                            "    reference: {type: waypoints, speed: 0.2, points: [[3, 1, 1]]}\n    controller: apf_heuristic\n";
  e = error_of(two);
  EXPECT_NE(e.find("duplicate group name 'a'"), std::string::npos) << e;
  e = error_of(replace_first(kMini, "count: 2", "count: 2\n    spacing: 0.2"));
  EXPECT_NE(e.find("overlapping"), std::string::npos) << e;
  e = error_of(replace_first(kMini, "name: mini", "name: mini\ntime: {dt: 5, duration: 1}"));
  EXPECT_NE(e.find("dt is longer than the duration"), std::string::npos) << e;
}

TEST(Config, EffectiveConfigWritesDefaultsAndReadsBack) {
  const LoadedScene s = load_scene(kScenes + "/doors.yaml", {}, gibbsflock::testing::registry());
  const std::string yaml = effective_config_yaml(s);
  EXPECT_NE(yaml.find("record_every: 1"), std::string::npos);
  EXPECT_NE(yaml.find("neighbor_model"), std::string::npos);  // a default the scene never wrote
  EXPECT_NE(yaml.find("k_a: 12.0"), std::string::npos);
  // Loading the effective configuration gives the same effective configuration.
  const LoadedScene again = load_scene_text(yaml, "config.yaml", kScenes, {}, gibbsflock::testing::registry());
  const std::string yaml2 = effective_config_yaml(again);
  EXPECT_EQ(yaml.substr(yaml.find("\nname")), yaml2.substr(yaml2.find("\nname")));
}

// The tree writer keeps each scalar's text and quotes (no defaults, no reformatting):
// maps and sequences of scalars in flow style, the rest in block style.
TEST(Config, ConfigTreeWritesBackAsRead) {
  const ConfigNode n = parse_yaml_string(
      "type: grf_predictive\nk_u: 0.30\nlabel: \"7\"\nsampler: {type: cone, n: 5}\nlist: [1, 2.50]\nnone: ~\n", "t.yaml");
  EXPECT_EQ(emit_config_yaml(n),
            "type: grf_predictive\nk_u: 0.30\nlabel: \"7\"\nsampler: {type: cone, n: 5}\nlist: [1, 2.50]\nnone: ~\n");
  EXPECT_EQ(emit_config_yaml(*n.get("sampler")), "{type: cone, n: 5}\n");
}

TEST(Config, NearestName) {
  EXPECT_EQ(nearest_name("jiter", {"jitter", "spacing"}), "jitter");
  EXPECT_EQ(nearest_name("zzzzzz", {"jitter", "spacing"}), "");
}

// The expansion caps: 64 levels of nesting are accepted and 65 refused
// (what stops an alias inside its own anchor), and scalars repeated through
// aliases are counted in bytes as well as nodes.
TEST(Config, NestingAndExpansionCaps) {
  auto nested = [](int depth) {  // the root map, then depth - 1 sequences
    return "x: " + std::string(static_cast<size_t>(depth - 1), '[') + "1" + std::string(static_cast<size_t>(depth - 1), ']');
  };
  EXPECT_NO_THROW(parse_yaml_string(nested(64), "deep.yaml"));  // the scalar 64 levels below the root
  try {
    parse_yaml_string(nested(65), "deep.yaml");
    ADD_FAILURE() << "65 levels were accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("deep.yaml:1:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("nests deeper than 64 levels"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_yaml_string("a: &a [x, *a]", "cycle.yaml"), ConfigError);
  // 1 111 copies (s, a's 10, b's 100, c's 1000) of a 55 KiB scalar (59.7 MiB)
  // pass; of 70 KiB (76.0 MiB) they do not.
  auto repeated = [](size_t bytes) {
    std::string t = "s: &s " + std::string(bytes, 'A') + "\n";
    t += "a: &a [*s, *s, *s, *s, *s, *s, *s, *s, *s, *s]\n";
    t += "b: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a, *a]\n";
    t += "c: [*b, *b, *b, *b, *b, *b, *b, *b, *b, *b]\n";
    return t;
  };
  EXPECT_NO_THROW(parse_yaml_string(repeated(55 * 1024), "text.yaml"));
  try {
    parse_yaml_string(repeated(70 * 1024), "text.yaml");
    ADD_FAILURE() << "76 MiB of scalars were accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("more than 64 MiB of text"), std::string::npos) << e.what();
  }
}

// ParamSpec::kAnyKey: a declaration that takes every key the others do not name.
TEST(Config, AnyKeyDeclarationTakesTheOtherKeysInTheirOrder) {
  const std::vector<ParamSpec> specs = {
      ParamSpec::string("module", "", "a name").make_required(),
      ParamSpec::real(ParamSpec::kAnyKey, 0.0, "", -1e9, 1e9, "any other key: a number"),
      ParamSpec::positive("gain", 2.0, "", "a declared number"),
  };
  const ConfigNode node = parse_yaml_string("{zeta: 3, module: m, alpha: -1.5}", "entry.yaml");
  const Params p = validate_section(node, specs, gibbsflock::testing::registry(), "term");
  ASSERT_EQ(p.items.size(), 4u);
  EXPECT_EQ(p.items[0].first, "module");
  EXPECT_EQ(p.get_string("module"), "m");
  EXPECT_EQ(p.items[1].first, "gain");
  EXPECT_EQ(p.get_double("gain"), 2.0);  // the declared default
  EXPECT_EQ(p.items[2].first, "zeta");   // then the others, as written
  EXPECT_EQ(p.get_double("zeta"), 3.0);
  EXPECT_EQ(p.items[3].first, "alpha");
  EXPECT_EQ(p.get_double("alpha"), -1.5);
  // Each is validated as the declaration says, and named by its own path.
  try {
    validate_section(parse_yaml_string("{module: m, beta: high}", "entry.yaml"), specs,
                     gibbsflock::testing::registry(), "term");
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.path(), "term.beta");
  }
  EXPECT_THROW(validate_section(parse_yaml_string("{module: m, beta: 2e9}", "entry.yaml"), specs,
                                gibbsflock::testing::registry(), "term"),
               ConfigError);
  // Without it, an unknown key is refused as before.
  const std::vector<ParamSpec> closed = {specs[0], specs[2]};
  EXPECT_THROW(validate_section(node, closed, gibbsflock::testing::registry(), "term"), ConfigError);
}
