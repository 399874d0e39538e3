// uniform sampler: the distinct directions of the 12 x 12 (theta, phi) grid
// counted by hand, magnitudes, no duplicates, include_zero, u_max scaling,
// other grid sizes, declared bounds, no allocation in sample().
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <vector>

#include "support/plugin_test.hpp"

#include "gibbsflock/testing/alloc_counter.hpp"

namespace gibbsflock {
namespace {

using testing::make;
constexpr double kPi = std::numbers::pi;

Eigen::Matrix3Xd draw(const Sampler& s, const Vec3& u_g, double u_max, int* count = nullptr) {
  Eigen::Matrix3Xd out(3, s.capacity());
  const int n = s.sample(u_g, u_max, out);
  if (count) *count = n;
  return out.leftCols(n);
}

Vec3 dir(double theta_deg, double phi_deg) {
  const double t = theta_deg * kPi / 180.0, p = phi_deg * kPi / 180.0;
  return Vec3(std::cos(p) * std::cos(t), std::cos(p) * std::sin(t), std::sin(p));
}

int count_close(const Eigen::Matrix3Xd& m, const Vec3& x, double tol) {
  int c = 0;
  for (Eigen::Index k = 0; k < m.cols(); ++k) c += (m.col(k) - x).norm() < tol ? 1 : 0;
  return c;
}

// The 12 x 12 grid, by hand. phi = k2 * 30 deg, k2 = 0..11:
//  - phi = 90 and 270 deg are the poles: 12 thetas each give +z (resp. -z): 2 directions;
//  - phi = 0 and 180 deg are both the equator: phi = 180 at theta is phi = 0 at theta + 180: 12 directions;
//  - phi in (90, 270) deg has cos(phi) < 0: e(theta, phi) = e(theta + 180, 180 - phi), so 120, 150,
//    210, 240 deg repeat 60, 30, -30, -60 deg (theta + 180 is on the grid since k_theta is even);
//  - phi = 30, 60, 300 (-60), 330 (-30) deg: 4 rings x 12 = 48 directions.
// Distinct: 2 + 12 + 48 = 62; with n_u = 2 magnitudes: 124 candidates.
std::vector<Vec3> hand_directions() {
  std::vector<Vec3> d;
  d.push_back(Vec3::UnitZ());
  d.push_back(-Vec3::UnitZ());
  for (double phi : {0.0, 30.0, 60.0, -30.0, -60.0})
    for (int k = 0; k < 12; ++k) d.push_back(dir(30.0 * k, phi));
  return d;
}

TEST(Uniform, TwelveByTwelveHasSixtyTwoDirectionsTimesTwoMagnitudes) {
  auto s = make<Sampler>("{type: uniform}");
  int n = 0;
  const Eigen::Matrix3Xd u = draw(*s, Vec3(0.1, 0.2, 0.0), 0.4, &n);
  EXPECT_EQ(n, 124);
  EXPECT_EQ(s->capacity(), 124);
  const std::vector<Vec3> hand = hand_directions();
  ASSERT_EQ(hand.size(), 62u);
  // Every hand direction appears exactly once at each magnitude, and nothing else.
  for (const Vec3& d : hand) {
    EXPECT_EQ(count_close(u, 0.2 * d, 1e-12), 1) << d.transpose();
    EXPECT_EQ(count_close(u, 0.4 * d, 1e-12), 1) << d.transpose();
  }
  // Magnitude outer: the first 62 have |u| = u_max/2, the next 62 |u| = u_max.
  for (int k = 0; k < n; ++k) EXPECT_NEAR(u.col(k).norm(), k < 62 ? 0.2 : 0.4, 1e-15) << k;
  // Same direction order in both magnitude blocks.
  for (int k = 0; k < 62; ++k) EXPECT_LT((2.0 * u.col(k) - u.col(62 + k)).norm(), 1e-15);
  // The first direction is theta = phi = 0.
  EXPECT_LT((u.col(0) - 0.2 * Vec3::UnitX()).norm(), 1e-15);
}

TEST(Uniform, NoDuplicateCandidates) {
  for (const char* yaml : {"{type: uniform}", "{type: uniform, k_theta: 16, k_phi: 8, n_u: 3}",
                           "{type: uniform, k_theta: 7, k_phi: 9}", "{type: uniform, k_theta: 36, k_phi: 36}"}) {
    auto s = make<Sampler>(yaml);
    const Eigen::Matrix3Xd u = draw(*s, Vec3::UnitX(), 0.4);
    for (Eigen::Index a = 0; a < u.cols(); ++a)
      for (Eigen::Index b = a + 1; b < u.cols(); ++b)
        ASSERT_GT((u.col(a) - u.col(b)).norm(), 1e-6) << yaml << " columns " << a << ", " << b;
  }
}

TEST(Uniform, OtherGridSizes) {
  struct Case {
    const char* yaml;
    int directions;
  };
  // k_phi = 4: phi = 0, 90, 180, 270: the equator (180 repeats 0) + 2 poles = k_theta + 2.
  // k_phi = 5 (odd): phi = 0, 72, 144, 216, 288; 144 is elevation 36 at theta + 180, which is not a
  //   grid elevation, so nothing repeats: 5 rings x 12.
  // k_theta = 7 (odd): theta + 180 is not a grid azimuth, so the rings phi and 180 - phi are both
  //   new: the 10 rings other than the poles x 7 + 2 poles = 72.
  // k_theta = k_phi = 1: e(0, 0) = +x only.
  const Case cases[] = {{"{type: uniform, k_theta: 8, k_phi: 4}", 10},
                        {"{type: uniform, k_theta: 12, k_phi: 5}", 60},
                        {"{type: uniform, k_theta: 7, k_phi: 12}", 72},
                        {"{type: uniform, k_theta: 1, k_phi: 1}", 1}};
  for (const Case& c : cases) {
    auto s = make<Sampler>(c.yaml);
    int n = 0;
    draw(*s, Vec3::Zero(), 0.4, &n);
    EXPECT_EQ(n, 2 * c.directions) << c.yaml;
  }
}

TEST(Uniform, MagnitudesFollowUMaxAndNu) {
  auto s = make<Sampler>("{type: uniform, n_u: 4}");
  int n = 0;
  const Eigen::Matrix3Xd u = draw(*s, Vec3::Zero(), 1.0, &n);
  ASSERT_EQ(n, 62 * 4);
  for (int k = 0; k < n; ++k) EXPECT_NEAR(u.col(k).norm(), 0.25 * (k / 62 + 1), 1e-15);
  // sample()'s u_max is used, not the scene's 0.4.
  const Eigen::Matrix3Xd u2 = draw(*s, Vec3::Zero(), 2.0);
  EXPECT_NEAR(u2.colwise().norm().maxCoeff(), 2.0, 1e-15);
  EXPECT_NEAR(u2.colwise().norm().minCoeff(), 0.5, 1e-15);
}

TEST(Uniform, IncludeZeroAddsOneZeroCandidateLast) {
  auto s = make<Sampler>("{type: uniform, include_zero: true}");
  int n = 0;
  const Eigen::Matrix3Xd u = draw(*s, Vec3::Zero(), 0.4, &n);
  EXPECT_EQ(n, 125);
  EXPECT_EQ(s->capacity(), 125);
  EXPECT_EQ(u.col(124), Vec3::Zero());
  EXPECT_EQ(count_close(u, Vec3::Zero(), 1e-12), 1);
  auto s0 = make<Sampler>("{type: uniform}");
  EXPECT_EQ(count_close(draw(*s0, Vec3::Zero(), 0.4), Vec3::Zero(), 1e-3), 0);  // not by default
}

TEST(Uniform, IgnoresHeuristic) {
  auto s = make<Sampler>("{type: uniform}");
  EXPECT_EQ(draw(*s, Vec3(0.3, -0.1, 0.2), 0.4), draw(*s, Vec3::Zero(), 0.4));
}

TEST(Uniform, RejectsBadParameters) {
  EXPECT_THROW(make<Sampler>("{type: uniform, k_theta: 0}"), ConfigError);
  EXPECT_THROW(make<Sampler>("{type: uniform, n_u: 0}"), ConfigError);
  EXPECT_THROW(make<Sampler>("{type: uniform, k_phi: 1.5}"), ConfigError);
  EXPECT_THROW(make<Sampler>("{type: uniform, k_u: 0.2}"), ConfigError);  // not a uniform parameter
}

TEST(Uniform, BufferTooSmallThrows) {
  auto s = make<Sampler>("{type: uniform}");
  Eigen::Matrix3Xd out(3, s->capacity() - 1);
  EXPECT_THROW(s->sample(Vec3::Zero(), 0.4, out), std::length_error);
}

TEST(Uniform, SampleDoesNotAllocate) {
  if (!gibbsflock::testing::allocation_counting()) GTEST_SKIP() << "allocation counting is off under AddressSanitizer";
  ASSERT_GE(gibbsflock::testing::allocation_self_check(), 4);
  auto s = make<Sampler>("{type: uniform, include_zero: true}");
  Eigen::Matrix3Xd out(3, s->capacity());
  long allocations = 0;
  int n = 0;
  {
    const gibbsflock::testing::AllocationScope scope;
    for (int k = 0; k < 10; ++k) n += s->sample(Vec3(0.1, 0.0, 0.0), 0.4, out);
    allocations = scope.count();
  }
  EXPECT_EQ(n, 1250);
  EXPECT_EQ(allocations, 0);
}

}  // namespace
}  // namespace gibbsflock
