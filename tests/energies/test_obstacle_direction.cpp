// obstacle_direction: the risk sectors of rho, psi_od against hand values,
// the bypass direction u_gob (frame, gating, head-on), batching.
#include <gtest/gtest.h>

#include <Eigen/Geometry>  // cross(): no longer reached through FCL

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "gibbsflock/testing/builders.hpp"
#include "support/plugin_test.hpp"

namespace gibbsflock {
namespace {

using testing::make;
constexpr double kPi = std::numbers::pi;
// exp(angle) - 1 for a right angle between the predicted velocity and u_go (python).
constexpr double kDirRight = 3.8104773809653514;

using testing::sphere;
using testing::static_point;

// psi_od of one candidate (p, v) against `obstacles`, with reference direction u_go.
double psi(const Energy& e, const Vec3& p, const Vec3& v, const std::vector<BetaPoint>& obstacles,
           const Vec3& u_go) {
  Agent a;
  a.state = RobotState{p, v};
  a.obstacles = obstacles;
  UnaryInput in{a, std::span<const BetaPoint>(obstacles), {}, 0.15, u_go, u_go, Limits{}};
  Eigen::Matrix3Xd pm = p, vm = v;
  Eigen::VectorXd out = Eigen::VectorXd::Zero(1);
  e.add_unary(in, pm, vm, out);
  return out(0);
}

// rho alone: psi_od / (k_od (exp(pi/2) - 1)) with v = 0.3 x and u_go = y (a right angle).
double rho_of(const Energy& e, const Vec3& beta, double k_od = 10.0) {
  return psi(e, Vec3::Zero(), Vec3(0.3, 0, 0), {static_point(beta)}, Vec3::UnitY()) / (k_od * kDirRight);
}

HeuristicSum heuristic(const Energy& e, const RobotState& s, const std::vector<BetaPoint>& obstacles) {
  Agent a;
  a.state = s;
  a.obstacles = obstacles;
  HeuristicInput in{a, {}, ReferenceSample{}, Limits{}};  // r_c = 0.12
  HeuristicSum sum;
  e.add_heuristic(in, sum);
  return sum;
}

// Geometry used below: robot at the origin moving +x at 0.3 m/s, a static beta at
// (0.3, y, 0); r_beta + r_c = 0.12, (1 + k_delta)(r_beta + r_c) = 0.18, lambda = 2/3,
// z = y / 0.18. Values from python with the formulas of docs/algorithm.md ("Risk sectors").

TEST(ObstacleDirection, SectorIHighestRisk) {
  auto e = make<Energy>("{type: obstacle_direction}");
  // y = 0.05: z = 0.2778 < lambda -> rho = k_rho = 2; psi = 10*2*(e^(pi/2) - 1).
  EXPECT_NEAR(psi(*e, Vec3::Zero(), Vec3(0.3, 0, 0), {static_point(Vec3(0.3, 0.05, 0))}, Vec3::UnitY()),
              76.20954761930703, 1e-9);
  EXPECT_NEAR(rho_of(*e, Vec3(0.3, 0.0, 0)), 2.0, 1e-12);  // straight at it
  auto e3 = make<Energy>("{type: obstacle_direction, k_rho: 3.5}");
  EXPECT_NEAR(rho_of(*e3, Vec3(0.3, 0.05, 0)), 3.5, 1e-12);
}

TEST(ObstacleDirection, SectorIIIIIBump) {
  auto e = make<Energy>("{type: obstacle_direction}");
  // y = 0.15: z = 0.8333 in [lambda, 1): 0.5(1 + cos(pi (z - 0.3)/0.7)) = 0.13347406408508666;
  // psi = 10 * that * (e^(pi/2) - 1) = 5.085999021417425.
  EXPECT_NEAR(psi(*e, Vec3::Zero(), Vec3(0.3, 0, 0), {static_point(Vec3(0.3, 0.15, 0))}, Vec3::UnitY()),
              5.085999021417425, 1e-9);
  // z = 0.7 (y = 0.126): 0.38873953302184217.
  EXPECT_NEAR(rho_of(*e, Vec3(0.3, 0.126, 0)), 0.38873953302184217, 1e-9);
}

TEST(ObstacleDirection, SectorIVSafe) {
  auto e = make<Energy>("{type: obstacle_direction}");
  // y = 0.2: z = 1.11 >= 1 -> rho = 0 (theta_ib = 0.588 > theta_III = 0.523).
  EXPECT_EQ(rho_of(*e, Vec3(0.3, 0.2, 0)), 0.0);
  EXPECT_EQ(heuristic(*e, RobotState{Vec3::Zero(), Vec3(0.3, 0, 0)}, {static_point(Vec3(0.3, 0.2, 0))}).total,
            Vec3::Zero());
  EXPECT_EQ(rho_of(*e, Vec3(0.3, 0.181, 0)), 0.0);  // just beyond z = 1
  EXPECT_GT(rho_of(*e, Vec3(0.3, 0.179, 0)), 0.0);  // just inside
}

TEST(ObstacleDirection, MovingAwayGivesNothing) {
  auto e = make<Energy>("{type: obstacle_direction}");
  const std::vector<BetaPoint> behind = {static_point(Vec3(-0.3, 0.05, 0))};
  EXPECT_EQ(psi(*e, Vec3::Zero(), Vec3(0.3, 0, 0), behind, Vec3::UnitY()), 0.0);
  EXPECT_EQ(heuristic(*e, RobotState{Vec3::Zero(), Vec3(0.3, 0, 0)}, behind).total, Vec3::Zero());
  // Moving exactly sideways (theta_ib = pi/2), even when close: rho = 0.
  const std::vector<BetaPoint> beside = {static_point(Vec3(0.0, 0.1, 0))};
  EXPECT_EQ(psi(*e, Vec3::Zero(), Vec3(0.3, 0, 0), beside, Vec3::UnitY()), 0.0);
  EXPECT_EQ(heuristic(*e, RobotState{Vec3::Zero(), Vec3(0.3, 0, 0)}, beside).total, Vec3::Zero());
}

TEST(ObstacleDirection, MiddleBumpCaseEmptyForPaperDelta) {
  // delta = 0.3 < lambda = 2/3: rho is k_rho below lambda and the cosine bump above it; it never
  // takes the middle value 1 and jumps from 2 to 0.5(1 + cos(pi (2/3 - 0.3)/0.7)) at lambda.
  auto e = make<Energy>("{type: obstacle_direction}");
  for (double z = 0.0; z < 1.2; z += 0.01) {
    const double r = rho_of(*e, Vec3(0.3, 0.18 * z, 0));
    double expect;
    if (z < 2.0 / 3.0 - 1e-9) expect = 2.0;
    else if (z < 1.0 - 1e-9) expect = 0.5 * (1.0 + std::cos(kPi * (z - 0.3) / 0.7));
    else expect = 0.0;
    if (std::abs(z - 2.0 / 3.0) < 1e-6 || std::abs(z - 1.0) < 1e-6) continue;  // boundary rounding
    EXPECT_NEAR(r, expect, 1e-6) << "z=" << z;
    EXPECT_GT(std::abs(r - 1.0), 0.05) << "z=" << z;
  }
  // With delta > lambda the middle case exists: z = 0.7 in [lambda, delta) -> 1.
  auto e8 = make<Energy>("{type: obstacle_direction, delta: 0.8}");
  EXPECT_NEAR(rho_of(*e8, Vec3(0.3, 0.126, 0)), 1.0, 1e-12);
  // and z = 0.9 in [delta, 1): 0.5(1 + cos(pi 0.1/0.2)) = 0.5.
  EXPECT_NEAR(rho_of(*e8, Vec3(0.3, 0.162, 0)), 0.5, 1e-9);
  // k_delta changes lambda and the cone: k_delta = 1 -> 2 r = 0.24, lambda = 0.5; y = 0.15 -> z = 0.625
  // in [delta, 1): 0.5(1 + cos(pi 0.325/0.7)).
  auto ek = make<Energy>("{type: obstacle_direction, k_delta: 1.0}");
  EXPECT_NEAR(rho_of(*ek, Vec3(0.3, 0.15, 0)), 0.5 * (1.0 + std::cos(kPi * 0.325 / 0.7)), 1e-9);
}

TEST(ObstacleDirection, DeltaAsBandFractionGivesFourSectors) {
  // delta_as band_fraction: rho = 1 on [lambda, z_d), z_d = lambda + delta (1 - lambda) = 2/3 + 0.3/3 = 0.76667,
  // then 0.5(1 + cos(pi (z - z_d)/(1 - z_d))) on [z_d, 1); z = y / 0.18 as above.
  auto band = make<Energy>("{type: obstacle_direction, delta_as: band_fraction}");
  auto written = make<Energy>("{type: obstacle_direction}");
  EXPECT_NEAR(rho_of(*band, Vec3(0.3, 0.09, 0)), 2.0, 1e-12);                  // z = 0.5: Sector I
  EXPECT_NEAR(rho_of(*band, Vec3(0.3, 0.126, 0)), 1.0, 1e-12);                 // z = 0.7: Sector II
  EXPECT_NEAR(rho_of(*written, Vec3(0.3, 0.126, 0)), 0.38873953302184217, 1e-9);  // as written: the cosine
  EXPECT_NEAR(rho_of(*band, Vec3(0.3, 0.144, 0)), 0.9504844339512093, 1e-9);   // z = 0.8: Sector III (python)
  EXPECT_NEAR(rho_of(*band, Vec3(0.3, 0.162, 0)), 0.3887395330218425, 1e-9);   // z = 0.9
  EXPECT_EQ(rho_of(*band, Vec3(0.3, 0.2, 0)), 0.0);                            // z = 1.11: Sector IV
  // Continuous at z_d (the cosine starts at 1), unlike the written reading's jump at lambda.
  EXPECT_NEAR(rho_of(*band, Vec3(0.3, 0.18 * 0.7666, 0)), 1.0, 1e-12);
  EXPECT_NEAR(rho_of(*band, Vec3(0.3, 0.18 * 0.7668, 0)), 1.0, 1e-5);
}

TEST(ObstacleDirection, AngleTermUsesPredictedVelocityAndUgo) {
  auto e = make<Energy>("{type: obstacle_direction}");
  const std::vector<BetaPoint> obs = {static_point(Vec3(0.3, 0.05, 0))};
  // Aligned with u_go: angle 0, no cost even in sector I.
  EXPECT_EQ(psi(*e, Vec3::Zero(), Vec3(0.3, 0, 0), obs, Vec3(2, 0, 0)), 0.0);
  // 60 degrees: 10 * 2 * (e^(pi/3) - 1).
  const Vec3 u60(std::cos(kPi / 3), std::sin(kPi / 3), 0);
  EXPECT_NEAR(psi(*e, Vec3::Zero(), Vec3(0.3, 0, 0), obs, 3.0 * u60), 20.0 * (std::exp(kPi / 3) - 1), 1e-9);
  // Opposite: 10 * 2 * (e^pi - 1).
  EXPECT_NEAR(psi(*e, Vec3::Zero(), Vec3(0.3, 0, 0), obs, -Vec3::UnitX()), 20.0 * (std::exp(kPi) - 1), 1e-9);
  // No reference direction, or no velocity: 0.
  EXPECT_EQ(psi(*e, Vec3::Zero(), Vec3(0.3, 0, 0), obs, Vec3::Zero()), 0.0);
  EXPECT_EQ(psi(*e, Vec3::Zero(), Vec3::Zero(), obs, Vec3::UnitY()), 0.0);
}

TEST(ObstacleDirection, UnarySumsOverObstaclesWithRelativeVelocity) {
  auto e = make<Energy>("{type: obstacle_direction}");
  const Vec3 v(0.3, 0, 0);
  // Sector I (rho 2) + sector II/III (rho 0.13347406408508666), one right-angle term.
  EXPECT_NEAR(psi(*e, Vec3::Zero(), v, {static_point(Vec3(0.3, 0.05, 0)), static_point(Vec3(0.3, -0.15, 0))},
                  Vec3::UnitY()),
              10.0 * (2.0 + 0.13347406408508666) * kDirRight, 1e-9);
  // A dynamic beta moving with the robot: v_ib = 0, no risk.
  EXPECT_EQ(psi(*e, Vec3::Zero(), v, {sphere(Vec3(0.4, 0, 0), 0.12, v)}, Vec3::UnitY()), 0.0);
  // A dynamic beta (r = 0.12) ahead, coming towards us: r_beta + r_c = 0.24, so at y = 0.2 it is in
  // sector I (z = 0.2/0.36 < lambda), while a static point there is safe.
  EXPECT_NEAR(psi(*e, Vec3::Zero(), v, {sphere(Vec3(0.6, 0.2, 0), 0.12, Vec3(-0.3, 0, 0))}, Vec3::UnitY()),
              20.0 * kDirRight, 1e-9);
  EXPECT_EQ(psi(*e, Vec3::Zero(), v, {static_point(Vec3(0.6, 0.2, 0))}, Vec3::UnitY()), 0.0);
}

TEST(ObstacleDirection, BypassHandValues) {
  auto e = make<Energy>("{type: obstacle_direction}");
  const RobotState s{Vec3::Zero(), Vec3(0.3, 0, 0)};
  // beta at (0.3, 0.05): theta_III = asin(0.18/|p|) = 0.6333; obstacle on the left, so the bypass
  // goes right (-y): python u_gob = (8.923881517058117, -4.512686413823649, 0).
  HeuristicSum sum = heuristic(*e, s, {static_point(Vec3(0.3, 0.05, 0))});
  EXPECT_NEAR((sum.total - Vec3(8.923881517058117, -4.512686413823649, 0)).norm(), 0.0, 1e-9);
  EXPECT_EQ(sum.total, sum.avoidance);
  // beta at (0.3, 0.15): (9.947184905645283, -1.026407547177357, 0).
  sum = heuristic(*e, s, {static_point(Vec3(0.3, 0.15, 0))});
  EXPECT_NEAR((sum.total - Vec3(9.947184905645283, -1.026407547177357, 0)).norm(), 0.0, 1e-9);
  // Mirror: beta on the right -> bypass to the left.
  sum = heuristic(*e, s, {static_point(Vec3(0.3, -0.05, 0))});
  EXPECT_NEAR((sum.total - Vec3(8.923881517058117, 4.512686413823649, 0)).norm(), 0.0, 1e-9);
  // Two betas sum; k_ob scales.
  auto e2 = make<Energy>("{type: obstacle_direction, k_ob: 2}");
  sum = heuristic(*e2, s, {static_point(Vec3(0.3, 0.05, 0)), static_point(Vec3(0.3, -0.05, 0))});
  EXPECT_NEAR((sum.total - Vec3(2 * 0.8923881517058117 * 2, 0, 0)).norm(), 0.0, 1e-9);
}

TEST(ObstacleDirection, BypassIsOnConeEdgeInMotionPlane) {
  // A general 3-D case: |u_gob| = k_ob, angle to the obstacle direction = theta_III, in the plane of p_ib, v_ib.
  auto e = make<Energy>("{type: obstacle_direction}");
  const RobotState s{Vec3(1.0, 2.0, 0.5), Vec3(0.2, 0.1, -0.1)};
  const BetaPoint b = sphere(Vec3(1.35, 2.1, 0.4), 0.12, Vec3(-0.05, 0.0, 0.05));
  const Vec3 pib = s.p - b.p, vib = s.v - b.v;
  const double theta = std::acos(-pib.dot(vib) / (pib.norm() * vib.norm()));
  const double theta3 = std::asin(std::min(1.0, 1.5 * 0.24 / pib.norm()));
  ASSERT_LT(theta, theta3);  // inside the cone
  const Vec3 u = heuristic(*e, s, {b}).total;
  EXPECT_NEAR(u.norm(), 10.0, 1e-9);
  EXPECT_NEAR(u.normalized().dot(-pib.normalized()), std::cos(theta3), 1e-9);
  EXPECT_NEAR(u.dot(pib.cross(vib)), 0.0, 1e-9);
  // On the side the robot already moves to: same side of L1 as v_ib.
  const Vec3 L1 = -pib.normalized();
  EXPECT_GT((u - u.dot(L1) * L1).dot(vib - vib.dot(L1) * L1), 0.0);
}

TEST(ObstacleDirection, NoActionWithoutRelativeVelocity) {
  auto e = make<Energy>("{type: obstacle_direction}");
  EXPECT_EQ(heuristic(*e, RobotState{Vec3::Zero(), Vec3::Zero()}, {static_point(Vec3(0.2, 0, 0))}).total,
            Vec3::Zero());
  const Vec3 v(0.2, 0.1, 0);
  EXPECT_EQ(heuristic(*e, RobotState{Vec3::Zero(), v}, {sphere(Vec3(0.3, 0.1, 0), 0.12, v)}).total, Vec3::Zero());
}

TEST(ObstacleDirection, HeadOnRobotsTurnToOppositeSidesEachToItsLeft) {
  auto e = make<Energy>("{type: obstacle_direction}");
  for (double d : {0.5, 0.3}) {
    // A at the origin moving +x, B at (d, 0, 0) moving -x; each sees the other as a dynamic beta (r 0.12).
    const RobotState A{Vec3::Zero(), Vec3(0.2, 0, 0)}, B{Vec3(d, 0, 0), Vec3(-0.2, 0, 0)};
    const Vec3 uA = heuristic(*e, A, {sphere(B.p, 0.12, B.v)}).total;
    const Vec3 uB = heuristic(*e, B, {sphere(A.p, 0.12, A.v)}).total;
    ASSERT_TRUE(uA.allFinite() && uB.allFinite());
    // theta_III = asin(min(1, 0.36/d)); python: d=0.5 -> (6.939740629158989, 7.2); d=0.3 -> (0, 10).
    const double t3 = std::asin(std::min(1.0, 0.36 / d));
    EXPECT_NEAR((uA - 10.0 * Vec3(std::cos(t3), std::sin(t3), 0)).norm(), 0.0, 1e-9) << d;
    EXPECT_NEAR((uB - 10.0 * Vec3(-std::cos(t3), -std::sin(t3), 0)).norm(), 0.0, 1e-9) << d;
    // Each to its own left (z up): left of heading h is z x h.
    EXPECT_GT(uA.dot(Vec3::UnitZ().cross(A.v)), 1.0);
    EXPECT_GT(uB.dot(Vec3::UnitZ().cross(B.v)), 1.0);
    EXPECT_LT(uA.y() * uB.y(), 0.0);  // opposite world sides
    EXPECT_NEAR(uA.z(), 0.0, 1e-12);
    EXPECT_NEAR(uB.z(), 0.0, 1e-12);
  }
  const Vec3 u = heuristic(*e, RobotState{Vec3::Zero(), Vec3(0.2, 0, 0)}, {sphere(Vec3(0.5, 0, 0), 0.12, Vec3(-0.2, 0, 0))}).total;
  EXPECT_NEAR(u.x(), 6.939740629158989, 1e-9);
  EXPECT_NEAR(u.y(), 7.199999999999999, 1e-9);
}

TEST(ObstacleDirection, HeadOnFrameStaysOrthonormal) {
  auto e = make<Energy>("{type: obstacle_direction}");
  // Vertical approach (L1 = -z): L3 falls back to x. Static point 0.5 below: theta_III = asin(0.18/0.5);
  // python (9.329523031752482, 3.6) along (-z, L2 = x cross -z = y).
  Vec3 u = heuristic(*e, RobotState{Vec3(0, 0, 1.0), Vec3(0, 0, -0.3)}, {static_point(Vec3(0, 0, 0.5))}).total;
  ASSERT_TRUE(u.allFinite());
  EXPECT_NEAR((u - Vec3(0, 3.5999999999999996, -9.329523031752482)).norm(), 0.0, 1e-9);
  // Diagonal head-on approach: z-hat is not orthogonal to L1 and must be orthogonalised, so the
  // angle to L1 stays theta_III and the norm k_ob.
  const Vec3 dir = Vec3(1, 0, 1).normalized();
  u = heuristic(*e, RobotState{Vec3::Zero(), 0.3 * dir}, {static_point(0.5 * dir)}).total;
  const double t3 = std::asin(0.18 / 0.5);
  EXPECT_NEAR(u.norm(), 10.0, 1e-9);
  EXPECT_NEAR(u.dot(dir) / 10.0, std::cos(t3), 1e-9);
  // L2 = L3 x L1 with L3 = (z - (z.L1) L1)/|.| = (-1, 0, 1)/sqrt2: L2 = (0, 1, 0)... sideways in world y.
  EXPECT_NEAR(u.y(), 10.0 * std::sin(t3), 1e-9);
}

TEST(ObstacleDirection, HeuristicAddsToExistingSums) {
  auto e = make<Energy>("{type: obstacle_direction}");
  Agent a;
  a.state = RobotState{Vec3::Zero(), Vec3(0.3, 0, 0)};
  std::vector<BetaPoint> obs = {static_point(Vec3(0.3, 0.05, 0))};
  a.obstacles = obs;
  HeuristicInput in{a, {}, ReferenceSample{}, Limits{}};
  HeuristicSum sum;
  sum.total = Vec3(1, 2, 3);
  sum.avoidance = Vec3(-1, 0, 0);
  e->add_heuristic(in, sum);
  EXPECT_NEAR((sum.total - Vec3(1 + 8.923881517058117, 2 - 4.512686413823649, 3)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((sum.avoidance - Vec3(-1 + 8.923881517058117, -4.512686413823649, 0)).norm(), 0.0, 1e-9);
}

TEST(ObstacleDirection, UnaryBatchEqualsColumnByColumnAndAdds) {
  auto e = make<Energy>("{type: obstacle_direction}");
  std::vector<BetaPoint> obs = {static_point(Vec3(0.3, 0.05, 0)), static_point(Vec3(0.2, -0.1, 0.05)),
                                sphere(Vec3(0.4, 0.1, 0), 0.12, Vec3(-0.2, 0, 0))};
  Agent a;
  a.obstacles = obs;
  const Vec3 u_go(0.1, 1.0, 0.2);
  UnaryInput in{a, std::span<const BetaPoint>(obs), {}, 0.15, u_go, u_go, Limits{}};
  const int n = 12;
  Eigen::Matrix3Xd p = 0.05 * Eigen::Matrix3Xd::Random(3, n);
  Eigen::Matrix3Xd v = 0.1 * Eigen::Matrix3Xd::Random(3, n);
  v.row(0).array() += 0.25;  // mostly towards the obstacles
  Eigen::VectorXd base = Eigen::VectorXd::Constant(n, 0.75);
  Eigen::VectorXd out = base;
  e->add_unary(in, p, v, out);
  int nonzero = 0;
  for (int m = 0; m < n; ++m) {
    Eigen::VectorXd one = Eigen::VectorXd::Zero(1);
    e->add_unary(in, p.col(m), v.col(m), one);
    EXPECT_NEAR(out(m), base(m) + one(0), 1e-12);
    EXPECT_NEAR(one(0), psi(*e, p.col(m), v.col(m), obs, u_go), 1e-12);
    nonzero += one(0) > 0.0;
  }
  EXPECT_GT(nonzero, n / 2);
}

// u_go: per_obstacle. psi_od of a candidate (p, v) for a member whose state at
// t is `now`; the obstacles are not moved (t + H = t here).
double psi_member(const Energy& e, const RobotState& now, const Vec3& p, const Vec3& v,
                  const std::vector<BetaPoint>& obstacles, const Vec3& u_avoid) {
  Agent a;
  a.state = now;
  a.obstacles = obstacles;
  UnaryInput in{a, std::span<const BetaPoint>(obstacles), {}, 0.15, u_avoid, u_avoid, Limits{}};
  Eigen::Matrix3Xd pm = p, vm = v;
  Eigen::VectorXd out = Eigen::VectorXd::Zero(1);
  e.add_unary(in, pm, vm, out);
  return out(0);
}

TEST(ObstacleDirection, PerObstacleReferenceDirections) {
  auto sum = make<Energy>("{type: obstacle_direction}");
  auto per = make<Energy>("{type: obstacle_direction, u_go: per_obstacle}");
  const RobotState now{Vec3::Zero(), Vec3(0.3, 0, 0)};
  // Two points symmetric about the path: their bypass terms cancel sideways, so the
  // summed u_go is +x, along v, and psi_od = 0; per obstacle each beta has its own
  // bypass direction, theta_III from the direction to beta, i.e. theta_III -
  // atan(0.05 / 0.3) from v; both in sector I (rho = 2).
  const std::vector<BetaPoint> pair = {static_point(Vec3(0.3, 0.05, 0)), static_point(Vec3(0.3, -0.05, 0))};
  const Vec3 u_avoid = heuristic(*sum, now, pair).avoidance;
  EXPECT_NEAR(u_avoid.y(), 0.0, 1e-12);
  EXPECT_EQ(psi_member(*sum, now, now.p, now.v, pair, u_avoid), 0.0);
  const double off_path = std::asin(0.18 / std::hypot(0.3, 0.05)) - std::atan2(0.05, 0.3);
  EXPECT_NEAR(psi_member(*per, now, now.p, now.v, pair, u_avoid), 2 * 10.0 * 2.0 * (std::exp(off_path) - 1.0),
              1e-9);
  // The reference is fixed at t: a candidate turning towards one point's bypass edge
  // pays nothing for that point and more for the other.
  const Vec3 edge = heuristic(*per, now, {pair[0]}).total.normalized();  // bypass of the left point
  const Vec3 v_edge = 0.3 * edge;
  const double other = std::acos(std::clamp(edge.dot(heuristic(*per, now, {pair[1]}).total.normalized()), -1.0, 1.0));
  // rho alone, from the summed form with u_go opposite to v (angle pi).
  const double rho_other = psi(*sum, Vec3::Zero(), v_edge, {pair[1]}, -v_edge) / (10.0 * (std::exp(kPi) - 1.0));
  ASSERT_GT(rho_other, 0.0);
  EXPECT_NEAR(psi_member(*per, now, now.p, v_edge, pair, u_avoid), 10.0 * rho_other * (std::exp(other) - 1.0), 1e-9);
  // A point outside the risk cone at t (no bypass) but inside it for the candidate:
  // the reference is away from the point.
  const std::vector<BetaPoint> side = {static_point(Vec3(0.3, 0.2, 0))};
  ASSERT_EQ(heuristic(*per, now, side).total, Vec3::Zero());
  const Vec3 v_turn(0.3, 0.1, 0);
  const Vec3 away = -side[0].p.normalized();
  const double rho_turn = psi(*sum, Vec3::Zero(), v_turn, side, -v_turn) / (10.0 * (std::exp(kPi) - 1.0));
  ASSERT_GT(rho_turn, 0.0);
  const double ang = std::acos(v_turn.normalized().dot(away));
  EXPECT_NEAR(psi_member(*per, now, now.p, v_turn, side, u_avoid), 10.0 * rho_turn * (std::exp(ang) - 1.0), 1e-9);
  // The heuristic term u_gob does not depend on the option.
  EXPECT_EQ(heuristic(*per, now, pair).total, heuristic(*sum, now, pair).total);
  EXPECT_THROW(make<Energy>("{type: obstacle_direction, u_go: bogus}"), ConfigError);
}

TEST(ObstacleDirection, DeclaredBounds) {
  EXPECT_THROW(make<Energy>("{type: obstacle_direction, delta: 0}"), ConfigError);
  EXPECT_THROW(make<Energy>("{type: obstacle_direction, delta: 1}"), ConfigError);
  EXPECT_THROW(make<Energy>("{type: obstacle_direction, k_rho: 1}"), ConfigError);
  EXPECT_THROW(make<Energy>("{type: obstacle_direction, delta_as: fraction}"), ConfigError);
  EXPECT_THROW(make<Energy>("{type: obstacle_direction, k_delta: 0}"), ConfigError);
  EXPECT_THROW(make<Energy>("{type: obstacle_direction, k_ob: 0}"), ConfigError);
  EXPECT_THROW(make<Energy>("{type: obstacle_direction, k_od: -1}"), ConfigError);
  EXPECT_NO_THROW(make<Energy>("{type: obstacle_direction, delta: 0.99, k_rho: 1.01}"));
}

}  // namespace
}  // namespace gibbsflock
