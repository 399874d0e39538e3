// The safety filter against a brute-force check on random cliques: the
// candidates it keeps are exactly those whose held-input path (the plant, 10
// steps of 0.05 s) keeps the margin from every neighbour and obstacle, however
// it prunes the threats; when none does, the one of largest clearance flies.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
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
constexpr int kGrid = 124;  // the uniform sampler's candidates (62 directions x 2 magnitudes)

// Every neighbour and obstacle, no pruning; heard states widened by u_max (a tau + a^2/2).
double brute_clearance(const Observation& obs, const Vec3& u) {
  const double u_max = obs.limits.u_max;
  return testing::held_path_clearance(obs, u, [&](double a, double tau) { return u_max * (a * tau + 0.5 * a * a); });
}

Vec3 random_vector(std::mt19937_64& rng, double lo, double hi, double z_scale) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vec3 d(n(rng), n(rng), z_scale * n(rng));
  return std::uniform_real_distribution<double>(lo, hi)(rng) * d.normalized();
}

// Robot 0 at (0, 0, 1); 1-4 neighbours 0.3-1.0 m away, 0-2 static points
// 0.14-0.6 m away and 0-2 moving spheres 0.3-1.0 m away, all at random
// velocities up to v_max (robot 0 at exactly v_max in a quarter of the cliques),
// heard with ages up to 0.1 s in half of them.
struct RandomClique : testing::Clique {
  explicit RandomClique(std::mt19937_64& rng) {
    reference = testing::LineReference(Vec3(3.0, 0.0, 1.0), Vec3(0.2, 0.0, 0.0));
    t = 2.0;
    dt = kDt;
    step = 40;
    std::uniform_int_distribution<int> count(0, 2), neighbours(1, 4), coin(0, 3);
    const double v_max = limits.v_max;
    const bool aged = coin(rng) < 2;
    auto age = [&] { return aged ? std::uniform_real_distribution<double>(0.0, 0.1)(rng) : 0.0; };
    std::vector<BetaPoint> seen;
    const Vec3 p0(0.0, 0.0, 1.0);
    for (int k = count(rng); k > 0; --k) seen.push_back(testing::static_point(p0 + random_vector(rng, 0.14, 0.6, 0.3)));
    for (int k = count(rng); k > 0; --k) {
      BetaPoint b = testing::sphere(p0 + random_vector(rng, 0.3, 1.0, 0.3), 0.1, random_vector(rng, 0.0, v_max, 0.3));
      b.age = age();
      seen.push_back(b);
    }
    const Vec3 v0 = coin(rng) == 0 ? random_vector(rng, v_max, v_max, 0.3) : random_vector(rng, 0.0, v_max, 0.3);
    add(p0, v0, Vec3::Zero(), seen);
    for (int k = neighbours(rng); k > 0; --k) {
      const size_t j = add(p0 + random_vector(rng, 0.3, 1.0, 0.3), random_vector(rng, 0.0, v_max, 0.3));
      agents[j].age = age();
    }
  }
};

TEST(SafetyFilter, KeepsExactlyTheCandidatesABruteForceCheckPassesOnRandomCliques) {
  std::mt19937_64 rng(20261218);
  auto sampler = make<Sampler>("{type: uniform}");
  Eigen::Matrix3Xd cand(3, sampler->capacity());
  auto controller = make<Controller>(
      "{type: grf_predictive, sampler: {type: uniform}, energies: [{type: goal_position}, {type: goal_velocity}], "
      "safety_filter: {enabled: true}}");
  int all_pass = 0, some_fail = 0, none_pass = 0;
  for (int trial = 0; trial < 300; ++trial) {
    RandomClique clique(rng);
    const Observation obs = clique.observation();
    const int n = sampler->sample(Vec3::Zero(), obs.limits.u_max, cand);
    ASSERT_EQ(n, kGrid);
    int passing = 0, best = 0;
    std::vector<double> c(static_cast<size_t>(n));
    for (int m = 0; m < n; ++m) {
      c[static_cast<size_t>(m)] = brute_clearance(obs, cand.col(m));
      passing += c[static_cast<size_t>(m)] >= kMargin ? 1 : 0;
      if (c[static_cast<size_t>(m)] > c[static_cast<size_t>(best)]) best = m;
    }
    ControlReport report;
    const Vec3 u = controller->compute(obs, report);
    const int others = static_cast<int>(obs.clique.size()) - 1;
    EXPECT_EQ(report.candidates, others * kGrid + std::max(passing, 1)) << "trial " << trial;
    if (passing == 0) {
      EXPECT_EQ(u, Vec3(cand.col(best))) << "trial " << trial << ": the largest clearance flies";
    }
    (passing == kGrid ? all_pass : passing == 0 ? none_pass : some_fail) += 1;
  }
  // The cliques cover the three cases: nothing near (the threats all pruned), some candidates dropped, none kept.
  EXPECT_GE(all_pass, 30);
  EXPECT_GE(some_fail, 30);
  EXPECT_GE(none_pass, 10);
}

}  // namespace
}  // namespace gibbsflock
