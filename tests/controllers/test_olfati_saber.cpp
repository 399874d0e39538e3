// olfati_saber: Algorithm 3 of Olfati-Saber (2006). Each term against values
// computed by hand (an independent Python transcription of the formulas in
// docs/baselines.md, "Olfati-Saber, Algorithm 3"; intermediate values are given in the
// comments), the guards, and a closed-loop run in open_space.
//
// Defaults: eps = 0.1, d = 0.421 (sigma 0.08823126221836786), r = 0.4631
// (sigma 0.10666196624780744), d' = 0.421, r' = 0.4631, a = 8, b = 10
// (c = 0.11180339887498948), h = h_beta = 0.4, c1_alpha = c2_alpha = 1,
// c1_beta = 1.5, c2_beta = 1, c1_gamma = 0.4, c2_gamma = 2 sqrt(0.4).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "gibbsflock/plant.hpp"
#include "gibbsflock/simulator.hpp"
#include "gibbsflock/testing/builders.hpp"
#include "support/plugin_test.hpp"

namespace gibbsflock {
namespace {

using gibbsflock::testing::make;

using gibbsflock::testing::agent;
using gibbsflock::testing::LineReference;
using gibbsflock::testing::observation;
using gibbsflock::testing::sphere;
using gibbsflock::testing::static_point;

bool finite(const Vec3& u) { return u.allFinite(); }

const LineReference kStill(Vec3::Zero(), Vec3::Zero());
// gamma off: only the alpha and beta terms act.
const char* kNoGamma = "{type: olfati_saber, c1_gamma: 0, c2_gamma: 0}";
// gamma and consensus off: only the gradient terms.
const char* kGradientOnly = "{type: olfati_saber, c1_gamma: 0, c2_gamma: 0, c2_alpha: 0, c2_beta: 0}";

Vec3 control(Controller& c, const Observation& o) {
  ControlReport r;
  return c.compute(o, r);
}

// --- alpha: sigma-norm, its gradient, phi_alpha -------------------------------------------

TEST(OlfatiSaber, AlphaGradientTermMatchesHandValues) {
  auto c = make<Controller>(kGradientOnly);
  struct Case {
    Vec3 dq, u;
  };
  // u = c1_alpha phi_alpha(|dq|_s) dq / sqrt(1 + eps |dq|^2).
  const Case cases[] = {
      // |0.3|_s = 0.04489920307814588, phi_alpha = -0.38404002513002716 (repulsive, rho = 1)
      {Vec3(0.3, 0, 0), Vec3(-0.11469702702810869, 0, 0)},
      // a 3-D offset: |dq|_s = 0.026215637018784932, phi_alpha = -0.552464374276609
      {Vec3(0.2, 0.1, -0.05), Vec3(-0.11020396813266224, -0.05510198406633112, 0.02755099203316556)},
      // just inside d: phi_alpha = -0.000733436241816278
      {Vec3(0.42, 0, 0), Vec3(-0.00030536170511580394, 0, 0)},
      // just beyond d: attractive, phi_alpha = +0.004140812917498049
      {Vec3(0.43, 0, 0), Vec3(0.0017643131879462224, 0, 0)},
  };
  for (const Case& k : cases) {
    const std::vector<Agent> clique = {agent(0, Vec3(1, 1, 1), Vec3::Zero()), agent(1, Vec3(1, 1, 1) + k.dq, Vec3::Zero())};
    EXPECT_NEAR((control(*c, observation(clique, kStill)) - k.u).norm(), 0.0, 1e-12) << k.dq.transpose();
  }
}

TEST(OlfatiSaber, PhiAlphaVanishesAtDAndBeyondR) {
  auto c = make<Controller>(kGradientOnly);
  for (double d : {0.421, 0.4631, 0.47}) {
    const std::vector<Agent> clique = {agent(0, Vec3::Zero(), Vec3::Zero()), agent(1, Vec3(0, d, 0), Vec3::Zero())};
    EXPECT_LT(control(*c, observation(clique, kStill)).norm(), 1e-14) << "distance " << d;
  }
  // Either side of d: repulsion below (pushed to -y), attraction above (pulled to +y).
  for (double d : {0.40, 0.44}) {
    const std::vector<Agent> clique = {agent(0, Vec3::Zero(), Vec3::Zero()), agent(1, Vec3(0, d, 0), Vec3::Zero())};
    const Vec3 u = control(*c, observation(clique, kStill));
    EXPECT_GT(std::abs(u.y()), 1e-4);
    EXPECT_EQ(u.y() > 0.0, d > 0.421) << "distance " << d;
  }
}

TEST(OlfatiSaber, EpsilonEntersTheSigmaNorm) {
  // eps = 0.5: |0.3|_s = 0.043..., d_s and r_s recomputed with eps = 0.5 -> u_x = -0.10966106223467474.
  auto c = make<Controller>("{type: olfati_saber, c1_gamma: 0, c2_gamma: 0, c2_alpha: 0, epsilon: 0.5}");
  const std::vector<Agent> clique = {agent(0, Vec3::Zero(), Vec3::Zero()), agent(1, Vec3(0.3, 0, 0), Vec3::Zero())};
  EXPECT_NEAR((control(*c, observation(clique, kStill)) - Vec3(-0.10966106223467474, 0, 0)).norm(), 0.0, 1e-12);
}

// --- bump function, through the consensus weight a_ij = rho_h(|q_j - q_i|_s / r_s) -----------

TEST(OlfatiSaber, BumpFunctionInEachRegion) {
  // c1_alpha = 0 and p_j - p_i = e_x: u = c2_alpha a_ij e_x. Distances chosen so that
  // |dq|_s / r_s = 0.2 (flat part), 0.7 (cosine part, exactly 1/2), 0.95 (tail).
  auto c = make<Controller>("{type: olfati_saber, c1_gamma: 0, c2_gamma: 0, c1_alpha: 0}");
  struct Case {
    double dist, bump;
  };
  const Case cases[] = {{0.20666468880604535, 1.0},
                        {0.38714882761552905, 0.5},
                        {0.45131418083032027, 0.0170370868554659},
                        {0.4631, 0.0}};  // at r: not a neighbour (rho_h(1) = 0 as well)
  for (const Case& k : cases) {
    const std::vector<Agent> clique = {agent(0, Vec3::Zero(), Vec3::Zero()), agent(1, Vec3(0, 0, k.dist), Vec3::UnitX())};
    EXPECT_NEAR((control(*c, observation(clique, kStill)) - Vec3(k.bump, 0, 0)).norm(), 0.0, 1e-12) << k.dist;
  }
  // Continuity at z = h r_s: 1 on both sides.
  const double z_h = 0.4 * 0.10666196624780744;
  const double dist_h = std::sqrt((std::pow(1.0 + 0.1 * z_h, 2) - 1.0) / 0.1);
  for (double dd : {-1e-7, 1e-7}) {
    const std::vector<Agent> clique = {agent(0, Vec3::Zero(), Vec3::Zero()), agent(1, Vec3(dist_h + dd, 0, 0), Vec3::UnitY())};
    EXPECT_NEAR(control(*c, observation(clique, kStill)).y(), 1.0, 1e-5);
  }
}

TEST(OlfatiSaber, ZeroRelativeVelocityLeavesOnlyTheGradient) {
  auto full = make<Controller>(kNoGamma);
  auto grad = make<Controller>(kGradientOnly);
  const Vec3 v(0.2, -0.1, 0.05);
  const std::vector<Agent> clique = {agent(0, Vec3::Zero(), v), agent(1, Vec3(0.3, 0.1, 0), v)};
  const Vec3 u = control(*full, observation(clique, kStill));
  EXPECT_NEAR((u - control(*grad, observation(clique, kStill))).norm(), 0.0, 1e-15);
  EXPECT_GT(u.norm(), 0.05);
}

// --- beta ---------------------------------------------------------------------------------

TEST(OlfatiSaber, PhiBetaStaticPoint) {
  auto c = make<Controller>(kGradientOnly);
  // A static beta-point 0.3 m away along -x: |0.3|_s = 0.04489920307814588,
  // phi_beta = -0.9607918860068958, u = -1.5 phi_beta 0.3/sqrt(1.009) = +0.43042378023127636.
  const std::vector<BetaPoint> obs = {static_point(Vec3(-0.3, 0, 0))};
  const std::vector<Agent> clique = {agent(0, Vec3::Zero(), Vec3::Zero(), obs)};
  EXPECT_NEAR((control(*c, observation(clique, kStill)) - Vec3(0.43042378023127636, 0, 0)).norm(), 0.0, 1e-12);
  // phi_beta <= 0 and it vanishes beyond d' (0.421) although the point is perceived (r' = 0.4631).
  for (double d : {0.05, 0.2, 0.35, 0.42}) {
    const std::vector<BetaPoint> o2 = {static_point(Vec3(0, 0, d))};
    const std::vector<Agent> cl = {agent(0, Vec3::Zero(), Vec3::Zero(), o2)};
    EXPECT_LT(control(*c, observation(cl, kStill)).z(), 0.0) << d;  // pushed away from the point
  }
  for (double d : {0.421, 0.44, 0.46}) {
    const std::vector<BetaPoint> o2 = {static_point(Vec3(0, 0, d))};
    const std::vector<Agent> cl = {agent(0, Vec3::Zero(), Vec3::Zero(), o2)};
    EXPECT_LT(control(*c, observation(cl, kStill)).norm(), 1e-15) << d;
  }
}

TEST(OlfatiSaber, BetaConsensusDampsOnlyTheNormalVelocity) {
  // c1_beta = 0: u = c2_beta b_ik (P p_i - p_i). Point along -x at 0.3 m, p_i = (0.1, 0.2, 0):
  // P p_i = (0, 0.2, 0); b_ik = rho_0.4(0.0449/0.0882) = 0.9209237745178879.
  auto c = make<Controller>("{type: olfati_saber, c1_gamma: 0, c2_gamma: 0, c1_beta: 0}");
  const std::vector<BetaPoint> obs = {static_point(Vec3(-0.3, 0, 0))};
  const std::vector<Agent> clique = {agent(0, Vec3::Zero(), Vec3(0.1, 0.2, 0), obs)};
  EXPECT_NEAR((control(*c, observation(clique, kStill)) - Vec3(-0.09209237745178879, 0, 0)).norm(), 0.0, 1e-12);
}

TEST(OlfatiSaber, KnWidensDBetaAmongDenseStaticObstacles) {
  auto c = make<Controller>(kGradientOnly);
  // One point at 0.44 m (beyond d' = 0.421): no force. Two such points: d' -> 1.6 * 0.421,
  // both repel: u = 1.5 phi_beta(|0.44|_s; |0.6736|_s) sigma(dq) summed = (-0.73235..., -0.73235..., 0).
  const std::vector<BetaPoint> one = {static_point(Vec3(0.44, 0, 0))};
  const std::vector<Agent> c1 = {agent(0, Vec3::Zero(), Vec3::Zero(), one)};
  EXPECT_LT(control(*c, observation(c1, kStill)).norm(), 1e-15);
  const std::vector<BetaPoint> two = {static_point(Vec3(0.44, 0, 0)), static_point(Vec3(0, 0.44, 0))};
  const std::vector<Agent> c2 = {agent(0, Vec3::Zero(), Vec3::Zero(), two)};
  EXPECT_NEAR((control(*c, observation(c2, kStill)) - Vec3(-0.7323544481366832, -0.7323544481366832, 0)).norm(), 0.0,
              1e-12);
  auto no_kn = make<Controller>("{type: olfati_saber, c1_gamma: 0, c2_gamma: 0, c2_alpha: 0, c2_beta: 0, k_n: 1}");
  EXPECT_LT(control(*no_kn, observation(c2, kStill)).norm(), 1e-15);
  // Dynamic obstacles do not trigger k_n.
  const std::vector<BetaPoint> mixed = {static_point(Vec3(0.44, 0, 0)), sphere(Vec3(0, 3, 0), 0.12, Vec3::Zero())};
  const std::vector<Agent> c3 = {agent(0, Vec3::Zero(), Vec3::Zero(), mixed)};
  EXPECT_LT(control(*c, observation(c3, kStill)).norm(), 1e-15);
}

TEST(OlfatiSaber, MovingSphereBetaAgent) {
  // Other-group robot at (0.4, 0, 0), radius 0.12, velocity (-0.1, 0.05, 0); p_i = (0.1, 0, 0).
  // qh = (0.28, 0, 0), mu = 0.3, ph = v_o + mu P (p_i - v_o) = (-0.1, 0.035, 0).
  auto c = make<Controller>(kNoGamma);
  const std::vector<BetaPoint> obs = {sphere(Vec3(0.4, 0, 0), 0.12, Vec3(-0.1, 0.05, 0))};
  const std::vector<Agent> clique = {agent(0, Vec3::Zero(), Vec3(0.1, 0, 0), obs)};
  EXPECT_NEAR((control(*c, observation(clique, kStill)) - Vec3(-0.6306636393333824, 0.03454969701641141, 0)).norm(), 0.0,
              1e-12);
  // Perceived only while its surface is closer than r' = 0.4631.
  const std::vector<BetaPoint> far = {sphere(Vec3(0.12 + 0.4632, 0, 0), 0.12, Vec3(-0.1, 0, 0))};
  const std::vector<Agent> cf = {agent(0, Vec3::Zero(), Vec3(0.1, 0, 0), far)};
  EXPECT_LT(control(*c, observation(cf, kStill)).norm(), 1e-15);
}

// --- gamma --------------------------------------------------------------------------------

TEST(OlfatiSaber, GammaNavigationToTheReferenceAtObsT) {
  auto c = make<Controller>("{type: olfati_saber}");
  // p_r(t) = (0.5, 2, 2) + t (0.25, 0, 0): at t = 2, (1, 2, 2). q_i = (0, 0, 1), p_i = (0.1, 0.1, 0):
  // u = -0.4 (q_i - q_r)/sqrt(1 + 6) - 2 sqrt(0.4) (p_i - v_r).
  const LineReference ref(Vec3(0.5, 2, 2), Vec3(0.25, 0, 0));
  const std::vector<Agent> clique = {agent(0, Vec3(0, 0, 1), Vec3(0.1, 0.1, 0))};
  const Vec3 expect(0.34092244881379363, 0.17588047200064658, 0.15118578920369088);
  EXPECT_NEAR((control(*c, observation(clique, ref, 2.0)) - expect).norm(), 0.0, 1e-12);
  EXPECT_GT((control(*c, observation(clique, ref, 0.0)) - expect).norm(), 0.01);  // sampled at obs.t
  // The position part is bounded by c1_gamma however far the reference is.
  auto pos = make<Controller>("{type: olfati_saber, c2_gamma: 0}");
  const LineReference far(Vec3(1e6, 0, 0), Vec3::Zero());
  EXPECT_NEAR(control(*pos, observation(clique, far)).norm(), 0.4, 1e-9);
}

TEST(OlfatiSaber, AllTermsTogether) {
  // Neighbour at (0.3, 0.1, 1) moving (0, 0.1, 0), static point at (0, -0.35, 1), reference
  // (2, 0, 1) moving (0.25, 0, 0); q_i = (0, 0, 1), p_i = (0.1, 0, 0). The controller returns the
  // raw sum (|u| = 0.49 > u_max: the host saturates).
  auto c = make<Controller>("{type: olfati_saber}");
  const LineReference ref(Vec3(2, 0, 1), Vec3(0.25, 0, 0));
  const std::vector<BetaPoint> obs = {static_point(Vec3(0, -0.35, 1))};
  const std::vector<Agent> clique = {agent(0, Vec3(0, 0, 1), Vec3(0.1, 0, 0), obs),
                                     agent(4, Vec3(0.3, 0.1, 1), Vec3(0, 0.1, 0))};
  ControlReport report;
  const Vec3 u = c->compute(observation(clique, ref), report);
  EXPECT_NEAR((u - Vec3(0.35204409538932613, 0.3431407971819096, 0)).norm(), 0.0, 1e-12);
  EXPECT_EQ(report.candidates, 1);
}

// --- guards -------------------------------------------------------------------------------

TEST(OlfatiSaber, CoincidentAgentsArePushedApartById) {
  auto c = make<Controller>(kNoGamma);
  const Vec3 p(3, 1, 1);
  const std::vector<Agent> a = {agent(2, p, Vec3::Zero()), agent(5, p, Vec3::Zero())};
  const std::vector<Agent> b = {agent(5, p, Vec3::Zero()), agent(2, p, Vec3::Zero())};
  const Vec3 ua = control(*c, observation(a, kStill)), ub = control(*c, observation(b, kStill));
  ASSERT_TRUE(finite(ua) && finite(ub));
  // phi_alpha(0) = -0.7879096854353901 along the id-ordered unit x: lower id to -x.
  EXPECT_NEAR((ua - Vec3(-0.7879096854353901, 0, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((ub + ua).norm(), 0.0, 1e-15);
}

TEST(OlfatiSaber, AgentOnABetaPointOrInsideASphereStaysFinite) {
  auto c = make<Controller>(kNoGamma);
  // Static beta-point at the agent's own position: no direction, no force, no NaN.
  const std::vector<BetaPoint> on = {static_point(Vec3(1, 1, 1))};
  const std::vector<Agent> c1 = {agent(0, Vec3(1, 1, 1), Vec3(0.2, 0, 0), on)};
  const Vec3 u1 = control(*c, observation(c1, kStill));
  EXPECT_TRUE(finite(u1));
  EXPECT_LT(u1.norm(), 1e-15);
  // Inside a dynamic sphere (centre 0.05 m away along +x, radius 0.12): pushed out, i.e. to -x.
  const std::vector<BetaPoint> in = {sphere(Vec3(0.05, 0, 0), 0.12, Vec3::Zero())};
  const std::vector<Agent> c2 = {agent(0, Vec3::Zero(), Vec3::Zero(), in)};
  const Vec3 u2 = control(*c, observation(c2, kStill));
  EXPECT_TRUE(finite(u2));
  EXPECT_LT(u2.x(), -1e-3);
  // At the centre of the sphere: finite.
  const std::vector<BetaPoint> centre = {sphere(Vec3::Zero(), 0.12, Vec3(0.1, 0, 0))};
  const std::vector<Agent> c3 = {agent(0, Vec3::Zero(), Vec3::Zero(), centre)};
  EXPECT_TRUE(finite(control(*c, observation(c3, kStill))));
}

TEST(OlfatiSaber, PreSaturateKeepsBothLimits) {
  auto raw = make<Controller>("{type: olfati_saber}");
  auto sat = make<Controller>("{type: olfati_saber, pre_saturate: true}");
  const LineReference ref(Vec3(5, 5, 5), Vec3(0.3, 0, 0));
  for (const Vec3& v : {Vec3(0.29, 0, 0), Vec3(0, 0.3, 0), Vec3(-0.1, 0.2, 0.1)}) {
    const std::vector<Agent> clique = {agent(0, Vec3::Zero(), v), agent(1, Vec3(0.1, 0, 0), Vec3(-0.2, 0, 0))};
    const Observation o = observation(clique, ref);
    const Vec3 ur = control(*raw, o), us = control(*sat, o);
    EXPECT_GT(ur.norm(), o.limits.u_max);
    EXPECT_LE(us.norm(), o.limits.u_max + 1e-12);
    EXPECT_LE((v + o.dt * us).norm(), o.limits.v_max + 1e-12);
    // The host's own saturation leaves it unchanged.
    const PlantStep s = Plant(o.limits.u_max, o.limits.v_max).step(RobotState{Vec3::Zero(), v}, us, o.dt);
    EXPECT_NEAR((s.u_applied - us).norm(), 0.0, 1e-12);
  }
}

TEST(OlfatiSaber, Configuration) {
  EXPECT_THROW(make<Controller>("{type: olfati_saber, a: 11}"), ConfigError);         // a > b
  EXPECT_THROW(make<Controller>("{type: olfati_saber, r_alpha: 0.4}"), ConfigError);  // r <= d
  EXPECT_THROW(make<Controller>("{type: olfati_saber, h: 1}"), ConfigError);
  EXPECT_THROW(make<Controller>("{type: olfati_saber, k_n: 0.5}"), ConfigError);
  EXPECT_NO_THROW(make<Controller>("{type: olfati_saber, a: 5, b: 5}"));  // c = 0
  auto c = make<Controller>("{type: olfati_saber}");
  const std::vector<Agent> clique = {agent(0, Vec3::Zero(), Vec3::Zero())};
  Observation o;
  o.clique = clique;
  ControlReport r;
  EXPECT_THROW(c->compute(o, r), std::logic_error);  // no reference
}

// --- closed loop --------------------------------------------------------------------------

TEST(OlfatiSaber, TwoAgentsWithoutGammaSettleAtDOrEscapeTheShallowWell) {
  // Double integrators through the host's plant step, gamma off. Started near d (the well
  // between d and r_alpha = 1.1 d is only 5e-5 m^2/s^2 deep with the seed's values), the pair relaxes to the potential's minimum
  // |q_j - q_i| = d = 0.421. Started at 0.30 m, the repulsion releases 6.7e-3 (from 0.38 m
  // still 5e-4), more than the well holds and the consensus damping removes before r_alpha: the pair leaves the interaction range and
  // drifts apart. Cohesion of this baseline therefore comes from the gamma term.
  const Limits lim = gibbsflock::testing::default_scene().limits;
  auto run = [&](double start, RobotState& x0, RobotState& x1) {
    auto c0 = make<Controller>(kNoGamma);
    auto c1 = make<Controller>(kNoGamma);
    x0 = RobotState{Vec3(1, 0, 1), Vec3::Zero()};
    x1 = RobotState{Vec3(1 + start, 0.01, 1), Vec3::Zero()};
    for (int k = 0; k < 2000; ++k) {
      const std::vector<Agent> a = {agent(0, x0.p, x0.v), agent(1, x1.p, x1.v)};
      const std::vector<Agent> b = {agent(1, x1.p, x1.v), agent(0, x0.p, x0.v)};
      const Vec3 u0 = control(*c0, observation(a, kStill)), u1 = control(*c1, observation(b, kStill));
      x0 = Plant(lim.u_max, lim.v_max).step(x0, u0, 0.05).next;
      x1 = Plant(lim.u_max, lim.v_max).step(x1, u1, 0.05).next;
    }
  };
  RobotState x0, x1;
  for (double start : {0.40, 0.45}) {
    run(start, x0, x1);
    EXPECT_NEAR((x1.p - x0.p).norm(), 0.421, 1e-4) << "start " << start;
    EXPECT_LT(x0.v.norm() + x1.v.norm(), 1e-4) << "start " << start;
  }
  run(0.30, x0, x1);
  EXPECT_GT((x1.p - x0.p).norm(), 0.4631);
  EXPECT_NEAR((x0.v + x1.v).norm(), 0.0, 1e-9);  // momentum is conserved: internal forces only
}

TEST(OlfatiSaber, OpenSpaceFlockFollowsTheReference) {
  const std::string scenes = std::string(GIBBSFLOCK_SOURCE_DIR) + "/scenarios";
  for (uint64_t seed : {1u, 2u, 3u}) {
    SceneOptions o;
    o.controller = "olfati_saber";
    o.seed = seed;
    const LoadedScene s = load_scene(scenes + "/open_space.yaml", o, gibbsflock::testing::registry());
    Simulation sim(s, gibbsflock::testing::registry(), 1);
    ASSERT_EQ(sim.robot_count(), 4);
    const Vec3 v_r(0.25, 0, 0);  // the reference: (2, 0, 2) -> (38, 0, 2) at 0.25 m/s
    double min_pair = std::numeric_limits<double>::infinity(), nn_lo = min_pair, nn_hi = 0.0;
    double worst_dev = 0.0, worst_dv = 0.0;
    std::vector<double> final_pairs;
    while (sim.step_index() < sim.total_steps()) {
      sim.step();
      const auto& x = sim.states();
      const double t = sim.time();
      const Vec3 p_r = Vec3(2, 0, 2) + t * v_r;
      final_pairs.clear();
      for (int i = 0; i < 4; ++i) {
        double nn = std::numeric_limits<double>::infinity();
        for (int j = 0; j < 4; ++j)
          if (j != i) {
            const double d = (x[i].p - x[j].p).norm();
            nn = std::min(nn, d);
            if (j > i) final_pairs.push_back(d);
          }
        min_pair = std::min(min_pair, nn);
        if (t >= 40.0) {  // after the flock has formed
          nn_lo = std::min(nn_lo, nn);
          nn_hi = std::max(nn_hi, nn);
          worst_dev = std::max(worst_dev, (x[i].p - p_r).norm());
          worst_dv = std::max(worst_dv, (x[i].v - v_r).norm());
        }
      }
    }
    // No collision (2 r_c = 0.24) at any time.
    EXPECT_GT(min_pair, 0.24) << "seed " << seed;
    // Spacing: the gamma pull compresses the lattice below d (docs/baselines.md, "Edge cases",
    // "Reading the paper's table"): within [0.8 d, d].
    EXPECT_GE(nn_lo, 0.8 * 0.421) << "seed " << seed;
    EXPECT_LE(nn_hi, 0.421) << "seed " << seed;
    // The end state is the regular tetrahedron of the static force balance
    // 0.4 R/sqrt(1+R^2) = -4 phi_alpha(|a|_s) R/sqrt(1+eps a^2), R = a sqrt(3/8): a = 0.37509 m.
    for (double d : final_pairs) EXPECT_NEAR(d, 0.37509, 2e-3) << "seed " << seed;
    // Tracking: every robot within 0.3 m of p_r (the tetrahedron's circumradius is 0.23 m) and
    // at the reference velocity.
    EXPECT_LT(worst_dev, 0.3) << "seed " << seed;
    EXPECT_LT(worst_dv, 0.02) << "seed " << seed;
  }
}

}  // namespace
}  // namespace gibbsflock
