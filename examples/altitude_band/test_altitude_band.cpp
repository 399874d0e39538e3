// altitude_band's own tests, with the installed test kit (gibbsflock::testing): the plugin is
// built from YAML through the real registry and validation, then checked against values worked
// out by hand. `gibbsflock_add_plugin_test` in CMakeLists.txt builds and registers this file.
#include <gtest/gtest.h>

#include <gibbsflock/energy.hpp>
#include <gibbsflock/testing/alloc_counter.hpp>
#include <gibbsflock/testing/builders.hpp>
#include <gibbsflock/testing/make.hpp>

using namespace gibbsflock;
using gibbsflock::testing::make;

namespace {
const char* kBand = "{type: altitude_band, k_z: 2, center: 1.2, half_width: 0.2}";
}

// psi = k_z max(0, |z - z_c| - h)^2: 2 (2.0 - 1.4)^2 = 0.72 above, 2 (1.0 - 0.7)^2 = 0.18 below, 0 inside.
TEST(AltitudeBand, PenaltyOutsideTheBandOnly) {
  const Owned<Energy> band = make<Energy>(kBand);
  const Agent self = gibbsflock::testing::agent(0, Vec3(2, 0, 1.2), Vec3::Zero());
  Eigen::Matrix3Xd p(3, 3), v = Eigen::Matrix3Xd::Zero(3, 3);
  p << 2, 2, 2, 0, 0, 0, 2.0, 1.3, 0.7;
  Eigen::VectorXd out = Eigen::VectorXd::Constant(3, 1.0);  // the term adds into what is there
  band->add_unary(UnaryInput{self, {}, ReferenceSample{}, 0.15, Vec3::Zero(), Vec3::Zero(),
                             gibbsflock::testing::paper_limits()},
                  p, v, out);
  EXPECT_NEAR(out[0], 1.0 + 0.72, 1e-12);
  EXPECT_NEAR(out[1], 1.0, 1e-15);
  EXPECT_NEAR(out[2], 1.0 + 0.18, 1e-12);
}

// The heuristic is -d psi / dz: -2 k_z (z - z_c - h) = -2 * 2 * 0.6 = -2.4 at z = 2.0.
TEST(AltitudeBand, HeuristicPullsDownIntoTheBandWithoutAllocating) {
  const Owned<Energy> band = make<Energy>(kBand);
  const Agent self = gibbsflock::testing::agent(0, Vec3(2, 0, 2.0), Vec3::Zero());
  HeuristicSum sum;
  {
    gibbsflock::testing::AllocationScope scope;
    band->add_heuristic(HeuristicInput{self, {}, ReferenceSample{}, gibbsflock::testing::paper_limits()}, sum);
    if (gibbsflock::testing::allocation_counting()) EXPECT_EQ(scope.count(), 0);
  }
  EXPECT_NEAR(sum.total.z(), -2.4, 1e-12);
  EXPECT_EQ(sum.total.x(), 0.0);
  EXPECT_EQ(sum.avoidance, Vec3::Zero());  // not an obstacle-avoidance term
}

// A bad entry is the error a scene would give, at its key.
TEST(AltitudeBand, NegativeHalfWidthIsRefused) {
  try {
    make<Energy>("{type: altitude_band, half_width: -1}");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("half_width"), std::string::npos) << e.what();
  }
}
