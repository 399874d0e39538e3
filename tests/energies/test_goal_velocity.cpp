// goal_velocity: psi_rv against hand values, no heuristic term, batching.
#include <gtest/gtest.h>

#include <cmath>

#include "support/plugin_test.hpp"

namespace gibbsflock {
namespace {

using testing::make;

double psi(const Energy& e, const Vec3& p, const Vec3& v, const ReferenceSample& ref) {
  Agent a;
  UnaryInput in{a, {}, ref, 0.15, Vec3::Zero(), Vec3::Zero(), Limits{}};
  Eigen::Matrix3Xd pm = p, vm = v;
  Eigen::VectorXd out = Eigen::VectorXd::Zero(1);
  e.add_unary(in, pm, vm, out);
  return out(0);
}

TEST(GoalVelocity, PsiMatchesHandValues) {
  auto e = make<Energy>("{type: goal_velocity}");
  const ReferenceSample ref{Vec3(3.0, 0.0, 1.0), Vec3(0.2, -0.1, 0.05)};
  // |v - v_r| = |(0.1, 0.2, -0.2)| = 0.3: 15 (e^0.3 - 1) = 5.247882113640047 (python).
  EXPECT_NEAR(psi(*e, Vec3::Zero(), ref.v + Vec3(0.1, 0.2, -0.2), ref), 5.247882113640047, 1e-12);
  // Position does not matter.
  EXPECT_NEAR(psi(*e, Vec3(10, -4, 2), ref.v + Vec3(0.1, 0.2, -0.2), ref), 5.247882113640047, 1e-12);
  EXPECT_NEAR(psi(*e, Vec3(1, 1, 1), ref.v, ref), 0.0, 1e-15);
  auto e2 = make<Energy>("{type: goal_velocity, k_rv: 2}");
  EXPECT_NEAR(psi(*e2, Vec3::Zero(), ref.v + Vec3(0, 0, 0.5), ref), 2.0 * (std::exp(0.5) - 1.0), 1e-12);
}

TEST(GoalVelocity, HasNoHeuristicTerm) {
  auto e = make<Energy>("{type: goal_velocity}");
  EXPECT_FALSE(e->is_pairwise());
  Agent a;
  a.state = RobotState{Vec3(4, 0, 1), Vec3(0.3, 0.0, 0.0)};  // far from the reference, wrong velocity
  HeuristicInput in{a, {}, ReferenceSample{Vec3::Zero(), Vec3(-0.3, 0, 0)}, Limits{}};
  HeuristicSum sum;
  sum.total = Vec3(1, 2, 3);
  sum.avoidance = Vec3(-1, -2, -3);
  e->add_heuristic(in, sum);
  EXPECT_EQ(sum.total, Vec3(1, 2, 3));
  EXPECT_EQ(sum.avoidance, Vec3(-1, -2, -3));
}

TEST(GoalVelocity, UnaryBatchEqualsColumnByColumnAndAdds) {
  auto e = make<Energy>("{type: goal_velocity, k_rv: 15}");
  const ReferenceSample ref{Vec3::Zero(), Vec3(0.1, 0.2, 0.0)};
  Agent a;
  UnaryInput in{a, {}, ref, 0.15, Vec3::Zero(), Vec3::Zero(), Limits{}};
  Eigen::Matrix3Xd p = Eigen::Matrix3Xd::Random(3, 8), v = 0.3 * Eigen::Matrix3Xd::Random(3, 8);
  Eigen::VectorXd base = Eigen::VectorXd::Random(8), out = base;
  e->add_unary(in, p, v, out);
  for (int m = 0; m < 8; ++m) {
    EXPECT_NEAR(out(m) - base(m), 15.0 * (std::exp((v.col(m) - ref.v).norm()) - 1.0), 1e-12);
    EXPECT_NEAR(out(m) - base(m), psi(*e, p.col(m), v.col(m), ref), 1e-12);
  }
}

TEST(GoalVelocity, DeclaredBounds) {
  EXPECT_THROW(make<Energy>("{type: goal_velocity, k_rv: 0}"), ConfigError);
}

}  // namespace
}  // namespace gibbsflock
