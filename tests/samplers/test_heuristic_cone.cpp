// heuristic_cone sampler: the cone around u_g in the world frame (the paper)
// and in a frame whose pole is u_g; hand counts, every candidate inside the
// cone, the exact u_g direction, agreement with the filtered uniform grid, a
// count independent of u_g's direction in the heuristic frame, the fallback
// to the uniform set at u_g = 0, include_zero, bounds, no allocation, and the
// paper's set without the exact u_g direction (exact_heuristic: false).
#include <gtest/gtest.h>

#include <Eigen/Geometry>  // cross(): no longer reached through FCL

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "support/plugin_test.hpp"

#include "gibbsflock/testing/alloc_counter.hpp"

namespace gibbsflock {
namespace {

using testing::make;
constexpr double kPi = std::numbers::pi;

Eigen::Matrix3Xd draw(const Sampler& s, const Vec3& u_g, double u_max = 0.4) {
  Eigen::Matrix3Xd out(3, s.capacity());
  const int n = s.sample(u_g, u_max, out);
  EXPECT_GE(n, 1);
  EXPECT_LE(n, s.capacity());
  return out.leftCols(n);
}

// Accurate angle between two vectors (atan2 of |a x b| and a . b).
double angle(const Vec3& a, const Vec3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

int count_close(const Eigen::Matrix3Xd& m, const Vec3& x, double tol) {
  int c = 0;
  for (Eigen::Index k = 0; k < m.cols(); ++k) c += (m.col(k) - x).norm() < tol ? 1 : 0;
  return c;
}

std::string yaml(double k_u, const char* frame, bool zero = false) {
  return "{type: heuristic_cone, k_u: " + std::to_string(k_u) + ", frame: " + frame +
         (zero ? ", include_zero: true}" : "}");
}

Vec3 random_direction(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Vec3 v;
  do v = Vec3(g(rng), g(rng), g(rng));
  while (v.norm() < 1e-3);
  return v.normalized();
}

void expect_no_duplicates(const Eigen::Matrix3Xd& u) {
  for (Eigen::Index a = 0; a < u.cols(); ++a)
    for (Eigen::Index b = a + 1; b < u.cols(); ++b) ASSERT_GT((u.col(a) - u.col(b)).norm(), 1e-6) << a << ", " << b;
}

TEST(HeuristicCone, DefaultsAreThePapers) {
  auto s = make<Sampler>("{type: heuristic_cone}");
  // k_u = 0.2, world frame: at u_g = +z the pole and the phi = 60 deg ring (30 deg away) are kept.
  EXPECT_EQ(draw(*s, Vec3(0, 0, 0.3)).cols(), 26);
}

TEST(HeuristicCone, WithoutExactHeuristicTheSetIsTheGridInTheCone) {
  // u_g at theta = 15 deg on the equator, off the grid. Within 36 deg (k_u = 0.2) by hand:
  // (theta, phi) = (0, 0) 15 deg, (30, 0) 15 deg, (0, +-30) and (30, +-30) 33.2 deg; (-30, 0) and (60, 0)
  // are 45 deg away, (-30, +-30) and (60, +-30) 52.3 deg, phi = 60 at least 60 deg: 6 grid directions.
  const double t = 15.0 * kPi / 180.0;
  const Vec3 u_g = 0.3 * Vec3(std::cos(t), std::sin(t), 0.0);
  auto paper = make<Sampler>("{type: heuristic_cone, exact_heuristic: false}");
  auto exact = make<Sampler>("{type: heuristic_cone}");
  const Eigen::Matrix3Xd u = draw(*paper, u_g);
  ASSERT_EQ(u.cols(), 12);               // 6 directions x 2 magnitudes
  EXPECT_EQ(draw(*exact, u_g).cols(), 14);  // and the exact direction at each magnitude
  const double d30 = 30.0 * kPi / 180.0;
  auto e = [](double th, double ph) { return Vec3(std::cos(ph) * std::cos(th), std::cos(ph) * std::sin(th), std::sin(ph)); };
  // Grid order (phi outer, theta inner), magnitude 0.2 first.
  const std::vector<Vec3> expected = {e(0, 0), e(d30, 0), e(0, d30), e(d30, d30), e(0, -d30), e(d30, -d30)};
  for (size_t k = 0; k < expected.size(); ++k) {
    EXPECT_LT((u.col(static_cast<Eigen::Index>(k)) - 0.2 * expected[k]).norm(), 1e-12) << k;
    EXPECT_LT((u.col(static_cast<Eigen::Index>(k + 6)) - 0.4 * expected[k]).norm(), 1e-12) << k;
  }
  EXPECT_EQ(count_close(u, 0.4 * u_g.normalized(), 1e-9), 0);  // u_g's own direction is not offered
  // u_g on the grid (+x): the same 5 directions either way.
  EXPECT_EQ(draw(*paper, Vec3(0.7, 0, 0)).cols(), 10);
  // Heuristic frame: the pole is a grid direction for k_phi = 12, so the set is the same either way.
  auto local = make<Sampler>("{type: heuristic_cone, frame: heuristic, exact_heuristic: false}");
  EXPECT_EQ(draw(*local, u_g).cols(), draw(*make<Sampler>("{type: heuristic_cone, frame: heuristic}"), u_g).cols());
}

TEST(HeuristicCone, WithoutExactHeuristicAnEmptyConeIsAnError) {
  // k_u = 0.01 (1.8 deg) around an off-grid u_g holds no grid direction.
  auto thin = make<Sampler>("{type: heuristic_cone, k_u: 0.01, exact_heuristic: false}");
  const double t = 15.0 * kPi / 180.0;
  Eigen::Matrix3Xd out(3, thin->capacity());
  EXPECT_THROW(thin->sample(Vec3(std::cos(t), std::sin(t), 0.0), 0.4, out), std::runtime_error);
  EXPECT_EQ(thin->sample(Vec3(1.0, 0.0, 0.0), 0.4, out), 2);  // on the grid: itself
  // Heuristic frame, k_phi = 5: no grid direction within 1.8 deg of +z, known at configure time.
  EXPECT_THROW(make<Sampler>("{type: heuristic_cone, k_u: 0.01, k_phi: 5, frame: heuristic, exact_heuristic: false}"),
               ConfigError);
}

TEST(HeuristicCone, WorldFrameHandCounts) {
  auto s = make<Sampler>(yaml(0.2, "world"));
  // u_g = +z: pole (0 deg) + ring phi = 60 (30 deg) = 13; the exact direction is the pole itself.
  const Eigen::Matrix3Xd up = draw(*s, Vec3(0, 0, 2.0));
  EXPECT_EQ(up.cols(), 26);
  // u_g = +x: theta = 0, +-30 on the equator and phi = +-30 at theta = 0 (all 30 deg or less);
  // (theta, phi) = (30, 30) is 41.4 deg away, phi = 60 is 60: 5 directions (the exact one is (1,0,0)).
  const Eigen::Matrix3Xd ex = draw(*s, Vec3(0.7, 0, 0));
  EXPECT_EQ(ex.cols(), 10);
  // The world-frame count depends on where u_g points (pole clustering).
  EXPECT_NE(up.cols(), ex.cols());
  // A generic direction gets the exact direction on top of the grid's.
  const Vec3 g = Vec3(1.0, 0.3, 0.2).normalized();
  const Eigen::Matrix3Xd gen = draw(*s, g);
  EXPECT_EQ(count_close(gen, 0.2 * g, 1e-12), 1);
  EXPECT_EQ(count_close(gen, 0.4 * g, 1e-12), 1);
  EXPECT_LT((gen.col(0) - 0.2 * g).norm(), 1e-15);  // the exact direction comes first
}

TEST(HeuristicCone, WorldFrameIsTheFilteredUniformGridPlusTheExactDirection) {
  auto cone = make<Sampler>(yaml(0.2, "world"));
  auto uni = make<Sampler>("{type: uniform}");
  const Eigen::Matrix3Xd all = draw(*uni, Vec3::Zero());
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 300; ++trial) {
    const Vec3 d = random_direction(rng);
    const Vec3 u_g = 0.37 * d;
    const Eigen::Matrix3Xd u = draw(*cone, u_g);
    int expected = 0;
    for (Eigen::Index k = 0; k < all.cols(); ++k) {
      const bool inside = angle(all.col(k), d) <= 0.2 * kPi + 1e-9;
      const bool same = (all.col(k).normalized() - d).norm() < 1e-9;
      if (inside && !same) {
        ++expected;
        EXPECT_EQ(count_close(u, all.col(k), 1e-12), 1) << "grid candidate " << k << " missing";
      }
    }
    expected += 2;  // the exact direction at both magnitudes
    EXPECT_EQ(u.cols(), expected) << d.transpose();
  }
}

TEST(HeuristicCone, EveryCandidateIsInsideTheConeAndTheExactDirectionIsThere) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> mag(-6.0, 1.0);
  for (const char* frame : {"world", "heuristic"})
    for (double k_u : {0.05, 0.1, 0.2, 0.25, 0.35, 0.5, 0.75, 1.0}) {
      auto s = make<Sampler>(yaml(k_u, frame, true));
      for (int trial = 0; trial < 200; ++trial) {
        const Vec3 d = random_direction(rng);
        const Vec3 u_g = std::pow(10.0, mag(rng)) * d;
        const Eigen::Matrix3Xd u = draw(*s, u_g);
        ASSERT_EQ(u.col(u.cols() - 1), Vec3::Zero());  // include_zero: last
        for (Eigen::Index k = 0; k + 1 < u.cols(); ++k) {
          ASSERT_LE(angle(u.col(k), u_g), k_u * kPi + 1e-9) << frame << " k_u " << k_u << " column " << k;
          const double n = u.col(k).norm();
          ASSERT_TRUE(std::abs(n - 0.2) < 1e-14 || std::abs(n - 0.4) < 1e-14) << n;
        }
        ASSERT_EQ(count_close(u, 0.2 * d, 1e-12), 1) << frame << " k_u " << k_u;
        ASSERT_EQ(count_close(u, 0.4 * d, 1e-12), 1) << frame << " k_u " << k_u;
        ASSERT_EQ(count_close(u, Vec3::Zero(), 1e-9), 1);
        expect_no_duplicates(u);
      }
    }
}

TEST(HeuristicCone, HeuristicFrameCountDoesNotDependOnTheDirection) {
  struct Case {
    double k_u;
    int directions;  // at u_g = +z, by hand
  };
  // Polar angles of the grid around +z: 0 (pole), 30 (phi = 60 ring), 60 (phi = 30), 90 (equator), ...
  // k_u = 0.2 (36 deg): 1 + 12; k_u = 0.4 (72 deg): 1 + 12 + 12; k_u = 0.1 (18 deg): the pole alone;
  // k_u = 1: the whole grid (62).
  const Case cases[] = {{0.2, 13}, {0.4, 25}, {0.1, 1}, {1.0, 62}};
  std::mt19937_64 rng(3);
  for (const Case& c : cases) {
    auto s = make<Sampler>(yaml(c.k_u, "heuristic"));
    EXPECT_EQ(draw(*s, Vec3(0, 0, 1)).cols(), 2 * c.directions) << c.k_u;
    EXPECT_EQ(draw(*s, Vec3(0, 0, -1)).cols(), 2 * c.directions) << c.k_u;
    for (int trial = 0; trial < 1000; ++trial) {
      const Vec3 u_g = (0.01 + trial * 0.003) * random_direction(rng);
      ASSERT_EQ(draw(*s, u_g).cols(), 2 * c.directions) << c.k_u << " " << u_g.transpose();
    }
    EXPECT_GE(s->capacity(), 2 * c.directions);
  }
}

TEST(HeuristicCone, HeuristicFrameIsTheGridRotatedOntoUg) {
  auto s = make<Sampler>(yaml(0.2, "heuristic"));
  // At u_g = +z the rotation is the identity: the same set as the world frame.
  auto w = make<Sampler>(yaml(0.2, "world"));
  const Eigen::Matrix3Xd a = draw(*s, Vec3::UnitZ()), b = draw(*w, Vec3::UnitZ());
  ASSERT_EQ(a.cols(), b.cols());
  for (Eigen::Index k = 0; k < a.cols(); ++k) EXPECT_EQ(count_close(b, a.col(k), 1e-12), 1);
  // Elsewhere: per magnitude, one candidate at 0 deg from u_g and 12 at 30 deg, 30 deg apart around
  // the axis (neighbours on the ring are 2 sin(15 deg) sin(30 deg) apart as unit vectors).
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 100; ++trial) {
    const Vec3 d = random_direction(rng);
    const Eigen::Matrix3Xd u = draw(*s, 0.5 * d);
    ASSERT_EQ(u.cols(), 26);
    std::vector<double> ang;
    for (Eigen::Index k = 0; k < 13; ++k) ang.push_back(angle(u.col(k), d));
    std::sort(ang.begin(), ang.end());
    EXPECT_LT(ang[0], 1e-12);
    for (int k = 1; k < 13; ++k) EXPECT_NEAR(ang[static_cast<size_t>(k)], kPi / 6, 1e-12);
    for (Eigen::Index k = 1; k < 13; ++k) {
      double nearest = 1e9;
      for (Eigen::Index j = 1; j < 13; ++j)
        if (j != k) nearest = std::min(nearest, (u.col(k) - u.col(j)).norm() / 0.2);
      EXPECT_NEAR(nearest, 2.0 * std::sin(kPi / 12) * std::sin(kPi / 6), 1e-12);
    }
  }
}

TEST(HeuristicCone, FallsBackToUniformAtZeroHeuristic) {
  auto uni = make<Sampler>("{type: uniform}");
  const Eigen::Matrix3Xd all = draw(*uni, Vec3::Zero());
  for (const char* frame : {"world", "heuristic"}) {
    auto s = make<Sampler>(yaml(0.2, frame));
    EXPECT_GE(s->capacity(), 124);
    for (const Vec3& u_g : {Vec3(0, 0, 0), Vec3(1e-12, -2e-12, 0), Vec3(0, 0, 9e-10)}) {
      const Eigen::Matrix3Xd u = draw(*s, u_g);
      ASSERT_EQ(u.cols(), all.cols()) << frame;
      EXPECT_EQ(u, all) << frame;
    }
    // Just above the threshold it is a cone again.
    EXPECT_LT(draw(*s, Vec3(0, 0, 2e-9)).cols(), 124);
  }
}

TEST(HeuristicCone, NeverEmptyForANarrowCone) {
  auto s = make<Sampler>(yaml(0.01, "world"));
  const Vec3 g = Vec3(0.3, 0.2, 0.1);
  const Eigen::Matrix3Xd u = draw(*s, g);
  EXPECT_EQ(u.cols(), 2);  // only u_g's own direction, at both magnitudes
  EXPECT_LT((u.col(1) - 0.4 * g.normalized()).norm(), 1e-15);
}

TEST(HeuristicCone, CapacityBoundsEveryDraw) {
  std::mt19937_64 rng(13);
  for (const char* frame : {"world", "heuristic"})
    for (double k_u : {0.2, 1.0}) {
      auto s = make<Sampler>(yaml(k_u, frame, true));
      int most = 0;
      for (int trial = 0; trial < 500; ++trial) most = std::max(most, static_cast<int>(draw(*s, random_direction(rng)).cols()));
      most = std::max(most, static_cast<int>(draw(*s, Vec3::Zero()).cols()));
      EXPECT_LE(most, s->capacity());
      if (k_u == 1.0) {
        EXPECT_EQ(most, s->capacity()) << frame;  // attained: every grid direction (+ u_g's)
      }
    }
}

TEST(HeuristicCone, RejectsBadParameters) {
  EXPECT_THROW(make<Sampler>("{type: heuristic_cone, k_u: 0}"), ConfigError);
  EXPECT_THROW(make<Sampler>("{type: heuristic_cone, k_u: 1.5}"), ConfigError);
  EXPECT_THROW(make<Sampler>("{type: heuristic_cone, frame: body}"), ConfigError);
  EXPECT_THROW(make<Sampler>("{type: heuristic_cone, n_u: 0}"), ConfigError);
}

TEST(HeuristicCone, SampleDoesNotAllocate) {
  if (!gibbsflock::testing::allocation_counting()) GTEST_SKIP() << "allocation counting is off under AddressSanitizer";
  ASSERT_GE(gibbsflock::testing::allocation_self_check(), 4);
  for (const char* frame : {"world", "heuristic"}) {
    auto s = make<Sampler>(yaml(0.2, frame, true));
    Eigen::Matrix3Xd out(3, s->capacity());
    long allocations = 0;
    int n = 0;
    {
      const gibbsflock::testing::AllocationScope scope;
      for (int k = 0; k < 20; ++k) n += s->sample(Vec3(0.1 * k - 1.0, 0.3, 0.05 * k), 0.4, out);
      n += s->sample(Vec3::Zero(), 0.4, out);
      allocations = scope.count();
    }
    EXPECT_GT(n, 0);
    EXPECT_EQ(allocations, 0) << frame;
  }
}

}  // namespace
}  // namespace gibbsflock
