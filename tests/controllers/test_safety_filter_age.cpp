// The safety filter's age margin: the distance to a state heard `a` seconds ago
// grows by u_max (a tau + a^2/2) at tau ahead (safety_filter.age_margin, on by
// default), and nothing changes with exact (age 0) states. The kept candidates
// are counted against an independent clearance computed here.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "gibbsflock/plant.hpp"
#include "gibbsflock/testing/builders.hpp"
#include "support/held_path.hpp"
#include "support/plugin_test.hpp"

namespace gibbsflock {
namespace {

using testing::make;
constexpr double kDt = 0.05;
constexpr double kMargin = 0.03;

std::string filtered(const std::string& filter) {
  return "{type: grf_predictive, sampler: {type: uniform}, energies: [{type: goal_position}, {type: goal_velocity}], "
         "safety_filter: " + filter + "}";
}

// The uniform grid's candidates that keep the margin, each heard state's
// distance widened by widen(age, tau).
template <class Widen>
int passing(const Observation& obs, Widen widen) {
  auto sampler = make<Sampler>("{type: uniform}");
  Eigen::Matrix3Xd cand(3, sampler->capacity());
  const int n = sampler->sample(Vec3::Zero(), obs.limits.u_max, cand);
  int kept = 0;
  for (int m = 0; m < n; ++m) kept += testing::held_path_clearance(obs, cand.col(m), widen) >= kMargin ? 1 : 0;
  return kept;
}
int passing_exact(const Observation& obs) {
  return passing(obs, [](double, double) { return 0.0; });
}

// Robot 0 flies +x at 0.2 m/s; an other-group robot comes head-on 0.45 m ahead
// and a neighbour of its own group hovers 0.4 m to its side. The report counts
// every member's candidates: the neighbour's whole grid (the filter acts on
// robot 0's own) plus robot 0's kept ones.
struct Scene : testing::Clique {
  explicit Scene(double age) {
    reference = testing::LineReference(Vec3(3.0, 0.0, 1.0), Vec3(0.2, 0.0, 0.0));
    t = 2.0;
    dt = kDt;
    step = 40;
    BetaPoint other = testing::sphere(Vec3(0.45, 0.0, 1.0), 0.12, Vec3(-0.2, 0.0, 0.0));
    other.age = age;
    add(Vec3(0.0, 0.0, 1.0), Vec3(0.2, 0.0, 0.0), Vec3::Zero(), {other});
    add(Vec3(0.0, 0.4, 1.0), Vec3::Zero());
    agents[1].age = age;
  }
};

constexpr int kGrid = 124;  // the uniform sampler's 62 directions x 2 magnitudes: the neighbour's candidates

TEST(SafetyFilterAge, AHeardStateOfAgeAWidensTheDistanceByUMaxTimesATauPlusHalfASquared) {
  const double u_max = testing::paper_limits().u_max;
  auto full = [&](double a, double tau) { return u_max * (a * tau + 0.5 * a * a); };
  auto linear = [&](double a, double tau) { return u_max * a * tau; };  // without the a^2/2 term
  int told_apart = 0, checked = 0;
  for (int k = 1; k <= 12; ++k) {
    const double age = 0.01 * k;
    Scene s(age);
    const Observation obs = s.observation();
    const int widened = passing(obs, full), exact = passing_exact(obs);
    if (widened == 0) continue;  // the fallback's case, tested elsewhere
    ++checked;
    told_apart += widened != passing(obs, linear) ? 1 : 0;
    ASSERT_LT(widened, exact) << "age " << age;
    ControlReport on, off;
    make<Controller>(filtered("{enabled: true}"))->compute(obs, on);
    make<Controller>(filtered("{enabled: true, age_margin: false}"))->compute(obs, off);
    EXPECT_EQ(on.candidates, kGrid + widened) << "age " << age;
    EXPECT_EQ(off.candidates, kGrid + exact) << "age " << age;
  }
  EXPECT_GE(checked, 6);
  EXPECT_GT(told_apart, 0) << "no age in the sweep tells u_max (a tau + a^2/2) from u_max a tau";
}

TEST(SafetyFilterAge, ExactStatesAreFilteredAsWithoutTheAgeMargin) {
  Scene s(0.0);
  const Observation obs = s.observation();
  ControlReport on, off;
  const Vec3 u_on = make<Controller>(filtered("{enabled: true}"))->compute(obs, on);
  const Vec3 u_off = make<Controller>(filtered("{enabled: true, age_margin: false}"))->compute(obs, off);
  ASSERT_LT(passing_exact(obs), kGrid);  // the filter drops some
  EXPECT_EQ(on.candidates, kGrid + passing_exact(obs));
  EXPECT_EQ(on.candidates, off.candidates);
  EXPECT_EQ(u_on, u_off);
}

}  // namespace
}  // namespace gibbsflock
