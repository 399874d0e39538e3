// obstacle_repulsion: psi_or against hand values, zero at and beyond r_f, the
// k_n switch among dense static points, u_gor against finite differences, batching,
// and the risk-cone gate.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "gibbsflock/testing/builders.hpp"
#include "support/plugin_test.hpp"

namespace gibbsflock {
namespace {

using testing::make;

using testing::sphere;
using testing::static_point;

// psi_or summed over `obstacles` at position p; `perceived` decides the range (k_n switch).
double psi(const Energy& e, const Vec3& p, const std::vector<BetaPoint>& obstacles,
           const std::vector<BetaPoint>& perceived) {
  Agent a;
  a.state.p = p;
  a.obstacles = perceived;
  UnaryInput in{a, std::span<const BetaPoint>(obstacles), {}, 0.15, Vec3::Zero(), Vec3::Zero(), Limits{}};
  Eigen::Matrix3Xd pm = p, vm = Eigen::Matrix3Xd::Zero(3, 1);
  Eigen::VectorXd out = Eigen::VectorXd::Zero(1);
  e.add_unary(in, pm, vm, out);
  return out(0);
}
double psi(const Energy& e, const Vec3& p, const std::vector<BetaPoint>& obstacles) {
  return psi(e, p, obstacles, obstacles);
}

HeuristicSum heuristic(const Energy& e, const RobotState& s, const std::vector<BetaPoint>& obstacles) {
  Agent a;
  a.state = s;
  a.obstacles = obstacles;
  HeuristicInput in{a, {}, ReferenceSample{}, Limits{}};
  HeuristicSum sum;
  e.add_heuristic(in, sum);
  return sum;
}

TEST(ObstacleRepulsion, PsiMatchesHandValues) {
  // 20*(exp(1 - sin(pi d/(2*0.421))) - 1), python.
  auto e = make<Energy>("{type: obstacle_repulsion}");
  const Vec3 o(1.0, 1.0, 1.0);
  EXPECT_NEAR(psi(*e, o, {static_point(o)}), 34.3656365691809, 1e-10);  // 20(e - 1) at contact
  EXPECT_NEAR(psi(*e, o + Vec3(0.1, 0, 0), {static_point(o)}), 17.758791775008937, 1e-10);
  EXPECT_NEAR(psi(*e, o + Vec3(0, 0.18, 0.24), {static_point(o)}), 2.1076330869179705, 1e-10);  // d = 0.3
  EXPECT_NEAR(psi(*e, o + Vec3(0, 0, 0.42), {static_point(o)}), 0.00013921196704735905, 1e-12);
}

TEST(ObstacleRepulsion, ZeroAtAndBeyondRange) {
  auto e = make<Energy>("{type: obstacle_repulsion}");
  const Vec3 o = Vec3::Zero();
  for (double d : {0.421, 0.421 + 1e-12, 0.5, 0.8, 1.2, 1.263 /* 3 r_f: formula would be 20(e^2 - 1) */, 5.0}) {
    EXPECT_EQ(psi(*e, Vec3(d, 0, 0), {static_point(o)}), 0.0) << d;
    EXPECT_EQ(heuristic(*e, RobotState{Vec3(d, 0, 0), Vec3::Zero()}, {static_point(o)}).total, Vec3::Zero()) << d;
  }
  EXPECT_GT(psi(*e, Vec3(0.421 - 1e-6, 0, 0), {static_point(o)}), 0.0);
  // Continuous: tends to 0 at r_f.
  EXPECT_LT(psi(*e, Vec3(0.421 - 1e-6, 0, 0), {static_point(o)}), 1e-8);
}

TEST(ObstacleRepulsion, DenseStaticPointsWidenRangeByKn) {
  auto e = make<Energy>("{type: obstacle_repulsion}");
  const Vec3 p(0.0, 0.0, 1.0);
  const BetaPoint near = static_point(p + Vec3(0.5, 0, 0));   // d = 0.5 > r_f
  const BetaPoint other = static_point(p + Vec3(0, 3.0, 0));  // far, but perceived: it counts
  // One static point: 0.
  EXPECT_EQ(psi(*e, p, {near}), 0.0);
  // Two static points: range k_n r_f = 0.6736; python 20*(exp(1 - sin(pi*0.5/(2*0.6736))) - 1).
  EXPECT_NEAR(psi(*e, p, {near, other}), 1.6837039570733747, 1e-10);
  // d = 0.3 with the wider range (python): 8.555050507777917 instead of 2.1076330869179705.
  const BetaPoint at03 = static_point(p + Vec3(0.3, 0, 0));
  EXPECT_NEAR(psi(*e, p, {at03}), 2.1076330869179705, 1e-10);
  EXPECT_NEAR(psi(*e, p, {at03, other}), 8.555050507777917, 1e-10);
  // A static point plus a dynamic one is not "dense".
  const BetaPoint dyn = sphere(p + Vec3(0, -3.0, 0), 0.12, Vec3::Zero());
  EXPECT_EQ(psi(*e, p, {near, dyn}), 0.0);
  // The count is over what the member perceives (in.member.obstacles), not the list scored.
  EXPECT_NEAR(psi(*e, p, {near}, {near, other}), 1.6837039570733747, 1e-10);
  // The switch acts on the heuristic too: |u_gor| = 20 pi/(2*0.6736) cos(.) exp(1 - sin(.)) (python).
  const HeuristicSum one = heuristic(*e, RobotState{p, Vec3::Zero()}, {near});
  const HeuristicSum two = heuristic(*e, RobotState{p, Vec3::Zero()}, {near, other});
  EXPECT_EQ(one.total, Vec3::Zero());
  EXPECT_NEAR((two.total - Vec3(-19.915491341065646, 0, 0)).norm(), 0.0, 1e-9);
  // Custom k_n.
  auto e2 = make<Energy>("{type: obstacle_repulsion, k_n: 1.0}");
  EXPECT_EQ(psi(*e2, p, {near, other}), 0.0);
}

TEST(ObstacleRepulsion, HeuristicHandValueAndDirection) {
  auto e = make<Energy>("{type: obstacle_repulsion}");
  // beta at +0.3 y from the robot: u_gor = -(0.3 m gradient) pointing -y; python magnitude
  // 20*(pi/(2*0.421))*cos(pi*0.3/0.842)*exp(1 - sin(pi*0.3/0.842)) = 35.98725036336204.
  const RobotState s{Vec3(2.0, 0.0, 1.0), Vec3(0.1, 0.2, 0.0)};
  HeuristicSum sum = heuristic(*e, s, {static_point(Vec3(2.0, 0.3, 1.0))});
  EXPECT_NEAR((sum.total - Vec3(0, -35.98725036336204, 0)).norm(), 0.0, 1e-9);
  EXPECT_EQ(sum.total, sum.avoidance);  // u_gor is part of u_go
}

TEST(ObstacleRepulsion, HeuristicIsMinusGradient) {
  for (const char* yaml : {"{type: obstacle_repulsion}", "{type: obstacle_repulsion, k_or: 7, r_f: 0.6}"}) {
    auto e = make<Energy>(yaml);
    const RobotState s{Vec3(0.3, -0.1, 0.9), Vec3(0.2, 0.0, 0.0)};
    for (const auto& obs : std::vector<std::vector<BetaPoint>>{
             {static_point(Vec3(0.5, -0.1, 1.0))},  // single: range r_f
             {static_point(Vec3(0.5, -0.1, 1.0)), static_point(Vec3(0.1, 0.2, 0.6)),
              sphere(Vec3(0.2, -0.3, 0.8), 0.12, Vec3(0.1, 0.1, 0))},  // dense: range k_n r_f
         }) {
      const HeuristicSum sum = heuristic(*e, s, obs);
      const double h = 1e-6;
      Vec3 grad;
      for (int k = 0; k < 3; ++k) {
        Vec3 pp = s.p, pm = s.p;
        pp[k] += h;
        pm[k] -= h;
        grad[k] = (psi(*e, pp, obs) - psi(*e, pm, obs)) / (2 * h);
      }
      EXPECT_GT(grad.norm(), 1.0) << yaml;
      EXPECT_NEAR((sum.total + grad).norm(), 0.0, 1e-5 * grad.norm()) << yaml;
      EXPECT_NEAR((sum.avoidance + grad).norm(), 0.0, 1e-5 * grad.norm()) << yaml;
    }
  }
}

TEST(ObstacleRepulsion, HeuristicAddsToBothSums) {
  auto e = make<Energy>("{type: obstacle_repulsion}");
  Agent a;
  a.state.p = Vec3(0, 0, 0);
  std::vector<BetaPoint> obs = {static_point(Vec3(0.3, 0, 0))};
  a.obstacles = obs;
  HeuristicInput in{a, {}, ReferenceSample{}, Limits{}};
  HeuristicSum sum;
  sum.total = Vec3(1, 1, 1);
  sum.avoidance = Vec3(-2, 0, 0);
  e->add_heuristic(in, sum);
  EXPECT_NEAR((sum.total - Vec3(1 - 35.98725036336204, 1, 1)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((sum.avoidance - Vec3(-2 - 35.98725036336204, 0, 0)).norm(), 0.0, 1e-9);
}

TEST(ObstacleRepulsion, DynamicUsesCentreDistance) {
  // The paper's psi_or uses ||p_i - p_beta|| for dynamic obstacles too (radius not subtracted).
  auto e = make<Energy>("{type: obstacle_repulsion}");
  const BetaPoint d = sphere(Vec3(0.3, 0, 0), 0.12, Vec3(-0.2, 0, 0));
  EXPECT_NEAR(psi(*e, Vec3::Zero(), {d}), 2.1076330869179705, 1e-10);
}

TEST(ObstacleRepulsion, CoincidentPointIsFinite) {
  auto e = make<Energy>("{type: obstacle_repulsion}");
  const HeuristicSum s = heuristic(*e, RobotState{Vec3(1, 0, 0), Vec3::Zero()}, {static_point(Vec3(1, 0, 0))});
  EXPECT_TRUE(s.total.allFinite());
}

TEST(ObstacleRepulsion, UnaryBatchEqualsColumnByColumnAndAdds) {
  auto e = make<Energy>("{type: obstacle_repulsion}");
  std::vector<BetaPoint> obs = {static_point(Vec3(0.2, 0, 0)), static_point(Vec3(-0.1, 0.3, 0)),
                                sphere(Vec3(0, -0.2, 0.1), 0.12, Vec3(0.1, 0, 0))};
  Agent a;
  a.obstacles = obs;
  UnaryInput in{a, std::span<const BetaPoint>(obs), {}, 0.15, Vec3::Zero(), Vec3::Zero(), Limits{}};
  Eigen::Matrix3Xd p = 0.4 * Eigen::Matrix3Xd::Random(3, 9), v = Eigen::Matrix3Xd::Random(3, 9);
  Eigen::VectorXd base = Eigen::VectorXd::LinSpaced(9, -4.0, 4.0);
  Eigen::VectorXd out = base;
  e->add_unary(in, p, v, out);
  int nonzero = 0;
  for (int m = 0; m < 9; ++m) {
    Eigen::VectorXd one = Eigen::VectorXd::Zero(1);
    e->add_unary(in, p.col(m), v.col(m), one);
    EXPECT_NEAR(out(m), base(m) + one(0), 1e-12);
    EXPECT_NEAR(one(0), psi(*e, p.col(m), obs), 1e-12);
    nonzero += one(0) > 0.0;
  }
  EXPECT_GT(nonzero, 3);
}

// psi_or of one candidate at p with velocity v (the gate reads the relative velocity).
double psi_moving(const Energy& e, const Vec3& p, const Vec3& v, const std::vector<BetaPoint>& obstacles) {
  Agent a;
  a.state = RobotState{p, v};
  a.obstacles = obstacles;
  UnaryInput in{a, std::span<const BetaPoint>(obstacles), {}, 0.15, Vec3::Zero(), Vec3::Zero(), Limits{}};
  Eigen::Matrix3Xd pm = p, vm = v;
  Eigen::VectorXd out = Eigen::VectorXd::Zero(1);
  e.add_unary(in, pm, vm, out);
  return out(0);
}

TEST(ObstacleRepulsion, RiskConeGateActsOnlyInsideTheCone) {
  auto always = make<Energy>("{type: obstacle_repulsion}");
  auto gated = make<Energy>("{type: obstacle_repulsion, gate: risk_cone}");
  // Static beta at the origin, robot at d = 0.3 on +x: theta_III = asin(1.5 * 0.12 / 0.3) = asin(0.6) = 36.87 deg;
  // psi_or(0.3) = 2.1076330869179705 (PsiMatchesHandValues).
  const Vec3 p(0.3, 0.0, 0.0);
  const std::vector<BetaPoint> wall = {static_point(Vec3::Zero())};
  struct Case {
    Vec3 v;
    bool inside;
  };
  for (const Case& c : {Case{Vec3(-0.2, 0.0, 0.0), true},    // theta 0
                        Case{Vec3(-0.2, 0.1, 0.0), true},    // theta = atan(0.5) = 26.57 deg
                        Case{Vec3(-0.2, 0.2, 0.0), false},   // 45 deg
                        Case{Vec3(0.0, 0.2, 0.0), false},    // 90 deg
                        Case{Vec3(0.2, 0.0, 0.0), false},    // moving away
                        Case{Vec3::Zero(), false}}) {        // at rest relative to beta
    EXPECT_NEAR(psi_moving(*always, p, c.v, wall), 2.1076330869179705, 1e-10) << c.v.transpose();
    EXPECT_EQ(psi_moving(*gated, p, c.v, wall), c.inside ? psi_moving(*always, p, c.v, wall) : 0.0)
        << c.v.transpose();
    const RobotState s{p, c.v};
    EXPECT_EQ(heuristic(*gated, s, wall).total, c.inside ? heuristic(*always, s, wall).total : Vec3::Zero())
        << c.v.transpose();
    EXPECT_NEAR(heuristic(*always, s, wall).total.x(), 35.98725036336204, 1e-9);  // ungated at any heading
  }
  // k_delta sets the cone: 1.1 * 0.12 / 0.3 = 0.44, theta_III = 26.10 deg < 26.57 deg.
  auto narrow = make<Energy>("{type: obstacle_repulsion, gate: risk_cone, k_delta: 0.1}");
  EXPECT_EQ(psi_moving(*narrow, p, Vec3(-0.2, 0.1, 0.0), wall), 0.0);
  EXPECT_NEAR(psi_moving(*narrow, p, Vec3(-0.2, 0.05, 0.0), wall), 2.1076330869179705, 1e-10);  // 14 deg
  // A dynamic beta: the relative velocity decides. r_sum 0.24, theta_III = asin(min(1, 1.2)) = 90 deg.
  const std::vector<BetaPoint> robot = {sphere(Vec3::Zero(), 0.12, Vec3(0.2, 0.0, 0.0))};
  EXPECT_NEAR(psi_moving(*gated, p, Vec3::Zero(), robot), 2.1076330869179705, 1e-10);  // it comes at us
  EXPECT_EQ(psi_moving(*gated, p, Vec3(0.3, 0.0, 0.0), robot), 0.0);                  // we outrun it
}

TEST(ObstacleRepulsion, DeclaredBounds) {
  EXPECT_THROW(make<Energy>("{type: obstacle_repulsion, k_or: 0}"), ConfigError);
  EXPECT_THROW(make<Energy>("{type: obstacle_repulsion, r_f: 0}"), ConfigError);
  EXPECT_THROW(make<Energy>("{type: obstacle_repulsion, k_n: -1}"), ConfigError);
  EXPECT_THROW(make<Energy>("{type: obstacle_repulsion, gate: heading}"), ConfigError);
  EXPECT_THROW(make<Energy>("{type: obstacle_repulsion, k_delta: 0}"), ConfigError);
}

}  // namespace
}  // namespace gibbsflock
