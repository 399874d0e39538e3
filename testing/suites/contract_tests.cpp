// gibbsflock_contract_tests: the contract suites, GoogleTest value-parameterised
// over every plugin found in the folders under test.
//
//   gibbsflock_contract_tests --plugin-path DIR [--plugin-path DIR]... [--examples FILE]...
//                             [--trials N] [--seed N] [GoogleTest flags]
//
// Plugins whose library lies in a --plugin-path folder are tested (every
// plugin found when none is given); nested plugins (a controller's sampler)
// may also come from the usual search path (GIBBSFLOCK_PLUGIN_PATH, the
// install). An examples file gives entries for plugins whose defaults cannot
// be built (required parameters) or that should also run in other modes.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "gibbsflock/testing/contracts.hpp"
#include "gibbsflock/testing/plugin_cases.hpp"

namespace gibbsflock::testing {
namespace {

struct Kit {
  std::vector<std::string> dirs;
  std::vector<std::string> example_files;
  ContractOptions options;
  Registry registry;
  Examples examples;
  std::string setup_error;  // plugin folders or an examples file that do not read
  bool loaded = false;

  void load() {
    if (loaded) return;
    loaded = true;
    try {
      registry.load_directories(Registry::default_search_path(dirs));
    } catch (const std::exception& e) {  // e.g. one type in two libraries: reported by PluginLibraries
      setup_error += std::string(e.what()) + "\n";
    }
    for (const auto& file : example_files) {
      try {
        add_examples(examples, read_examples(file));
      } catch (const std::exception& e) {
        setup_error += std::string(e.what()) + "\n";
      }
    }
  }
};

// The kit's state: options first (main), plugins loaded on first use (when
// InitGoogleTest instantiates the suites).
Kit& kit_options() {
  static Kit k;
  return k;
}
Kit& kit() {
  Kit& k = kit_options();
  k.load();
  return k;
}

std::vector<PluginCase> cases(const std::string& kind) {
  Kit& k = kit();
  return plugin_cases(k.registry, kind, k.dirs, k.examples);
}

std::vector<PluginCase> all_cases() {
  std::vector<PluginCase> out;
  for (const char* kind : {"energy", "sampler", "obstacle", "reference", "controller", "sensing"}) {
    for (PluginCase c : cases(kind)) {
      c.label = std::string(kind) + "_" + c.label;
      out.push_back(std::move(c));
    }
  }
  return out;
}

std::string label(const ::testing::TestParamInfo<PluginCase>& info) { return info.param.label; }

// Builds the case's plugin; on failure records why and returns null.
template <class I>
Owned<I> build(const PluginCase& c, const SceneInfo& scene) {
  try {
    return make<I>(kit().registry, c.entry, scene);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "could not build " << c.kind << " '" << c.type << "' from " << c.origin << ": " << e.what()
                  << "\n(a plugin whose declared defaults cannot be built needs an example entry: --examples FILE, "
                     "docs/plugins.md, \"The contract kit\")";
    return Owned<I>(nullptr, PluginDeleter{});
  }
}

void expect_kept(const Findings& f) {
  if (!f.skipped.empty()) GTEST_SKIP() << f.report();
  ::testing::Test::RecordProperty("checks", std::to_string(f.checked));
  EXPECT_TRUE(f.ok()) << f.report();
}

const ContractOptions& options() { return kit().options; }
SceneInfo scene() { return contract_scene(options()); }

// A contract on one plugin built from the case: check(plugin, options).
template <class I, class Check>
void kept(const PluginCase& c, Check check) {
  auto p = build<I>(c, scene());
  if (p) expect_kept(check(*p, options()));
}
// A contract on two plugins built from the same case: check(a, b, options).
template <class I, class Check>
void kept_by_two(const PluginCase& c, Check check) {
  auto a = build<I>(c, scene());
  auto b = build<I>(c, scene());
  if (a && b) expect_kept(check(*a, *b, options()));
}

// ---- the plugins under test load ----

TEST(PluginLibraries, LoadAndAreFound) {
  Kit& k = kit();
  EXPECT_TRUE(k.setup_error.empty()) << k.setup_error;
  int found = 0;
  for (const PluginInfo* info : k.registry.all()) found += library_in(*info, k.dirs) ? 1 : 0;
  std::string dirs;
  for (const auto& d : k.dirs) dirs += " " + d;
  EXPECT_GT(found, 0) << "no plugin found in" << (dirs.empty() ? " the search path" : dirs);
  for (const auto& [type, entries] : k.examples) {
    bool known = false;
    for (const PluginInfo* info : k.registry.all()) known = known || info->type == type;
    if (!known && !entries.empty())
      ADD_FAILURE() << entries.front().second << ": the examples name type '" << type << "', which no loaded plugin has";
  }
  for (const auto& [path, why] : k.registry.load_failures()) {
    PluginInfo probe;
    probe.library_path = path;
    if (library_in(probe, k.dirs)) ADD_FAILURE() << path << " did not load: " << why;
  }
}

// ---- energies ----

class EnergyContract : public ::testing::TestWithParam<PluginCase> {};
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(EnergyContract);
TEST_P(EnergyContract, FiniteOnRandomBlocks) { kept<Energy>(GetParam(), energy_finite); }
TEST_P(EnergyContract, AddsIntoTheBuffers) { kept<Energy>(GetParam(), energy_additive); }
TEST_P(EnergyContract, Deterministic) { kept_by_two<Energy>(GetParam(), energy_deterministic); }
TEST_P(EnergyContract, HeuristicIsMinusTheGradient) { kept<Energy>(GetParam(), energy_gradient); }
INSTANTIATE_TEST_SUITE_P(Plugins, EnergyContract, ::testing::ValuesIn(cases("energy")), label);

// ---- samplers ----

class SamplerContract : public ::testing::TestWithParam<PluginCase> {};
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(SamplerContract);
TEST_P(SamplerContract, WithinCapacity) { kept<Sampler>(GetParam(), sampler_capacity); }
TEST_P(SamplerContract, Deterministic) { kept_by_two<Sampler>(GetParam(), sampler_deterministic); }
TEST_P(SamplerContract, WithinUMax) { kept<Sampler>(GetParam(), sampler_within_u_max); }
INSTANTIATE_TEST_SUITE_P(Plugins, SamplerContract, ::testing::ValuesIn(cases("sampler")), label);

// ---- obstacle sources ----

class ObstacleContract : public ::testing::TestWithParam<PluginCase> {};
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(ObstacleContract);
TEST_P(ObstacleContract, ClosestPointsAgainstBruteForce) { kept<ObstacleSource>(GetParam(), obstacle_closest_points); }
TEST_P(ObstacleContract, WorldAgainstBruteForce) {
  kept<ObstacleSource>(GetParam(), [](const ObstacleSource& s, const ContractOptions& o) {
    return obstacle_world(s, scene(), o);
  });
}
TEST_P(ObstacleContract, DynamicObstacles) { kept<ObstacleSource>(GetParam(), obstacle_dynamic); }
INSTANTIATE_TEST_SUITE_P(Plugins, ObstacleContract, ::testing::ValuesIn(cases("obstacle")), label);

// ---- controllers ----

class ControllerContract : public ::testing::TestWithParam<PluginCase> {};
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(ControllerContract);
TEST_P(ControllerContract, FiniteOnRandomCliques) { kept<Controller>(GetParam(), controller_finite); }
TEST_P(ControllerContract, Deterministic) { kept_by_two<Controller>(GetParam(), controller_deterministic); }
TEST_P(ControllerContract, NoAllocationAfterWarmUp) { kept<Controller>(GetParam(), controller_no_allocation); }
INSTANTIATE_TEST_SUITE_P(Plugins, ControllerContract, ::testing::ValuesIn(cases("controller")), label);

// ---- sensing models ----

class SensingContract : public ::testing::TestWithParam<PluginCase> {};
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(SensingContract);
TEST_P(SensingContract, ViewsWithinTheTruth) { kept<SensingModel>(GetParam(), sensing_within_truth); }
TEST_P(SensingContract, IndependentOfTheObserversOrder) {
  kept_by_two<SensingModel>(GetParam(), sensing_order_independent);
}
TEST_P(SensingContract, NoAllocationAfterWarmUp) { kept<SensingModel>(GetParam(), sensing_no_allocation); }
INSTANTIATE_TEST_SUITE_P(Plugins, SensingContract, ::testing::ValuesIn(cases("sensing")), label);

// ---- every plugin: its parameters survive config.yaml ----

class ParamsContract : public ::testing::TestWithParam<PluginCase> {};
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(ParamsContract);

TEST_P(ParamsContract, RoundTripThroughEffectiveConfig) {
  const PluginCase& c = GetParam();
  PluginEntry entry;
  try {
    entry = validate_entry(kit().registry, c.kind, c.entry);
  } catch (const std::exception& e) {
    FAIL() << "the entry from " << c.origin << " does not validate: " << e.what()
           << "\n(a plugin with required parameters needs an example entry: --examples FILE)";
  }
  expect_kept(params_round_trip(kit().registry, entry));
}
INSTANTIATE_TEST_SUITE_P(Plugins, ParamsContract, ::testing::ValuesIn(all_cases()), label);

// ---- the command line ----

[[noreturn]] void usage(int code) {
  (code == 0 ? std::cout : std::cerr)
      << "usage: gibbsflock_contract_tests [--plugin-path DIR]... [--examples FILE]... [--trials N] [--seed N]\n"
         "                                 [GoogleTest flags, e.g. --gtest_filter=EnergyContract*]\n"
         "Runs the plugin contracts (docs/plugins.md) on every plugin whose library is in a --plugin-path\n"
         "folder (every plugin found when none is given).\n";
  std::exit(code);
}

// Takes the kit's own options out of argv, before GoogleTest reads it (the
// suites are instantiated from them in InitGoogleTest).
void parse(int& argc, char** argv, Kit& k) {
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* name) -> std::string {
      const std::string prefix = std::string(name) + "=";
      if (a.rfind(prefix, 0) == 0) return a.substr(prefix.size());
      if (i + 1 >= argc) {
        std::cerr << name << " needs a value\n";
        usage(2);
      }
      return argv[++i];
    };
    auto is = [&](const char* name) { return a == name || a.rfind(std::string(name) + "=", 0) == 0; };
    if (a == "--help" || a == "-h") usage(0);
    if (is("--plugin-path")) k.dirs.push_back(value("--plugin-path"));
    else if (is("--examples")) k.example_files.push_back(value("--examples"));
    else if (is("--trials")) k.options.trials = std::max(1, std::atoi(value("--trials").c_str()));
    else if (is("--seed")) k.options.seed = std::strtoull(value("--seed").c_str(), nullptr, 10);
    else rest.push_back(argv[i]);
  }
  // A build of these suites for one tree may carry its folder and examples (tests/CMakeLists.txt:
  // ctest's test discovery runs the executable without arguments).
#ifdef GIBBSFLOCK_CONTRACT_PLUGIN_DIR
  if (k.dirs.empty()) k.dirs.push_back(GIBBSFLOCK_CONTRACT_PLUGIN_DIR);
#endif
#ifdef GIBBSFLOCK_CONTRACT_EXAMPLES
  if (k.example_files.empty()) k.example_files.push_back(GIBBSFLOCK_CONTRACT_EXAMPLES);
#endif
  for (size_t i = 0; i < rest.size(); ++i) argv[i] = rest[i];
  argc = static_cast<int>(rest.size());
  argv[argc] = nullptr;
}

}  // namespace
}  // namespace gibbsflock::testing

int main(int argc, char** argv) {
  gibbsflock::testing::parse(argc, argv, gibbsflock::testing::kit_options());
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
