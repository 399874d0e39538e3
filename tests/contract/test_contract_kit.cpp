// The contract kit can fail: every contract, run on a test plugin broken on
// purpose (tests/plugins/), reports the violation with a message saying what is
// wrong, and passes on a shipped plugin. The last test runs the kit's executable
// on the broken plugins and expects exactly their contracts to fail.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "gibbsflock/testing/alloc_counter.hpp"
#include "gibbsflock/testing/contracts.hpp"
#include "gibbsflock/testing/plugin_cases.hpp"
#include "support/plugin_test.hpp"

namespace gibbsflock {
namespace {

namespace kit = gibbsflock::testing;

const char* const kBroken[] = {"broken_energy", "bad_default_energy", "faulty_energy",     "broken_sampler",
                               "overrun_sampler", "broken_obstacle",  "broken_controller", "nan_controller",
                               "broken_sensing"};

// The shipped plugins and the broken ones (loaded one by one: the test folder
// also holds a duplicate type and libraries that must not load).
const Registry& registry() {
  static const Registry* reg = [] {
    auto* r = new Registry();
    r->load_directories({GIBBSFLOCK_TEST_PLUGIN_DIR});
    for (const char* name : kBroken)
      r->load_library(std::string(GIBBSFLOCK_TEST_EXTRA_PLUGIN_DIR) + "/libgibbsflock_" + name + ".so");
    return r;
  }();
  return *reg;
}

template <class I>
Owned<I> build(const std::string& yaml) {
  return kit::make<I>(registry(), parse_yaml_string(yaml, "<test>"), kit::contract_scene());
}

kit::ContractOptions options() {
  kit::ContractOptions o;
  o.trials = 30;
  return o;
}

// The check failed, and one of its messages says `what`.
void expect_reported(const kit::Findings& f, const std::string& what) {
  EXPECT_TRUE(f.skipped.empty()) << f.report();
  EXPECT_FALSE(f.ok()) << f.report();
  EXPECT_NE(f.report().find(what), std::string::npos) << f.report();
}
void expect_kept(const kit::Findings& f) {
  EXPECT_TRUE(f.skipped.empty()) << f.report();
  EXPECT_TRUE(f.ok()) << f.report();
  EXPECT_GT(f.checked, 0);
}

// ---- energies ----

TEST(ContractKit, EnergyFiniteReportsNaN) {
  expect_reported(kit::energy_finite(*build<Energy>("{type: faulty_energy, mode: nan, x_from: -1e9}"), options()),
                  "add_unary gave nan");
  expect_kept(kit::energy_finite(*build<Energy>("{type: goal_position}"), options()));
}

TEST(ContractKit, EnergyAdditiveReportsOverwrites) {
  const kit::Findings f = kit::energy_additive(*build<Energy>("{type: broken_energy, fault: overwrite}"), options());
  expect_reported(f, "add_heuristic does not add to the sum");
  EXPECT_NE(f.report().find("add_unary does not add"), std::string::npos) << f.report();
  // The wrong gradient still adds: each contract checks one thing.
  expect_kept(kit::energy_additive(*build<Energy>("{type: broken_energy, fault: wrong_gradient}"), options()));
  expect_kept(kit::energy_additive(*build<Energy>("{type: inter_robot}"), options()));
}

TEST(ContractKit, EnergyDeterministicReportsADrift) {
  auto a = build<Energy>("{type: broken_energy, fault: nondeterministic}");
  auto b = build<Energy>("{type: broken_energy, fault: nondeterministic}");
  expect_reported(kit::energy_deterministic(*a, *b, options()), "add_unary (trial 0");
  EXPECT_NE(kit::energy_deterministic(*a, *b, options()).report().find("called twice on one object gave different values"),
            std::string::npos);
  // Its heuristic is pure, and the other faults are: only add_unary is reported.
  EXPECT_EQ(kit::energy_deterministic(*a, *b, options()).report().find("add_heuristic ("), std::string::npos);
  expect_kept(kit::energy_deterministic(*build<Energy>("{type: broken_energy, fault: overwrite}"),
                                        *build<Energy>("{type: broken_energy, fault: overwrite}"), options()));
  expect_kept(kit::energy_deterministic(*build<Energy>("{type: inter_robot}"), *build<Energy>("{type: inter_robot}"),
                                        options()));
}

TEST(ContractKit, EnergyGradientReportsAWrongGradient) {
  expect_reported(kit::energy_gradient(*build<Energy>("{type: broken_energy, fault: wrong_gradient}"), options()),
                  "is not minus the finite-difference gradient");
  expect_kept(kit::energy_gradient(*build<Energy>("{type: goal_position}"), options()));
  expect_kept(kit::energy_gradient(*build<Energy>("{type: inter_robot}"), options()));
  // No declaration, no claim: skipped.
  EXPECT_FALSE(kit::energy_gradient(*build<Energy>("{type: obstacle_direction}"), options()).skipped.empty());
}

TEST(ContractKit, ParamsRoundTripReportsADefaultOutOfBounds) {
  const PluginEntry bad = kit::validate_entry(registry(), "energy", parse_yaml_string("{type: bad_default_energy}", "<test>"));
  expect_reported(kit::params_round_trip(registry(), bad), "does not validate again");
  const PluginEntry good = kit::validate_entry(registry(), "energy", parse_yaml_string("{type: obstacle_direction}", "<test>"));
  expect_kept(kit::params_round_trip(registry(), good));
}

TEST(ContractKit, SameParamsSeesEveryValue) {
  const PluginEntry a = kit::validate_entry(registry(), "energy", parse_yaml_string("{type: inter_robot}", "<test>"));
  PluginEntry b = a;
  std::string why;
  EXPECT_TRUE(kit::same_params(a.params, b.params, &why)) << why;
  b.params.items[0].second.d = std::nextafter(b.params.items[0].second.d, 1e9);
  EXPECT_FALSE(kit::same_params(a.params, b.params, &why));
  EXPECT_NE(why.find("k_a"), std::string::npos) << why;
}

// ---- samplers ----

TEST(ContractKit, SamplerCapacityReportsAnOverrun) {
  expect_reported(kit::sampler_capacity(*build<Sampler>("{type: overrun_sampler, capacity: 4, extra: 1}"), options()),
                  "wrote past capacity()");
  expect_kept(kit::sampler_capacity(*build<Sampler>("{type: overrun_sampler, capacity: 4, extra: 0}"), options()));
}

TEST(ContractKit, SamplerDeterministicReportsAMutableGenerator) {
  auto a = build<Sampler>("{type: broken_sampler, fault: nondeterministic}");
  auto b = build<Sampler>("{type: broken_sampler, fault: nondeterministic}");
  expect_reported(kit::sampler_deterministic(*a, *b, options()), "called twice on one object gave");
  auto c = build<Sampler>("{type: heuristic_cone}");
  auto d = build<Sampler>("{type: heuristic_cone}");
  expect_kept(kit::sampler_deterministic(*c, *d, options()));
}

TEST(ContractKit, SamplerWithinUMaxReportsTooFastCandidates) {
  expect_reported(kit::sampler_within_u_max(*build<Sampler>("{type: broken_sampler, fault: too_fast}"), options()),
                  "> u_max");
  expect_kept(kit::sampler_within_u_max(*build<Sampler>("{type: uniform}"), options()));
}

// ---- obstacle sources ----

TEST(ContractKit, ObstacleClosestPointsReportsPointsOffTheSurface) {
  const kit::Findings f =
      kit::obstacle_closest_points(*build<ObstacleSource>("{type: broken_obstacle, fault: closest_point}"), options());
  expect_reported(f, "is not on the surface");
  expect_kept(kit::obstacle_closest_points(*build<ObstacleSource>("{type: broken_obstacle, fault: small_bounds}"),
                                           options()));
}

TEST(ContractKit, ObstacleWorldReportsACollisionShapeTooSmall) {
  const SceneInfo scene = kit::contract_scene();
  expect_reported(
      kit::obstacle_world(*build<ObstacleSource>("{type: broken_obstacle, fault: small_bounds}"), scene, options()),
      "does not enclose its shape");
  expect_kept(
      kit::obstacle_world(*build<ObstacleSource>("{type: broken_obstacle, fault: closest_point}"), scene, options()));
}

TEST(ContractKit, ObstacleDynamicReportsNaN) {
  expect_reported(kit::obstacle_dynamic(*build<ObstacleSource>("{type: broken_obstacle, fault: dynamic_nan}"), options()),
                  "dynamic obstacle 0");
  expect_kept(kit::obstacle_dynamic(
      *build<ObstacleSource>(
          "{type: moving_spheres, spheres: [{radius: 0.2, speed: 0.3, loop: true, waypoints: [[1, 0, 1], [3, 0, 1]]}]}"),
      options()));
}

// ---- controllers ----

TEST(ContractKit, ControllerFiniteReportsNaN) {
  expect_reported(kit::controller_finite(*build<Controller>("{type: faulty_controller, mode: nan, from_step: 0}"), options()),
                  "returned [nan");
  expect_kept(kit::controller_finite(*build<Controller>("{type: faulty_controller, mode: nan, from_step: 1000000}"),
                                     options()));
}

TEST(ContractKit, ControllerDeterministicReportsARandomControl) {
  auto a = build<Controller>("{type: broken_controller, fault: nondeterministic}");
  auto b = build<Controller>("{type: broken_controller, fault: nondeterministic}");
  expect_reported(kit::controller_deterministic(*a, *b, options()), "on two objects built from the same entry");
  auto c = build<Controller>("{type: broken_controller, fault: allocates}");
  auto d = build<Controller>("{type: broken_controller, fault: allocates}");
  expect_kept(kit::controller_deterministic(*c, *d, options()));
}

TEST(ContractKit, ControllerNoAllocationReportsAHeapBufferPerCall) {
  if (!kit::allocation_counting()) GTEST_SKIP() << "allocation counting is off under AddressSanitizer";
  expect_reported(kit::controller_no_allocation(*build<Controller>("{type: broken_controller, fault: allocates}"), options()),
                  "compute() allocated 1 time(s)");
  expect_kept(kit::controller_no_allocation(*build<Controller>("{type: broken_controller, fault: nondeterministic}"),
                                            options()));
}

// ---- sensing models ----

TEST(ContractKit, SensingWithinTruthReportsAStranger) {
  expect_reported(kit::sensing_within_truth(*build<SensingModel>("{type: broken_sensing, fault: hears_strangers}"),
                                            options()),
                  "which is not among its true neighbours");
  expect_kept(kit::sensing_within_truth(*build<SensingModel>("{type: broken_sensing, fault: order_dependent}"), options()));
  expect_kept(kit::sensing_within_truth(
      *build<SensingModel>("{type: noisy, position_noise: 0.02, delay: 0.1, packet_loss: 0.2}"), options()));
}

TEST(ContractKit, SensingOrderIndependentReportsSharedState) {
  auto a = build<SensingModel>("{type: broken_sensing, fault: order_dependent}");
  auto b = build<SensingModel>("{type: broken_sensing, fault: order_dependent}");
  expect_reported(kit::sensing_order_independent(*a, *b, options()), "when the observers are asked in another order");
  auto c = build<SensingModel>("{type: noisy, position_noise: 0.02, velocity_noise: 0.01, delay: 0.1, packet_loss: 0.2}");
  auto d = build<SensingModel>("{type: noisy, position_noise: 0.02, velocity_noise: 0.01, delay: 0.1, packet_loss: 0.2}");
  expect_kept(kit::sensing_order_independent(*c, *d, options()));
}

TEST(ContractKit, SensingNoAllocationReportsAHeapBufferPerView) {
  if (!kit::allocation_counting()) GTEST_SKIP() << "allocation counting is off under AddressSanitizer";
  expect_reported(kit::sensing_no_allocation(*build<SensingModel>("{type: broken_sensing, fault: allocates}"), options()),
                  "view() allocated");
  expect_kept(kit::sensing_no_allocation(*build<SensingModel>("{type: noisy, delay: 0.1, packet_loss: 0.3}"), options()));
}

TEST(ContractKit, SensingContractsSkipAnExactModel) {
  auto a = build<SensingModel>("{type: exact}");
  auto b = build<SensingModel>("{type: exact}");
  EXPECT_FALSE(kit::sensing_within_truth(*a, options()).skipped.empty());
  EXPECT_FALSE(kit::sensing_order_independent(*a, *b, options()).skipped.empty());
}

// ---- the suites, through the executable ----

// gibbsflock_contract_tests over a folder of the broken plugins fails exactly
// the contracts they break, and passes the others.
TEST(ContractKit, TheSuitesReportTheBrokenPlugins) {
  namespace fs = std::filesystem;
  const fs::path dir = gibbsflock::testing::temp_dir("contract_kit");
  for (const char* name : kBroken) {
    const std::string lib = std::string("libgibbsflock_") + name + ".so";
    fs::copy_file(fs::path(GIBBSFLOCK_TEST_EXTRA_PLUGIN_DIR) / lib, dir / lib);
  }
  std::string out;
  const std::string cmd = std::string(GIBBSFLOCK_CONTRACT_TESTS) + " --plugin-path " + dir.string() +
                          " --examples " + GIBBSFLOCK_SOURCE_DIR + "/tests/contract/broken_examples.yaml --trials 20 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  char buf[4096];
  size_t n = 0;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) out.append(buf, n);
  const int status = pclose(pipe);
  EXPECT_NE(status, 0) << out;
  // Each broken plugin fails the contract it breaks ...
  const std::vector<std::string> failing = {
      "EnergyContract.FiniteOnRandomBlocks/faulty_energy",
      "EnergyContract.AddsIntoTheBuffers/broken_energy_2",
      "EnergyContract.HeuristicIsMinusTheGradient/broken_energy",
      "EnergyContract.Deterministic/broken_energy_3",
      "ParamsContract.RoundTripThroughEffectiveConfig/energy_bad_default_energy",
      "SamplerContract.WithinCapacity/overrun_sampler",
      "SamplerContract.Deterministic/broken_sampler",
      "SamplerContract.WithinUMax/broken_sampler_2",
      "ObstacleContract.ClosestPointsAgainstBruteForce/broken_obstacle",
      "ObstacleContract.WorldAgainstBruteForce/broken_obstacle_2",
      "ObstacleContract.DynamicObstacles/broken_obstacle_3",
      "ControllerContract.FiniteOnRandomCliques/faulty_controller",
      "ControllerContract.Deterministic/broken_controller",
      "SensingContract.ViewsWithinTheTruth/broken_sensing",
      "SensingContract.IndependentOfTheObserversOrder/broken_sensing_2",
  };
  for (const auto& name : failing)
    EXPECT_NE(out.find("[  FAILED  ] Plugins/" + name), std::string::npos) << name << "\n" << out;
  if (kit::allocation_counting()) {
    EXPECT_NE(out.find("[  FAILED  ] Plugins/ControllerContract.NoAllocationAfterWarmUp/broken_controller_2"),
              std::string::npos)
        << out;
    EXPECT_NE(out.find("[  FAILED  ] Plugins/SensingContract.NoAllocationAfterWarmUp/broken_sensing_3"), std::string::npos)
        << out;
  }
  // ... and not the others (the wrong gradient still adds, the overrun stays finite).
  EXPECT_NE(out.find("[       OK ] Plugins/EnergyContract.AddsIntoTheBuffers/broken_energy ("), std::string::npos)
      << out;
  EXPECT_NE(out.find("[       OK ] Plugins/EnergyContract.Deterministic/broken_energy_2 ("), std::string::npos) << out;
  EXPECT_NE(out.find("[       OK ] Plugins/SamplerContract.Deterministic/overrun_sampler ("), std::string::npos)
      << out;
}

}  // namespace
}  // namespace gibbsflock
