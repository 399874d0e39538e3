// The step loop allocates nothing after the first step: perception, every
// robot's control (the paper's controller and the baselines) and integration.
#include <gtest/gtest.h>

#include "gibbsflock/simulator.hpp"
#include "gibbsflock/testing/alloc_counter.hpp"
#include "support/plugin_test.hpp"

using namespace gibbsflock;

namespace {
long allocations_in_steps(const std::string& preset, int threads, int warm, int measured,
                          const std::string& scene = "doors", const std::vector<std::string>& sets = {}) {
  SceneOptions o;
  o.controller = preset;
  for (const std::string& set : sets) o.overrides.push_back(parse_override(set));
  const LoadedScene s = load_scene(std::string(GIBBSFLOCK_SOURCE_DIR) + "/scenarios/" + scene + ".yaml", o,
                                   gibbsflock::testing::registry());
  Simulation sim(s, gibbsflock::testing::registry(), threads);
  for (int k = 0; k < warm; ++k) sim.step();
  const gibbsflock::testing::AllocationScope scope;
  for (int k = 0; k < measured; ++k) sim.step();
  return scope.count();
}
}  // namespace

TEST(NoAllocation, CounterSeesAllocations) {
  if (!gibbsflock::testing::allocation_counting()) GTEST_SKIP() << "allocation counting is off under AddressSanitizer";
  EXPECT_EQ(gibbsflock::testing::allocation_self_check(), 4);
}

TEST(NoAllocation, StepsAfterTheFirstDoNotAllocate) {
  if (!gibbsflock::testing::allocation_counting()) GTEST_SKIP() << "allocation counting is off under AddressSanitizer";
  // Every buffer is sized before the loop (or, thread-wise, in the first
  // step): count every step of the 80 s run after the first, through the
  // crossing, both doors, the walls and the goals.
  for (const char* preset : {"grf_heuristic", "grf_uniform", "grf_uniform_filtered", "apf_heuristic", "olfati_saber",
                             "vasarhelyi"}) {
    EXPECT_EQ(allocations_in_steps(preset, 1, 1, 1599), 0) << preset;
  }
}

TEST(NoAllocation, WithThreads) {
  if (!gibbsflock::testing::allocation_counting()) GTEST_SKIP() << "allocation counting is off under AddressSanitizer";
  // 16 robots: above the parallel threshold, so the worker pool dispatches
  // every step; the shared and the private caches are both in use.
  EXPECT_EQ(allocations_in_steps("grf_heuristic_n8", 2, 1, 1599, "doors_n8"), 0);
}

TEST(NoAllocation, ImperfectSensing) {
  if (!gibbsflock::testing::allocation_counting()) GTEST_SKIP() << "allocation counting is off under AddressSanitizer";
  // Noise, delay and packet loss: the held-state lists and the views are sized too.
  EXPECT_EQ(allocations_in_steps("grf_heuristic", 1, 1, 1599, "doors_noisy"), 0);
}

TEST(NoAllocation, LargeGroupWithDenseCliques) {
  if (!gibbsflock::testing::allocation_counting()) GTEST_SKIP() << "allocation counting is off under AddressSanitizer";
  // 256 robots in one group through the pillars, 2 threads: cliques reach 16
  // members (more than the 13 sized for before), and every 20th step measures
  // whether sharing pays, through the group's shared cache.
  EXPECT_EQ(allocations_in_steps("grf_heuristic", 2, 1, 799, "scale", {"groups.flock.count=256"}), 0);
}
