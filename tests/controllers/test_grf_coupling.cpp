// grf_predictive `coupling`: which pairs of clique members the mean field
// couples. A clique of three whose members 1 and 2 are beyond r_s of each
// other, four candidates each (+-x, +-y at u_max): the controller's choice is
// checked against a mean field written out here (Algorithm 1: q uniform, then
// sequential updates log q_h = -(phi_h + sum_j Psi_hj q_j) + const until no q
// moves by 1e-6), with and without the pair (1, 2).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "gibbsflock/plant.hpp"
#include "gibbsflock/testing/builders.hpp"
#include "support/plugin_test.hpp"

namespace gibbsflock {
namespace {

using testing::make;
constexpr double kH = 0.15;
constexpr int kM = 4;  // candidates per member
using Q = std::array<double, kM>;
using Psi = std::array<std::array<double, kM>, kM>;  // Psi[m][n]: a at m, b at n

const char* kSampler = "{type: uniform, k_theta: 4, k_phi: 1, n_u: 1}";  // +x, +y, -x, -y
// A strong pair term (k_a 100) and a weak goal term, so that the pairs decide.
const char* kEnergies = "energies: [{type: inter_robot, k_a: 100}, {type: goal_position, k_rp: 1}]";

struct Expected {
  int best = 0;
  double margin = 0;  // q_0 of the best candidate minus the runner-up's
};

// The mean field of the three members, coupling (1, 2) or not.
Expected mean_field(const std::array<Q, 3>& phi, const std::array<Psi, 3>& psi01_02_12, bool couple_12) {
  std::array<Q, 3> q;
  for (Q& qh : q) qh.fill(1.0 / kM);
  for (int sweep = 0; sweep < 50; ++sweep) {
    double change = 0;
    for (int h = 0; h < 3; ++h) {
      Q field = phi[static_cast<size_t>(h)];
      for (int k = 0; k < 3; ++k) {  // pair k couples (a, b) = (0, 1), (0, 2), (1, 2)
        const int a = k == 2 ? 1 : 0, b = k == 0 ? 1 : 2;
        if ((k == 2 && !couple_12) || (h != a && h != b)) continue;
        const Psi& p = psi01_02_12[static_cast<size_t>(k)];
        for (int m = 0; m < kM; ++m)
          for (int n = 0; n < kM; ++n)
            field[static_cast<size_t>(m)] += h == a ? p[m][n] * q[static_cast<size_t>(b)][static_cast<size_t>(n)]
                                                    : p[n][m] * q[static_cast<size_t>(a)][static_cast<size_t>(n)];
      }
      double top = -field[0];
      for (double f : field) top = std::max(top, -f);
      Q next;
      double sum = 0;
      for (int m = 0; m < kM; ++m) sum += next[static_cast<size_t>(m)] = std::exp(-field[static_cast<size_t>(m)] - top);
      for (int m = 0; m < kM; ++m) {
        next[static_cast<size_t>(m)] /= sum;
        change = std::max(change, std::abs(next[static_cast<size_t>(m)] - q[static_cast<size_t>(h)][static_cast<size_t>(m)]));
      }
      q[static_cast<size_t>(h)] = next;
    }
    if (change < 1e-6) break;
  }
  Expected e;
  for (int m = 1; m < kM; ++m)
    if (q[0][static_cast<size_t>(m)] > q[0][static_cast<size_t>(e.best)]) e.best = m;
  e.margin = 1.0;
  for (int m = 0; m < kM; ++m)
    if (m != e.best) e.margin = std::min(e.margin, q[0][static_cast<size_t>(e.best)] - q[0][static_cast<size_t>(m)]);
  return e;
}

TEST(GrfCoupling, WholeCliqueCouplesAPairBeyondRs) {
  testing::Clique s;
  s.reference = testing::LineReference(Vec3(1.0, 0.3, 0.0), Vec3::Zero());
  s.first_id = 10;
  s.add(Vec3(0.0, 0.0, 0.0), Vec3(-0.09, 0.0, 0.0));
  s.add(Vec3(0.33, 0.15, 0.0), Vec3(0.079, 0.089, 0.0));    // 0.362 m from robot 0
  s.add(Vec3(-0.264, 0.142, 0.0), Vec3(0.027, -0.02, 0.0));  // 0.300 m from robot 0, 0.594 m > r_s from member 1
  const Observation obs = s.observation();
  ASSERT_GT((s.agents[1].state.p - s.agents[2].state.p).norm(), obs.limits.sensing_radius);

  // By hand: the candidates held for H (one plant step of length H), phi = k_rp (exp|p - p_r| - 1),
  // and the pair matrices of the inter_robot plugin at the predicted positions.
  const std::array<Vec3, kM> cand = {Vec3(0.4, 0, 0), Vec3(0, 0.4, 0), Vec3(-0.4, 0, 0), Vec3(0, -0.4, 0)};
  std::array<Eigen::Matrix3Xd, 3> p;
  std::array<Q, 3> phi;
  for (size_t h = 0; h < 3; ++h) {
    p[h].resize(3, kM);
    for (int m = 0; m < kM; ++m) {
      p[h].col(m) = Plant(0.4, 0.3).step(s.agents[h].state, cand[static_cast<size_t>(m)], kH).next.p;
      phi[h][static_cast<size_t>(m)] = std::exp((p[h].col(m) - Vec3(1.0, 0.3, 0.0)).norm()) - 1.0;
    }
  }
  auto inter = make<Energy>("{type: inter_robot, k_a: 100}");
  std::array<Psi, 3> psi;
  const std::array<std::array<size_t, 2>, 3> pairs = {{{0, 1}, {0, 2}, {1, 2}}};
  for (size_t k = 0; k < 3; ++k) {
    Eigen::MatrixXd m = Eigen::MatrixXd::Zero(kM, kM);
    const Eigen::Matrix3Xd zero = Eigen::Matrix3Xd::Zero(3, kM);
    inter->add_pairwise(p[pairs[k][0]], zero, p[pairs[k][1]], zero, m);
    for (int a = 0; a < kM; ++a)
      for (int b = 0; b < kM; ++b) psi[k][a][b] = m(a, b);
  }
  const Expected within_rs = mean_field(phi, psi, false), whole = mean_field(phi, psi, true);
  ASSERT_NE(within_rs.best, whole.best) << "the pair (1, 2) must change robot 0's choice for this check";
  ASSERT_GT(std::min(within_rs.margin, whole.margin), 1e-3);

  const std::string base = std::string("{type: grf_predictive, sampler: ") + kSampler + ", " + kEnergies;
  struct Case {
    const char* coupling;
    Expected expected;
    int pairs;
  };
  for (const Case& c : {Case{"neighbours_within_rs", within_rs, 2}, Case{"whole_clique", whole, 3}}) {
    auto ctrl = make<Controller>(base + ", coupling: " + c.coupling + "}");
    ControlReport rep;
    const Vec3 u = ctrl->compute(obs, rep);
    EXPECT_LT((u - cand[static_cast<size_t>(c.expected.best)]).norm(), 1e-12) << c.coupling << ": " << u.transpose();
    EXPECT_EQ(rep.candidates, 3 * kM) << c.coupling;
    EXPECT_EQ(rep.energy_evaluations, 3 * kM + c.pairs * kM * kM) << c.coupling;
  }
  // The default is neighbours_within_rs.
  ControlReport rep;
  EXPECT_LT((make<Controller>(base + "}")->compute(obs, rep) - cand[static_cast<size_t>(within_rs.best)]).norm(), 1e-12);
  EXPECT_THROW(make<Controller>(base + ", coupling: everyone}"), ConfigError);
}

}  // namespace
}  // namespace gibbsflock
