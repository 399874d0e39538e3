// inter_robot: psi_ar against hand values, its heuristic term against finite
// differences, damping, batching, and the declared bounds.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "support/plugin_test.hpp"
#include "../../plugins/energies/inter_robot_kernel.hpp"

namespace gibbsflock {
namespace {

using testing::make;

// psi_ar between two single points at distance d along x.
double psi_at(const Energy& e, double d) {
  Eigen::Matrix3Xd pa(3, 1), pb(3, 1), v = Eigen::Matrix3Xd::Zero(3, 1);
  pa.col(0) << 0.0, 0.0, 0.0;
  pb.col(0) << d, 0.0, 0.0;
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(1, 1);
  e.add_pairwise(pa, v, pb, v, out);
  return out(0, 0);
}

// Sum over neighbours of psi_ar at robot position p (the potential whose
// negative gradient is the heuristic's non-damping part).
double total_psi(const Energy& e, const Vec3& p, const std::vector<RobotState>& nbs) {
  double s = 0.0;
  for (const RobotState& n : nbs) {
    Eigen::Matrix3Xd pa = p, pb = n.p, v = Eigen::Matrix3Xd::Zero(3, 1);
    Eigen::MatrixXd out = Eigen::MatrixXd::Zero(1, 1);
    e.add_pairwise(pa, v, pb, v, out);
    s += out(0, 0);
  }
  return s;
}

Vec3 heuristic(const Energy& e, const RobotState& self, const std::vector<RobotState>& nbs,
               HeuristicSum* out_sum = nullptr) {
  Agent a;
  a.state = self;
  HeuristicInput in{a, std::span<const RobotState>(nbs), ReferenceSample{}, Limits{}};
  HeuristicSum sum;
  e.add_heuristic(in, sum);
  if (out_sum) *out_sum = sum;
  return sum.total;
}

TEST(InterRobot, IsPairwiseAndHasNoUnary) {
  auto e = make<Energy>("{type: inter_robot}");
  EXPECT_TRUE(e->is_pairwise());
  Agent a;
  UnaryInput in{a, {}, {}, 0.15, Vec3::Zero(), Vec3::Zero(), Limits{}};
  Eigen::Matrix3Xd p = Eigen::Matrix3Xd::Random(3, 4), v = Eigen::Matrix3Xd::Random(3, 4);
  Eigen::VectorXd out = Eigen::VectorXd::Constant(4, 1.5);
  e->add_unary(in, p, v, out);
  EXPECT_EQ(out, Eigen::VectorXd::Constant(4, 1.5));
}

TEST(InterRobot, PsiMatchesHandValuesWithPaperGains) {
  // k_a=12, k_t=2, r_f=0.421. Hand values (python): 12*(1+cos(pi*d/0.421)).
  auto e = make<Energy>("{type: inter_robot}");
  EXPECT_NEAR(psi_at(*e, 0.0), 24.0, 1e-12);                 // maximum 2 k_a
  EXPECT_NEAR(psi_at(*e, 0.2), 12.939277368820541, 1e-12);
  EXPECT_NEAR(psi_at(*e, 0.421), 0.0, 1e-12);                // minimum at r_f
  EXPECT_NEAR(psi_at(*e, 0.6), 9.205186502468504, 1e-12);
  EXPECT_NEAR(psi_at(*e, 0.842), 24.0, 1e-12);               // k_t r_f: 12*(1+cos 2pi)
  // Beyond k_t r_f = 2 r_f the tail slope is -k_a pi/r_f sin(2 pi) = 0: flat at 2 k_a.
  EXPECT_NEAR(psi_at(*e, 1.0), 24.0, 1e-9);
  EXPECT_NEAR(psi_at(*e, 3.0), 24.0, 1e-9);
}

TEST(InterRobot, LinearTailForSmallerKt) {
  // k_t=1.5: d_t = 0.6315; tail = -12 pi/0.421 sin(1.5 pi)(d - 0.6315) + 12(1 + cos 1.5 pi)
  // (python): d=1.0 -> 44.99791618568662; d=0.5 is still the cosine branch -> 2.025475075947285.
  auto e = make<Energy>("{type: inter_robot, k_t: 1.5}");
  EXPECT_NEAR(psi_at(*e, 1.0), 44.99791618568662, 1e-10);
  EXPECT_NEAR(psi_at(*e, 0.5), 2.025475075947285, 1e-12);
  // Continuous at d_t.
  EXPECT_NEAR(psi_at(*e, 0.6315 - 1e-9), psi_at(*e, 0.6315 + 1e-9), 1e-6);
}

TEST(InterRobot, GainScalesLinearly) {
  auto e1 = make<Energy>("{type: inter_robot, k_a: 1}");
  auto e3 = make<Energy>("{type: inter_robot, k_a: 3, r_f: 0.5}");
  auto e3b = make<Energy>("{type: inter_robot, k_a: 1, r_f: 0.5}");
  EXPECT_NEAR(psi_at(*e1, 0.2), 12.939277368820541 / 12.0, 1e-12);
  EXPECT_NEAR(psi_at(*e3, 0.3), 3.0 * psi_at(*e3b, 0.3), 1e-12);
  EXPECT_NEAR(psi_at(*e3b, 0.5), 0.0, 1e-12);  // minimum moves with r_f
}

TEST(InterRobot, HeuristicHandValues) {
  auto e = make<Energy>("{type: inter_robot}");
  RobotState self;  // at origin, at rest
  // Neighbour at +0.2 x: u = pi k_a/r_f sin(pi 0.2/r_f) n_ij, n_ij = -x (python: 89.27185085356552).
  Vec3 u = heuristic(*e, self, {RobotState{Vec3(0.2, 0, 0), Vec3::Zero()}});
  EXPECT_NEAR(u.x(), -89.27185085356552, 1e-9);  // pushed away (repulsion)
  EXPECT_NEAR(u.y(), 0.0, 1e-12);
  EXPECT_NEAR(u.z(), 0.0, 1e-12);
  // Neighbour at +0.6 y: sin(pi 0.6/0.421) < 0, attraction (python: -87.0840904629935 along n_ij=-y).
  u = heuristic(*e, self, {RobotState{Vec3(0, 0.6, 0), Vec3::Zero()}});
  EXPECT_NEAR(u.y(), 87.0840904629935, 1e-9);
  // k_t=1.5, neighbour at 1.0 along z: constant tail pi k_a/r_f sin(1.5 pi) n_ij (python: -89.54658395030289).
  auto e15 = make<Energy>("{type: inter_robot, k_t: 1.5}");
  u = heuristic(*e15, self, {RobotState{Vec3(0, 0, 1.0), Vec3::Zero()}});
  EXPECT_NEAR(u.z(), 89.54658395030289, 1e-9);
  // At r_f exactly: no force.
  u = heuristic(*e, self, {RobotState{Vec3(0.421, 0, 0), Vec3::Zero()}});
  EXPECT_NEAR(u.norm(), 0.0, 1e-9);
}

TEST(InterRobot, HeuristicIsMinusGradientPlusDamping) {
  // Neighbours in every branch (repulsion, attraction, linear tail with k_t=1.5).
  auto e = make<Energy>("{type: inter_robot, k_t: 1.5, k_av: 40}");
  RobotState self{Vec3(0.1, -0.2, 0.3), Vec3(0.2, 0.1, -0.05)};
  std::vector<RobotState> nbs = {
      {Vec3(0.25, -0.1, 0.35), Vec3(0.0, 0.1, 0.0)},   // d ~ 0.19
      {Vec3(-0.35, -0.1, 0.1), Vec3(-0.1, 0.0, 0.2)},  // d ~ 0.50
      {Vec3(0.9, 0.3, 0.6), Vec3(0.3, -0.2, 0.0)},     // d ~ 0.99 (tail)
  };
  HeuristicSum sum;
  sum.total = Vec3(1.0, 2.0, 3.0);  // adds to existing content
  sum.avoidance = Vec3(-1.0, 0.5, 0.0);
  Agent a;
  a.state = self;
  HeuristicInput in{a, std::span<const RobotState>(nbs), ReferenceSample{}, Limits{}};
  e->add_heuristic(in, sum);
  Vec3 damping = Vec3::Zero();
  for (const auto& n : nbs) damping -= 40.0 * (self.v - n.v);
  const double h = 1e-6;
  Vec3 grad;
  for (int k = 0; k < 3; ++k) {
    Vec3 pp = self.p, pm = self.p;
    pp[k] += h;
    pm[k] -= h;
    grad[k] = (total_psi(*e, pp, nbs) - total_psi(*e, pm, nbs)) / (2 * h);
  }
  const Vec3 u = sum.total - Vec3(1.0, 2.0, 3.0);
  EXPECT_GT(grad.norm(), 10.0);  // the test point is not a trivial stationary point
  EXPECT_NEAR((u - damping - (-grad)).norm(), 0.0, 1e-5 * grad.norm());
  // inter_robot is not part of the avoidance direction.
  EXPECT_EQ(sum.avoidance, Vec3(-1.0, 0.5, 0.0));
}

TEST(InterRobot, CoincidentNeighbourGivesOnlyDamping) {
  auto e = make<Energy>("{type: inter_robot, k_av: 40}");
  RobotState self{Vec3(1, 1, 1), Vec3(0.1, 0, 0)};
  const Vec3 u = heuristic(*e, self, {RobotState{Vec3(1, 1, 1), Vec3(0, 0.2, 0)}});
  ASSERT_TRUE(u.allFinite());
  EXPECT_NEAR((u - Vec3(-4.0, 8.0, 0.0)).norm(), 0.0, 1e-12);  // -40 * (0.1, -0.2, 0)
}

TEST(InterRobot, NoNeighboursNoForce) {
  auto e = make<Energy>("{type: inter_robot}");
  EXPECT_EQ(heuristic(*e, RobotState{Vec3(1, 2, 3), Vec3(0.3, 0, 0)}, {}), Vec3::Zero());
}

TEST(InterRobot, PairwiseBatchEqualsColumnByColumnAndAdds) {
  auto e = make<Energy>("{type: inter_robot, k_t: 1.5}");
  Eigen::Matrix3Xd pa = 0.5 * Eigen::Matrix3Xd::Random(3, 5), va = Eigen::Matrix3Xd::Random(3, 5);
  Eigen::Matrix3Xd pb = 0.5 * Eigen::Matrix3Xd::Random(3, 7), vb = Eigen::Matrix3Xd::Random(3, 7);
  pb.col(6) = pa.col(1);  // a coincident pair gives psi(0) = 2 k_a
  Eigen::MatrixXd base = Eigen::MatrixXd::Random(5, 7);
  Eigen::MatrixXd out = base;
  e->add_pairwise(pa, va, pb, vb, out);
  for (int m = 0; m < 5; ++m) {
    for (int n = 0; n < 7; ++n) {
      Eigen::MatrixXd one = Eigen::MatrixXd::Zero(1, 1);
      e->add_pairwise(pa.col(m), va.col(m), pb.col(n), vb.col(n), one);
      EXPECT_NEAR(out(m, n), base(m, n) + one(0, 0), 1e-12) << m << "," << n;
      EXPECT_NEAR(one(0, 0), psi_at(*e, (pa.col(m) - pb.col(n)).norm()), 1e-12);
    }
  }
  EXPECT_NEAR(out(1, 6) - base(1, 6), 24.0, 1e-12);
  // Works on a block of a larger buffer (non-contiguous Ref).
  Eigen::MatrixXd big = Eigen::MatrixXd::Zero(8, 9);
  e->add_pairwise(pa, va, pb, vb, big.block(2, 1, 5, 7));
  EXPECT_NEAR((big.block(2, 1, 5, 7) - (out - base)).norm(), 0.0, 1e-12);
  EXPECT_EQ(big.col(0).norm() + big.row(0).norm() + big.col(8).norm(), 0.0);
}

TEST(InterRobot, PairwiseIsSymmetric) {
  auto e = make<Energy>("{type: inter_robot}");
  Eigen::Matrix3Xd pa = Eigen::Matrix3Xd::Random(3, 4), pb = Eigen::Matrix3Xd::Random(3, 3);
  Eigen::Matrix3Xd va = Eigen::Matrix3Xd::Zero(3, 4), vb = Eigen::Matrix3Xd::Zero(3, 3);
  Eigen::MatrixXd ab = Eigen::MatrixXd::Zero(4, 3), ba = Eigen::MatrixXd::Zero(3, 4);
  e->add_pairwise(pa, va, pb, vb, ab);
  e->add_pairwise(pb, vb, pa, va, ba);
  EXPECT_NEAR((ab - ba.transpose()).norm(), 0.0, 1e-12);
}

TEST(InterRobot, DeclaredBounds) {
  EXPECT_THROW(make<Energy>("{type: inter_robot, k_t: 0}"), ConfigError);
  EXPECT_THROW(make<Energy>("{type: inter_robot, k_t: 2.1}"), ConfigError);
  EXPECT_NO_THROW(make<Energy>("{type: inter_robot, k_t: 2}"));
  EXPECT_THROW(make<Energy>("{type: inter_robot, k_a: 0}"), ConfigError);
  EXPECT_THROW(make<Energy>("{type: inter_robot, r_f: -0.1}"), ConfigError);
  EXPECT_THROW(make<Energy>("{type: inter_robot, k_av: 0}"), ConfigError);
}

TEST(InterRobot, CosPiPolynomialAgreesWithLibmEverywhere) {
  // The batch evaluates cos by a polynomial: against k_a (1 + cos(pi d / r_f))
  // from libm at 200 001 distances over [0, k_t r_f] and the tail beyond. The
  // values are at most 2 k_a = 24 (ulp 3.6e-15); rounding leaves a few ulp.
  auto e = make<Energy>("{type: inter_robot}");
  const double r_f = 0.421, k_a = 12.0, d_t = 2.0 * r_f;
  const int n = 200001;
  Eigen::Matrix3Xd pa = Eigen::Matrix3Xd::Zero(3, n), pb = Eigen::Matrix3Xd::Zero(3, 1), v = Eigen::Matrix3Xd::Zero(3, n);
  for (int m = 0; m < n; ++m) pa(0, m) = 1.2 * d_t * m / (n - 1);
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(n, 1);
  e->add_pairwise(pa, v, pb, v.leftCols(1), out);
  double worst = 0.0;
  for (int m = 0; m < n; ++m) {
    const double d = pa(0, m);
    const double want = d <= d_t ? k_a * (1.0 + std::cos(std::numbers::pi * d / r_f)) : 24.0;
    worst = std::max(worst, std::abs(out(m, 0) - want));
  }
  EXPECT_LT(worst, 4e-14);  // measured 1.8e-14: 5 ulp of 24
  // Exact where the cosine is: the maximum, the minimum and the end of the range.
  EXPECT_NEAR(psi_at(*e, 0.0), 24.0, 1e-14);
  EXPECT_NEAR(psi_at(*e, r_f), 0.0, 1e-14);
  EXPECT_NEAR(psi_at(*e, d_t), 24.0, 1e-14);
}

TEST(InterRobot, LibmCosineIsTheFormulaBitForBitAndTheModesAgree) {
  auto poly = make<Energy>("{type: inter_robot}");
  auto libm = make<Energy>("{type: inter_robot, cosine: libm}");
  Eigen::Matrix3Xd pa = 0.5 * Eigen::Matrix3Xd::Random(3, 70), pb = 0.5 * Eigen::Matrix3Xd::Random(3, 9);
  Eigen::Matrix3Xd v = Eigen::Matrix3Xd::Zero(3, 70);
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(70, 9), b = Eigen::MatrixXd::Zero(70, 9);
  poly->add_pairwise(pa, v, pb, v.leftCols(9), a);
  libm->add_pairwise(pa, v, pb, v.leftCols(9), b);
  int differ = 0;
  for (int m = 0; m < 70; ++m)
    for (int n = 0; n < 9; ++n) {
      const double d = (pa.col(m) - pb.col(n)).norm();
      const double want = 12.0 * (1.0 + std::cos(std::numbers::pi * d / 0.421));
      if (d <= 0.842) {
        EXPECT_EQ(b(m, n), want) << m << "," << n;
      }
      EXPECT_NEAR(a(m, n), b(m, n), 4e-14);
      differ += a(m, n) != b(m, n);
    }
  EXPECT_GT(differ, 0);  // the two are different evaluations, not one
  EXPECT_THROW(make<Energy>("{type: inter_robot, cosine: fast}"), ConfigError);
}

TEST(InterRobot, KernelBuildsAgreeBitForBit) {
  // The AVX2 and the baseline build of the kernel must compute the same bits
  // (no fused multiply-add, same operation order), or results would depend on
  // the machine. Also against a plain scalar evaluation of the same formula.
  namespace k = inter_robot_kernel;
  const k::Shape shape{12.0, 1.0 / 0.421, 0.842, 0.0, 24.0};
  const int n = 1000;
  std::vector<double> xa(n), ya(n), za(n), base(n), wide(n);
  uint64_t state = 12345;
  auto uniform = [&] {  // SplitMix-like, deterministic
    state += 0x9E3779B97F4A7C15ULL;
    uint64_t z = (state ^ (state >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  };
  for (int m = 0; m < n; ++m) xa[m] = 1.2 * uniform() - 0.6, ya[m] = 1.2 * uniform() - 0.6, za[m] = 0.6 * uniform();
  k::psi_column_baseline(shape, xa.data(), ya.data(), za.data(), 0.01, -0.02, 0.03, n, base.data());
  if (__builtin_cpu_supports("avx2")) {
    k::psi_column_avx2(shape, xa.data(), ya.data(), za.data(), 0.01, -0.02, 0.03, n, wide.data());
    for (int m = 0; m < n; ++m) EXPECT_EQ(base[m], wide[m]) << m;
  }
  for (int m = 0; m < n; ++m) {
    const double dx = xa[m] - 0.01, dy = ya[m] + 0.02, dz = za[m] - 0.03;
    const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double want = d <= 0.842 ? 12.0 * (1.0 + k::cos_pi(std::min(d / 0.421, 2.0))) : 24.0;
    EXPECT_NEAR(base[m], want, 1e-13) << m;
  }
}

TEST(InterRobot, BatchCrossesChunksInOrder) {
  // 150 x 3 candidates: more than one 64-row chunk, with a short last one;
  // every entry must equal the single-pair value at its own place.
  auto e = make<Energy>("{type: inter_robot}");
  Eigen::Matrix3Xd pa = 0.6 * Eigen::Matrix3Xd::Random(3, 150), pb = 0.6 * Eigen::Matrix3Xd::Random(3, 3);
  Eigen::Matrix3Xd v = Eigen::Matrix3Xd::Zero(3, 150);
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(150, 3);
  e->add_pairwise(pa, v, pb, v.leftCols(3), out);
  for (int m = 0; m < 150; ++m)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(out(m, k), psi_at(*e, (pa.col(m) - pb.col(k)).norm())) << m << "," << k;
}

}  // namespace
}  // namespace gibbsflock
