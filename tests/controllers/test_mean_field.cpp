// The mean-field core (gibbsflock/mean_field.hpp): softmax without pairs,
// the fixed point of the coupled update, sequential (not parallel) updates,
// Theorem 1 (the free energy never decreases from one member update to the
// next, and stays below log Z), +inf / 1e300 / NaN energies, argmax ties,
// the stop rule, and workspace reuse without allocation.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include "gibbsflock/mean_field.hpp"

#include "gibbsflock/testing/alloc_counter.hpp"

namespace gibbsflock {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Eigen::VectorXd softmax_neg(const Eigen::VectorXd& e) {
  const double m = e.minCoeff();
  Eigen::VectorXd q = (-(e.array() - m)).exp().matrix();
  return q / q.sum();
}

double log_sum_exp_neg(const Eigen::VectorXd& e) {
  const double m = e.minCoeff();
  return -m + std::log((-(e.array() - m)).exp().sum());
}

// A random clique: C members, 1..max_labels labels, random unary energies and
// a random subset of coupled pairs with random matrices (orientation random too).
struct RandomProblem {
  std::vector<int> labels;
  std::vector<Eigen::VectorXd> unary;
  struct P {
    int a, b;
    Eigen::MatrixXd psi;  // labels[a] x labels[b]
  };
  std::vector<P> pairs;
};

RandomProblem random_problem(std::mt19937_64& rng, int c, int max_labels, double scale, double density) {
  std::uniform_int_distribution<int> lab(1, max_labels);
  std::normal_distribution<double> g(0.0, scale);
  std::bernoulli_distribution coin(density), flip(0.5);
  RandomProblem r;
  for (int h = 0; h < c; ++h) {
    r.labels.push_back(lab(rng));
    Eigen::VectorXd u(r.labels.back());
    for (auto& x : u) x = g(rng);
    r.unary.push_back(u);
  }
  for (int a = 0; a < c; ++a)
    for (int b = a + 1; b < c; ++b) {
      if (!coin(rng)) continue;
      const bool swap = flip(rng);
      const int x = swap ? b : a, y = swap ? a : b;
      Eigen::MatrixXd m(r.labels[static_cast<size_t>(x)], r.labels[static_cast<size_t>(y)]);
      for (auto& e : m.reshaped()) e = g(rng);
      r.pairs.push_back({x, y, m});
    }
  return r;
}

void load(MeanField& mf, const RandomProblem& r) {
  mf.reset(r.labels);
  for (size_t h = 0; h < r.labels.size(); ++h) mf.unary(static_cast<int>(h)) = r.unary[h];
  for (const auto& p : r.pairs) mf.pairwise(mf.couple(p.a, p.b)) = p.psi;
}

// The mean-field field of member h computed independently (explicit loops, explicit orientation).
Eigen::VectorXd field_of(const RandomProblem& r, const MeanField& mf, int h) {
  Eigen::VectorXd f = r.unary[static_cast<size_t>(h)];
  for (const auto& p : r.pairs) {
    if (p.a == h) {
      const auto qb = mf.belief(p.b);
      for (int m = 0; m < f.size(); ++m)
        for (int n = 0; n < qb.size(); ++n) f[m] += p.psi(m, n) * qb[n];
    } else if (p.b == h) {
      const auto qa = mf.belief(p.a);
      for (int m = 0; m < f.size(); ++m)
        for (int n = 0; n < qa.size(); ++n) f[m] += p.psi(n, m) * qa[n];
    }
  }
  return f;
}

// log Z by enumerating every joint label (small problems only).
double brute_log_z(const RandomProblem& r) {
  const size_t c = r.labels.size();
  std::vector<int> x(c, 0);
  std::vector<double> energies;
  while (true) {
    double e = 0.0;
    for (size_t h = 0; h < c; ++h) e += r.unary[h][x[h]];
    for (const auto& p : r.pairs) e += p.psi(x[static_cast<size_t>(p.a)], x[static_cast<size_t>(p.b)]);
    energies.push_back(e);
    size_t k = 0;
    while (k < c && ++x[k] == r.labels[k]) x[k++] = 0;
    if (k == c) break;
  }
  Eigen::VectorXd v = Eigen::Map<Eigen::VectorXd>(energies.data(), static_cast<Eigen::Index>(energies.size()));
  return log_sum_exp_neg(v);
}

TEST(MeanField, NoPairwiseTermsGiveTheSoftmaxAfterOneSweep) {
  std::mt19937_64 rng(1);
  for (int trial = 0; trial < 50; ++trial) {
    RandomProblem r = random_problem(rng, 1 + trial % 5, 9, 4.0, 0.0);
    MeanField mf;
    load(mf, r);
    const MeanFieldResult one = mf.solve({1e-6, 1});
    EXPECT_EQ(one.sweeps, 1);
    const bool moved = one.last_change >= 1e-6;  // false only if every member has one label
    double log_z = 0.0;
    for (int h = 0; h < mf.members(); ++h) {
      EXPECT_LT((mf.belief(h) - softmax_neg(r.unary[static_cast<size_t>(h)])).cwiseAbs().maxCoeff(), 1e-14);
      log_z += log_sum_exp_neg(r.unary[static_cast<size_t>(h)]);
    }
    // Without pairs the softmax is exact: F = log Z.
    EXPECT_NEAR(mf.free_energy(), log_z, 1e-10 * (1.0 + std::abs(log_z)));
    // The default stop rule needs a second sweep to see that nothing changes.
    const Eigen::VectorXd q0 = mf.belief(0);
    const MeanFieldResult full = mf.solve();
    EXPECT_TRUE(full.converged);
    EXPECT_EQ(full.sweeps, moved ? 2 : 1);
    EXPECT_EQ(full.last_change, 0.0);
    EXPECT_EQ(Eigen::VectorXd(mf.belief(0)), q0);
  }
}

TEST(MeanField, UpdatesAreSequential) {
  // Two coupled members: after one sweep, member 1 must have seen member 0's new q (Gauss-Seidel),
  // not the uniform start (Jacobi).
  std::mt19937_64 rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    RandomProblem r;
    do r = random_problem(rng, 2, 6, 2.0, 1.0);
    while (r.labels[0] < 2 || r.labels[1] < 2);
    MeanField mf;
    load(mf, r);
    mf.solve({1e-6, 1});
    const Eigen::VectorXd q1 = mf.belief(1);
    EXPECT_LT((q1 - softmax_neg(field_of(r, mf, 1))).cwiseAbs().maxCoeff(), 1e-13);
  }
}

TEST(MeanField, ConvergesToTheMeanFieldFixedPoint) {
  std::mt19937_64 rng(3);
  int converged = 0;
  for (int trial = 0; trial < 100; ++trial) {
    RandomProblem r = random_problem(rng, 2 + trial % 4, 7, 1.0, 0.7);
    MeanField mf;
    load(mf, r);
    const MeanFieldResult res = mf.solve({1e-13, 2000});
    if (!res.converged) continue;
    ++converged;
    EXPECT_LE(res.sweeps, 2000);
    for (int h = 0; h < mf.members(); ++h) {
      const auto q = mf.belief(h);
      EXPECT_NEAR(q.sum(), 1.0, 1e-12);
      EXPECT_LT((Eigen::VectorXd(q) - softmax_neg(field_of(r, mf, h))).cwiseAbs().maxCoeff(), 1e-10) << trial;
    }
  }
  EXPECT_GT(converged, 90);  // weak couplings: coordinate ascent settles
}

TEST(MeanField, FreeEnergyNeverDecreasesAndStaysBelowLogZ) {
  // Theorem 1: each member update maximises F over q_h with the others fixed.
  int checked_log_z = 0;
  for (uint64_t seed = 1; seed <= 400; ++seed) {
    std::mt19937_64 rng(seed);
    const int c = 2 + static_cast<int>(seed % 5);
    const double scale = seed % 3 == 0 ? 10.0 : 1.5;  // some strongly coupled (frustrated) cliques
    RandomProblem r = random_problem(rng, c, 6, scale, 0.8);
    MeanField mf;
    load(mf, r);
    // A random positive start, so the first updates are not from the uniform point.
    std::uniform_real_distribution<double> u01(0.05, 1.0);
    for (int h = 0; h < c; ++h) {
      auto q = mf.belief(h);
      for (auto& x : q) x = u01(rng);
      q /= q.sum();
    }
    double f = mf.free_energy();
    for (int sweep = 0; sweep < 15; ++sweep)
      for (int h = 0; h < c; ++h) {
        mf.update(h);
        const double next = mf.free_energy();
        ASSERT_GE(next, f - 1e-9 * (1.0 + std::abs(f))) << "seed " << seed << " sweep " << sweep << " member " << h;
        f = next;
      }
    int64_t joint = 1;
    for (int m : r.labels) joint *= m;
    if (joint <= 20000) {
      const double log_z = brute_log_z(r);
      ASSERT_LE(f, log_z + 1e-9 * (1.0 + std::abs(log_z))) << "seed " << seed;
      ++checked_log_z;
    }
  }
  EXPECT_GT(checked_log_z, 300);
}

TEST(MeanField, SolveAlsoIncreasesTheFreeEnergy) {
  std::mt19937_64 rng(9);
  for (int trial = 0; trial < 100; ++trial) {
    RandomProblem r = random_problem(rng, 2 + trial % 6, 8, 3.0, 0.9);
    MeanField mf;
    load(mf, r);
    mf.set_uniform();
    const double f0 = mf.free_energy();
    double prev = f0;
    for (int s = 1; s <= 6; ++s) {
      mf.solve({0.0, s});  // s sweeps from uniform
      const double f = mf.free_energy();
      EXPECT_GE(f, prev - 1e-9 * (1.0 + std::abs(prev)));
      prev = f;
    }
  }
}

TEST(MeanField, HugeAndInfiniteEnergiesGiveAPointMassWithoutNaN) {
  for (double big : {1e300, kInf, std::numeric_limits<double>::max()}) {
    MeanField mf;
    const std::vector<int> labels{5, 4, 3};
    mf.reset(labels);
    mf.unary(0) << big, big, 2.5, big, big;
    mf.unary(1) << 1.0, 2.0, 3.0, 4.0;
    mf.unary(2) << big, big, -7.0;
    // Pairwise: infinite for labels that end with zero probability, finite elsewhere.
    auto p01 = mf.pairwise(mf.couple(0, 1));
    p01.setConstant(0.5);
    p01.row(0).setConstant(big);
    auto p21 = mf.pairwise(mf.couple(2, 1));  // oriented 2 x 1: rows are member 2's labels
    p21.setConstant(-0.25);
    p21.row(1).setConstant(big);
    // Infinite except member 0's row 2, so member 0's first update (q_2 still uniform) stays
    // finite on label 2; member 2's update meets the infinite rows only with q_0 = 0.
    auto p02 = mf.pairwise(mf.couple(0, 2));
    p02.setConstant(big);
    p02.row(2) << 1.0, 2.0, 3.0;
    const MeanFieldResult r = mf.solve();
    EXPECT_TRUE(r.converged);
    EXPECT_FALSE(r.infeasible);
    for (int h = 0; h < 3; ++h) EXPECT_FALSE(mf.belief(h).hasNaN()) << big;
    EXPECT_EQ(Eigen::VectorXd(mf.belief(0)), Eigen::VectorXd::Unit(5, 2)) << big;
    EXPECT_EQ(Eigen::VectorXd(mf.belief(2)), Eigen::VectorXd::Unit(3, 2)) << big;
    EXPECT_EQ(mf.argmax(0), 2);
    EXPECT_EQ(mf.argmax(1), 0);
    const double f = mf.free_energy();
    EXPECT_FALSE(std::isnan(f));
    EXPECT_TRUE(std::isfinite(f)) << big;
  }
}

TEST(MeanField, AllInfiniteMemberIsUniformAndFlagged) {
  MeanField mf;
  const std::vector<int> labels{3, 4};
  mf.reset(labels);
  mf.unary(0).setConstant(kInf);
  mf.unary(1) << 0.0, 1.0, 2.0, 3.0;
  auto p = mf.pairwise(mf.couple(0, 1));
  p.setConstant(1.0);
  p(1, 2) = kInf;
  const MeanFieldResult r = mf.solve();
  EXPECT_TRUE(r.infeasible);
  EXPECT_TRUE(mf.member_infeasible(0));
  EXPECT_FALSE(mf.member_infeasible(1));
  EXPECT_EQ(Eigen::VectorXd(mf.belief(0)), Eigen::VectorXd::Constant(3, 1.0 / 3.0));
  EXPECT_FALSE(mf.belief(1).hasNaN());
  // Member 1 sees an infinite expected energy on label 2 (member 0 puts 1/3 on label 1).
  EXPECT_EQ(mf.belief(1)[2], 0.0);
  EXPECT_NEAR(mf.belief(1).sum(), 1.0, 1e-15);
  EXPECT_EQ(mf.free_energy(), -kInf);  // q puts mass on infinite energies
  // A fresh problem clears the flag.
  mf.reset(labels);
  EXPECT_FALSE(mf.solve().infeasible);
}

TEST(MeanField, NaNEnergiesCountAsInfinite) {
  MeanField mf;
  const std::vector<int> labels{3, 2};
  mf.reset(labels);
  mf.unary(0) << std::nan(""), 1.0, 2.0;
  mf.unary(1) << 0.0, 0.0;
  auto p = mf.pairwise(mf.couple(1, 0));
  p.setZero();
  p(0, 2) = std::nan("");
  mf.solve();
  for (int h = 0; h < 2; ++h) EXPECT_FALSE(mf.belief(h).hasNaN());
  EXPECT_EQ(mf.belief(0)[0], 0.0);
  EXPECT_EQ(mf.belief(0)[2], 0.0);  // member 1 keeps mass on label 0, so label 2 meets the NaN
  EXPECT_EQ(mf.argmax(0), 1);
}

TEST(MeanField, ArgmaxTiesGoToTheLowestIndex) {
  Eigen::VectorXd v(5);
  v << 0.1, 0.3, 0.2, 0.3, 0.3;
  EXPECT_EQ(MeanField::argmax(v), 1);
  EXPECT_EQ(MeanField::argmax(Eigen::VectorXd::Constant(4, 0.25)), 0);
  v << 0.1, 0.2, 0.2, 0.2, 0.3;
  EXPECT_EQ(MeanField::argmax(v), 4);
  MeanField mf;
  const std::vector<int> labels{6};
  mf.reset(labels);
  mf.unary(0) << 3.0, 1.0, 2.0, 1.0, 1.0, 5.0;  // exact ties at 1, 3, 4
  mf.solve();
  EXPECT_EQ(mf.belief(0)[1], mf.belief(0)[3]);
  EXPECT_EQ(mf.argmax(0), 1);
  mf.unary(0).setConstant(7.0);
  mf.solve();
  EXPECT_EQ(mf.argmax(0), 0);
}

TEST(MeanField, SweepCapAndConvergenceFlag) {
  std::mt19937_64 rng(4);
  RandomProblem r = random_problem(rng, 5, 6, 5.0, 1.0);
  MeanField mf;
  load(mf, r);
  const MeanFieldResult capped = mf.solve({0.0, 3});  // tolerance 0: only an exact fixed point stops early
  EXPECT_EQ(capped.sweeps, 3);
  EXPECT_FALSE(capped.converged);
  EXPECT_GT(capped.last_change, 0.0);
  const MeanFieldResult loose = mf.solve({2.0, 50});  // every change is below 2
  EXPECT_EQ(loose.sweeps, 1);
  EXPECT_TRUE(loose.converged);
}

TEST(MeanField, ExternalPairMatricesSolveLikeCopiedOnes) {
  // couple_external reads the caller's matrix in place (shared clique work):
  // the same sweeps and beliefs as a copied matrix, and it stays read-only.
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const RandomProblem r = random_problem(rng, 5, 6, 1.5, 0.7);
    MeanField copied, external;
    load(copied, r);
    external.reset(r.labels);
    for (size_t h = 0; h < r.labels.size(); ++h) external.unary(static_cast<int>(h)) = r.unary[h];
    for (const auto& p : r.pairs) external.couple_external(p.a, p.b, p.psi.data());
    const MeanFieldResult a = copied.solve(), b = external.solve();
    EXPECT_EQ(a.sweeps, b.sweeps);
    for (int h = 0; h < copied.members(); ++h) {
      EXPECT_LT((copied.belief(h) - external.belief(h)).cwiseAbs().maxCoeff(), 1e-12) << trial << " " << h;
    }
    EXPECT_NEAR(copied.free_energy(), external.free_energy(), 1e-9);
    if (!r.pairs.empty()) {
      EXPECT_THROW(external.pairwise(0), std::logic_error);
      EXPECT_EQ(std::as_const(external).pairwise(0).data(), r.pairs[0].psi.data());
    }
  }
  MeanField mf;
  const std::vector<int> two{2, 2};
  mf.reset(two);
  EXPECT_THROW(mf.couple_external(0, 1, nullptr), std::invalid_argument);
}

TEST(MeanField, RejectsBadStructure) {
  MeanField mf;
  const std::vector<int> bad{2, 0};
  EXPECT_THROW(mf.reset(bad), std::invalid_argument);
  const std::vector<int> labels{2, 3, 4};
  mf.reset(labels);
  EXPECT_EQ(mf.pairwise(mf.couple(2, 0)).rows(), 4);
  EXPECT_EQ(mf.pairwise(0).cols(), 2);
  EXPECT_THROW(mf.couple(0, 2), std::invalid_argument);  // same unordered pair
  EXPECT_THROW(mf.couple(1, 1), std::invalid_argument);
  EXPECT_THROW(mf.couple(1, 3), std::invalid_argument);
  EXPECT_EQ(mf.pair_index(0, 2), 0);
  EXPECT_EQ(mf.pair_index(2, 0), 0);
  EXPECT_EQ(mf.pair_index(0, 1), -1);
  EXPECT_EQ(mf.pair_first(0), 2);
  EXPECT_EQ(mf.pair_second(0), 0);
}

TEST(MeanField, EmptyProblem) {
  MeanField mf;
  mf.reset(std::span<const int>());
  const MeanFieldResult r = mf.solve();
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.sweeps, 0);
  EXPECT_EQ(mf.free_energy(), 0.0);
}

TEST(MeanField, ReusedWorkspaceDoesNotAllocate) {
  if (!gibbsflock::testing::allocation_counting()) GTEST_SKIP() << "allocation counting is off under AddressSanitizer";
  ASSERT_GE(gibbsflock::testing::allocation_self_check(), 4);
  std::mt19937_64 rng(6);
  RandomProblem big = random_problem(rng, 6, 9, 1.0, 1.0);
  for (auto& m : big.labels) m = 9;  // the largest sizes first
  for (size_t h = 0; h < big.labels.size(); ++h) big.unary[h] = Eigen::VectorXd::Random(9);
  for (auto& p : big.pairs) p.psi = Eigen::MatrixXd::Random(9, 9);
  RandomProblem small = random_problem(rng, 4, 9, 1.0, 1.0);
  MeanField mf;
  load(mf, big);
  mf.solve();
  const double* unary_data = mf.unary(0).data();
  long allocations = 0;
  {
    const gibbsflock::testing::AllocationScope scope;
    for (int k = 0; k < 5; ++k) {
      mf.reset(big.labels);
      for (size_t h = 0; h < big.labels.size(); ++h) mf.unary(static_cast<int>(h)) = big.unary[h];
      for (const auto& p : big.pairs) mf.pairwise(mf.couple(p.a, p.b)) = p.psi;
      mf.solve();
      mf.reset(small.labels);
      for (size_t h = 0; h < small.labels.size(); ++h) mf.unary(static_cast<int>(h)) = small.unary[h];
      for (const auto& p : small.pairs) mf.pairwise(mf.couple(p.a, p.b)) = p.psi;
      mf.solve();
      (void)mf.free_energy();
      (void)mf.argmax(0);
    }
    allocations = scope.count();
  }
  EXPECT_EQ(allocations, 0);
  mf.reset(big.labels);
  EXPECT_EQ(mf.unary(0).data(), unary_data);
}

}  // namespace
}  // namespace gibbsflock
