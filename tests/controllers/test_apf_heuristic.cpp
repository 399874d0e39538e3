// apf_heuristic: u = saturate(sum of the energies' heuristic terms), with the
// reference sampled at obs.t, neighbours from clique[1..], no allocation after
// the first step.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "gibbsflock/testing/alloc_counter.hpp"
#include "gibbsflock/testing/builders.hpp"
#include "support/plugin_test.hpp"

namespace gibbsflock {
namespace {

using testing::agent;
using testing::LineReference;
using testing::make;
using testing::observation;

// u_g summed from separately built energies (what the controller must reproduce before saturation).
Vec3 expected_ug(const std::vector<Owned<Energy>>& energies, const Observation& o) {
  std::vector<RobotState> nbs;
  for (size_t k = 1; k < o.clique.size(); ++k) nbs.push_back(o.clique[k].state);
  HeuristicInput in{o.clique[0], nbs, o.reference->sample(o.t), o.limits};
  HeuristicSum sum;
  for (const auto& e : energies) e->add_heuristic(in, sum);
  return sum.total;
}

const char* kSmallGains =
    "{type: apf_heuristic, energies: [{type: inter_robot, k_a: 0.01, k_av: 0.1},"
    " {type: goal_position, k_rp: 0.02, k_rv_prime: 0.1}, {type: goal_velocity}]}";

TEST(ApfHeuristic, SumsHeuristicTermsBelowSaturation) {
  auto c = make<Controller>(kSmallGains);
  const LineReference ref(Vec3(0.0, 0.3, 1.0), Vec3(0.1, 0.0, 0.0));
  const std::vector<Agent> clique = {agent(0, Vec3(0, 0, 1), Vec3(0.1, 0, 0)), agent(1, Vec3(0.3, 0, 1), Vec3::Zero())};
  ControlReport report;
  // t = 2: p_r = (0.2, 0.3, 1). Hand values (python):
  //   inter: pi 0.01/0.421 sin(pi 0.3/0.421) (-x) - 0.1 (0.1, 0, 0)
  //   goal:  -0.02 e^|p_ir| p_ir/|p_ir|, p_ir = (-0.2, -0.3, 0); v_i = v_r: no damping.
  const Vec3 u = c->compute(observation(clique, ref, 2.0), report);
  EXPECT_NEAR((u - Vec3(-0.0526789184566709, 0.023865287827474307, 0)).norm(), 0.0, 1e-12);
  EXPECT_EQ(report.candidates, 1);
  // The reference is sampled at obs.t: at t = 0, p_r = (0, 0.3, 1) -> (-0.06858911034165377, 0.026997176151520065, 0).
  const Vec3 u0 = c->compute(observation(clique, ref, 0.0), report);
  EXPECT_NEAR((u0 - Vec3(-0.06858911034165377, 0.026997176151520065, 0)).norm(), 0.0, 1e-12);
}

TEST(ApfHeuristic, MatchesSeparateEnergiesWithObstaclesAndNeighbours) {
  auto c = make<Controller>(
      "{type: apf_heuristic, energies: [{type: inter_robot, k_a: 0.02, k_av: 0.05}, {type: obstacle_repulsion, k_or: "
      "0.01}, {type: obstacle_direction, k_ob: 0.05}, {type: goal_position, k_rp: 0.01}, {type: goal_velocity}]}");
  std::vector<Owned<Energy>> separate;
  separate.push_back(make<Energy>("{type: inter_robot, k_a: 0.02, k_av: 0.05}"));
  separate.push_back(make<Energy>("{type: obstacle_repulsion, k_or: 0.01}"));
  separate.push_back(make<Energy>("{type: obstacle_direction, k_ob: 0.05}"));
  separate.push_back(make<Energy>("{type: goal_position, k_rp: 0.01}"));
  BetaPoint wall;
  wall.p = Vec3(0.35, 0.05, 1.0);
  const std::vector<BetaPoint> obstacles = {wall};
  const LineReference ref(Vec3(3.0, 0.0, 1.0), Vec3(0.2, 0.0, 0.0));
  const std::vector<Agent> clique = {agent(0, Vec3(0, 0, 1), Vec3(0.2, 0, 0), obstacles),
                                     agent(3, Vec3(-0.3, 0.2, 1.0), Vec3(0.1, 0.1, 0)),
                                     agent(5, Vec3(0.1, -0.35, 1.1), Vec3(0.2, -0.1, 0))};
  const Observation o = observation(clique, ref, 1.0);
  const Vec3 ug = expected_ug(separate, o);
  ASSERT_LT(ug.norm(), o.limits.u_max);
  // Every term contributes: removing the obstacles changes the answer.
  const Agent bare = agent(0, Vec3(0, 0, 1), Vec3(0.2, 0, 0));
  const std::vector<Agent> clique_bare = {bare, clique[1], clique[2]};
  ASSERT_GT((expected_ug(separate, observation(clique_bare, ref, 1.0)) - ug).norm(), 0.01);
  ControlReport report;
  EXPECT_NEAR((c->compute(o, report) - ug).norm(), 0.0, 1e-12);
}

TEST(ApfHeuristic, SaturatesByScaling) {
  auto c = make<Controller>(
      "{type: apf_heuristic, energies: [{type: inter_robot}, {type: goal_position}, {type: goal_velocity}]}");
  std::vector<Owned<Energy>> separate;
  separate.push_back(make<Energy>("{type: inter_robot}"));
  separate.push_back(make<Energy>("{type: goal_position}"));
  const LineReference ref(Vec3(2.0, 1.0, 1.0), Vec3(0.1, 0.0, 0.0));
  const std::vector<Agent> clique = {agent(0, Vec3(0, 0, 1), Vec3(0.1, 0.05, 0)), agent(1, Vec3(0.2, 0.1, 1), Vec3::Zero())};
  Observation o = observation(clique, ref, 0.5);
  const Vec3 ug = expected_ug(separate, o);
  ASSERT_GT(ug.norm(), 10.0);  // the paper's gains saturate by far
  ControlReport report;
  Vec3 u = c->compute(o, report);
  EXPECT_NEAR(u.norm(), 0.4, 1e-12);
  EXPECT_NEAR((u - 0.4 * ug.normalized()).norm(), 0.0, 1e-12);  // direction kept (not clipped per axis)
  o.limits.u_max = 0.25;
  u = c->compute(o, report);
  EXPECT_NEAR((u - 0.25 * ug.normalized()).norm(), 0.0, 1e-12);
}

TEST(ApfHeuristic, AloneWithoutNeighbours) {
  auto c = make<Controller>("{type: apf_heuristic, energies: [{type: inter_robot}, {type: goal_position, k_rp: 0.01}]}");
  const LineReference ref(Vec3(0.0, 0.0, 2.0), Vec3::Zero());
  const std::vector<Agent> clique = {agent(0, Vec3(0, 0, 1), Vec3::Zero())};
  ControlReport report;
  // Only goal_position: 0.01 e^1 towards +z.
  const Vec3 u = c->compute(observation(clique, ref, 0.0), report);
  EXPECT_NEAR((u - Vec3(0, 0, 0.01 * std::exp(1.0))).norm(), 0.0, 1e-12);
}

TEST(ApfHeuristic, NoAllocationAfterTheFirstStep) {
  auto c = make<Controller>(kSmallGains);
  std::vector<Owned<Energy>> separate;
  separate.push_back(make<Energy>("{type: inter_robot, k_a: 0.01, k_av: 0.1}"));
  separate.push_back(make<Energy>("{type: goal_position, k_rp: 0.02, k_rv_prime: 0.1}"));
  const LineReference ref(Vec3(1.0, 0.0, 1.0), Vec3(0.1, 0.0, 0.0));
  std::vector<Agent> clique;
  for (int k = 0; k < 6; ++k) clique.push_back(agent(k, Vec3(0.2 * k, 0.1 * (k % 2), 1.0), Vec3(0.05 * k, 0, 0)));
  ControlReport report;
  c->compute(observation(clique, ref, 0.0), report);  // first step sizes the workspace
  // Varying clique sizes (up to the first one's) must reuse it, and still be right.
  for (size_t n : {size_t(3), size_t(1), size_t(6), size_t(2)}) {
    const std::span<const Agent> sub(clique.data(), n);
    const Observation o = observation(sub, ref, 0.3 * static_cast<double>(n));
    const Vec3 expect = expected_ug(separate, o);
    long allocations = 0;
    Vec3 u;
    {
      const testing::AllocationScope scope;
      u = c->compute(o, report);
      allocations = scope.count();
    }
    if (testing::allocation_counting()) {
      EXPECT_EQ(allocations, 0) << "clique size " << n;
    }
    EXPECT_NEAR((u - expect).norm(), 0.0, 1e-12) << "clique size " << n;
  }
}

TEST(ApfHeuristic, Configuration) {
  EXPECT_THROW(make<Controller>("{type: apf_heuristic}"), ConfigError);  // energies required
  EXPECT_THROW(make<Controller>("{type: apf_heuristic, energies: []}"), ConfigError);
  EXPECT_THROW(make<Controller>("{type: apf_heuristic, energies: [{type: inter_robot, k_a: -1}]}"), ConfigError);
}

TEST(ApfHeuristic, RequiresAReference) {
  auto c = make<Controller>(kSmallGains);
  const std::vector<Agent> clique = {agent(0, Vec3::Zero(), Vec3::Zero())};
  Observation o;
  o.clique = clique;
  ControlReport report;
  EXPECT_THROW(c->compute(o, report), std::logic_error);
}

}  // namespace
}  // namespace gibbsflock
