// goal_position: psi_rp against hand values, its heuristic against finite
// differences plus damping, the coincident case, batching.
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

HeuristicSum heuristic(const Energy& e, const RobotState& s, const ReferenceSample& ref) {
  Agent a;
  a.state = s;
  HeuristicInput in{a, {}, ref, Limits{}};
  HeuristicSum sum;
  e.add_heuristic(in, sum);
  return sum;
}

TEST(GoalPosition, PsiMatchesHandValues) {
  auto e = make<Energy>("{type: goal_position}");
  const ReferenceSample ref{Vec3(2.0, -1.0, 1.0), Vec3(0.1, 0.0, 0.0)};
  // |p - p_r| = 0.5: 5 (e^0.5 - 1) = 3.243606353500641 (python); velocity does not matter.
  EXPECT_NEAR(psi(*e, ref.p + Vec3(0.3, 0.4, 0.0), Vec3(0.3, 0, 0), ref), 3.243606353500641, 1e-12);
  EXPECT_NEAR(psi(*e, ref.p + Vec3(0.0, -0.3, 0.4), Vec3(-0.2, 0.1, 0), ref), 3.243606353500641, 1e-12);
  EXPECT_NEAR(psi(*e, ref.p, Vec3::Zero(), ref), 0.0, 1e-15);
  // k_rp = 2, distance 2: 2 (e^2 - 1).
  auto e2 = make<Energy>("{type: goal_position, k_rp: 2}");
  EXPECT_NEAR(psi(*e2, ref.p + Vec3(0, 0, 2.0), Vec3::Zero(), ref), 2.0 * (std::exp(2.0) - 1.0), 1e-12);
}

TEST(GoalPosition, HeuristicHandValues) {
  auto e = make<Energy>("{type: goal_position}");
  const ReferenceSample ref{Vec3(1.0, 1.0, 1.0), Vec3(0.2, 0.0, 0.0)};
  const RobotState s{ref.p + Vec3(0.3, 0.4, 0.0), Vec3(0.0, 0.1, 0.0)};
  // -5 e^0.5 (0.6, 0.8, 0) - 0.1 (-0.2, 0.1, 0); 5 e^0.5 = 8.243606353500642 (python).
  const Vec3 expect = -8.243606353500642 * Vec3(0.6, 0.8, 0.0) - 0.1 * Vec3(-0.2, 0.1, 0.0);
  const HeuristicSum sum = heuristic(*e, s, ref);
  EXPECT_NEAR((sum.total - expect).norm(), 0.0, 1e-12);
  EXPECT_EQ(sum.avoidance, Vec3::Zero());  // not an avoidance term
}

TEST(GoalPosition, HeuristicIsMinusGradientPlusDamping) {
  auto e = make<Energy>("{type: goal_position, k_rp: 3, k_rv_prime: 0.7}");
  const ReferenceSample ref{Vec3(5.0, 0.5, 1.2), Vec3(0.25, -0.05, 0.0)};
  for (const Vec3& offset : {Vec3(0.3, -0.2, 0.1), Vec3(-1.5, 0.4, 0.7), Vec3(0.01, 0.0, -0.02)}) {
    const RobotState s{ref.p + offset, Vec3(0.1, 0.2, -0.1)};
    const HeuristicSum sum = heuristic(*e, s, ref);
    const double h = 1e-6;
    Vec3 grad;
    for (int k = 0; k < 3; ++k) {
      Vec3 pp = s.p, pm = s.p;
      pp[k] += h;
      pm[k] -= h;
      grad[k] = (psi(*e, pp, s.v, ref) - psi(*e, pm, s.v, ref)) / (2 * h);
    }
    const Vec3 damping = -0.7 * (s.v - ref.v);
    EXPECT_GT(grad.norm(), 2.9);  // |grad| = k_rp e^d >= k_rp
    EXPECT_NEAR((sum.total - damping + grad).norm(), 0.0, 1e-6 * grad.norm()) << offset.transpose();
  }
}

TEST(GoalPosition, AtTheReferenceOnlyDamping) {
  auto e = make<Energy>("{type: goal_position}");
  const ReferenceSample ref{Vec3(1, 2, 3), Vec3(0.3, 0, 0)};
  const HeuristicSum sum = heuristic(*e, RobotState{ref.p, Vec3(0.1, 0.1, 0)}, ref);
  ASSERT_TRUE(sum.total.allFinite());
  EXPECT_NEAR((sum.total - Vec3(0.02, -0.01, 0)).norm(), 0.0, 1e-12);  // -0.1 (-0.2, 0.1, 0)
}

TEST(GoalPosition, HeuristicAddsToExistingSum) {
  auto e = make<Energy>("{type: goal_position}");
  const ReferenceSample ref{Vec3::Zero(), Vec3::Zero()};
  Agent a;
  a.state = RobotState{Vec3(0.5, 0, 0), Vec3::Zero()};
  HeuristicInput in{a, {}, ref, Limits{}};
  HeuristicSum sum;
  sum.total = Vec3(1, 2, 3);
  sum.avoidance = Vec3(4, 5, 6);
  e->add_heuristic(in, sum);
  EXPECT_NEAR((sum.total - Vec3(1 - 8.243606353500642, 2, 3)).norm(), 0.0, 1e-12);
  EXPECT_EQ(sum.avoidance, Vec3(4, 5, 6));
}

TEST(GoalPosition, UnaryBatchEqualsColumnByColumnAndAdds) {
  auto e = make<Energy>("{type: goal_position}");
  const ReferenceSample ref{Vec3(0.2, 0.1, -0.3), Vec3(0.1, 0, 0)};
  Agent a;
  UnaryInput in{a, {}, ref, 0.15, Vec3::Zero(), Vec3::Zero(), Limits{}};
  Eigen::Matrix3Xd p = Eigen::Matrix3Xd::Random(3, 10), v = Eigen::Matrix3Xd::Random(3, 10);
  Eigen::VectorXd base = Eigen::VectorXd::Random(10), out = base;
  e->add_unary(in, p, v, out);
  for (int m = 0; m < 10; ++m) {
    EXPECT_NEAR(out(m) - base(m), 5.0 * (std::exp((p.col(m) - ref.p).norm()) - 1.0), 1e-12);
    EXPECT_NEAR(out(m) - base(m), psi(*e, p.col(m), v.col(m), ref), 1e-12);
  }
  // A block of a larger buffer.
  Eigen::VectorXd big = Eigen::VectorXd::Zero(14);
  e->add_unary(in, p, v, big.segment(2, 10));
  EXPECT_NEAR((big.segment(2, 10) - (out - base)).norm(), 0.0, 1e-12);
  EXPECT_EQ(big(0) + big(1) + big(12) + big(13), 0.0);
}

TEST(GoalPosition, DeclaredBounds) {
  EXPECT_THROW(make<Energy>("{type: goal_position, k_rp: 0}"), ConfigError);
  EXPECT_THROW(make<Energy>("{type: goal_position, k_rv_prime: -0.1}"), ConfigError);
}

}  // namespace
}  // namespace gibbsflock
