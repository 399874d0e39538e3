// vasarhelyi: the 2018 model on a double integrator. Each term against values
// computed by hand from the formulas in docs/baselines.md (arithmetic in the
// comments), the guards, the velocity-to-acceleration conversion, and a
// closed-loop run in open_space.
//
// Most formula tests read the desired velocity back from the command: with
// tau = 100 s and a generous v_max the command u = (v_d - v)/tau is far below
// u_max, so v_d = v + tau u exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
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

Vec3 control(Controller& c, const Observation& o) {
  ControlReport r;
  return c.compute(o, r);
}

constexpr double kTau = 100.0;
// Reads v_d back: tau = 100, cutoff far away (the observation's v_max is raised too).
Vec3 desired(Controller& c, std::span<const Agent> clique, const Reference& ref, double t = 0.0) {
  Observation o = observation(clique, ref, t);
  o.limits.v_max = 10.0;
  const Vec3 u = control(c, o);
  EXPECT_LT(u.norm(), o.limits.u_max);
  return clique[0].state.v + kTau * u;
}

const std::string kProbe = "tau: 100, v_max: 10, ";  // prefix for the probes' YAML

// The reference sits on the agent with zero velocity unless a test says otherwise: v_nav = 0.
const LineReference kOrigin(Vec3::Zero(), Vec3::Zero());

// --- braking curve D, through the shill term ------------------------------------------------

TEST(Vasarhelyi, BrakingCurveInEachRegionThroughTheShill) {
  // p_shill = 1, a_shill = 0.2: linear below r = a/p^2 = 0.2 m, square root above; r0_shill = 0.1.
  // A static point at distance s along -x; the agent moves towards it at 0.5 m/s.
  // v_s = 0.1 e_x (away from the point), v_is = 0.6, shill = (0.6 - D(s - 0.1)) e_x.
  auto c = make<Controller>("{type: vasarhelyi, " + kProbe + "p_shill: 1, a_shill: 0.2}");
  struct Case {
    double s, D;
  };
  const Case cases[] = {
      {0.05, 0.0},                          // r < 0: full braking
      {0.1, 0.0},                           // r = 0
      {0.2, 0.1},                           // linear: r p = 0.1
      {0.3, 0.2},                           // at r = a/p^2 both branches give a/p = 0.2
      {0.5, std::sqrt(2 * 0.2 * 0.4 - 0.04)},  // sqrt(2 a r - a^2/p^2) = 0.34641016...
  };
  for (const Case& k : cases) {
    const std::vector<BetaPoint> obs = {static_point(Vec3(-k.s, 0, 0))};
    const std::vector<Agent> clique = {agent(0, Vec3::Zero(), Vec3(-0.5, 0, 0), obs)};
    EXPECT_NEAR((desired(*c, clique, kOrigin) - Vec3(0.6 - k.D, 0, 0)).norm(), 0.0, 1e-12) << "s = " << k.s;
  }
  // Far enough that D(1.9) = 0.8485 > 0.6: no shill.
  const std::vector<BetaPoint> far = {static_point(Vec3(-2.0, 0, 0))};
  const std::vector<Agent> cf = {agent(0, Vec3::Zero(), Vec3(-0.5, 0, 0), far)};
  EXPECT_NEAR(desired(*c, cf, kOrigin).norm(), 0.0, 1e-12);
  // C1 at r = a/p^2: the slope is p = 1 on both sides.
  for (double h : {-1e-6, 1e-6}) {
    const std::vector<BetaPoint> o = {static_point(Vec3(-(0.3 + h), 0, 0))};
    const std::vector<Agent> cl = {agent(0, Vec3::Zero(), Vec3(-0.5, 0, 0), o)};
    EXPECT_NEAR(desired(*c, cl, kOrigin).x(), 0.6 - (0.2 + h), 1e-10) << h;
  }
}

TEST(Vasarhelyi, ShillWithThePapersValuesBrakesTangentialMotionToo) {
  // Paper's values (r0 0.1, v 0.1, p 0.3, a 0.2). A wall point 0.3 m along -y; the agent moves
  // along the wall at (0.25, 0, 0). v_s = (0, 0.1, 0), v_is = |(-0.25, 0.1, 0)| = 0.26926,
  // D(0.2) = 0.06: shill = (1 - 0.06/0.26926) (v_s - v_i).
  auto c = make<Controller>("{type: vasarhelyi, " + kProbe + "}");
  const std::vector<BetaPoint> obs = {static_point(Vec3(0, -0.3, 0))};
  const std::vector<Agent> clique = {agent(0, Vec3::Zero(), Vec3(0.25, 0, 0), obs)};
  const double vis = std::sqrt(0.25 * 0.25 + 0.01);
  const Vec3 expect = (1.0 - 0.06 / vis) * Vec3(-0.25, 0.1, 0);
  EXPECT_NEAR((desired(*c, clique, kOrigin) - expect).norm(), 0.0, 1e-12);
}

// --- alignment (friction) -------------------------------------------------------------------

TEST(Vasarhelyi, FrictionTermMatchesHandValues) {
  // No repulsion (p_rep = 0), a wide cluster range; paper's friction values: C 0.25, v_frict 0.1,
  // p 0.3, a 0.2, r0_frict 0.3 (absolute). The agent moves at (0.1, 0, 0).
  auto c = make<Controller>("{type: vasarhelyi, " + kProbe + "p_rep: 0, r_cluster: 5}");
  struct Case {
    double r;
    Vec3 vj, vd;
  };
  const Case cases[] = {
      // D(0.15) = 0.045 < slack 0.1; v_ij = 0.3: 0.25 (0.3 - 0.1) towards v_j - v_i = -x.
      {0.45, Vec3(-0.2, 0, 0), Vec3(-0.05, 0, 0)},
      // D(0.6) = 0.18 > slack: 0.25 (0.3 - 0.18).
      {0.9, Vec3(-0.2, 0, 0), Vec3(-0.03, 0, 0)},
      // sqrt branch (r - r0 = 2.7 > a/p^2 = 2.22): D = sqrt(1.08 - 0.4444) = 0.797217...; v_ij = 1.1.
      {3.0, Vec3(-1.0, 0, 0), Vec3(-0.25 * (1.1 - std::sqrt(2 * 0.2 * 2.7 - 0.04 / 0.09)), 0, 0)},
      // v_ij = 0.05 below the slack: nothing.
      {0.45, Vec3(0.05, 0, 0), Vec3::Zero()},
      // Zero relative velocity: nothing, no NaN.
      {0.45, Vec3(0.1, 0, 0), Vec3::Zero()},
  };
  for (const Case& k : cases) {
    const std::vector<Agent> clique = {agent(0, Vec3::Zero(), Vec3(0.1, 0, 0)), agent(1, Vec3(0, k.r, 0), k.vj)};
    EXPECT_NEAR((desired(*c, clique, kOrigin) - k.vd).norm(), 0.0, 1e-12) << "r = " << k.r;
  }
  // robotsim's offset reading: D from r0_rep + r0_frict = 0.721: D(0.179) = 0.0537 < slack -> 0.05.
  auto off = make<Controller>("{type: vasarhelyi, " + kProbe + "p_rep: 0, r_cluster: 5, r0_frict_mode: offset}");
  const std::vector<Agent> clique = {agent(0, Vec3::Zero(), Vec3(0.1, 0, 0)), agent(1, Vec3(0, 0.9, 0), Vec3(-0.2, 0, 0))};
  EXPECT_NEAR((desired(*off, clique, kOrigin) - Vec3(-0.05, 0, 0)).norm(), 0.0, 1e-12);
  // Beyond r_cluster: no interaction.
  auto near = make<Controller>("{type: vasarhelyi, " + kProbe + "p_rep: 0}");
  EXPECT_NEAR(desired(*near, clique, kOrigin).norm(), 0.0, 1e-12);
}

TEST(Vasarhelyi, OppositeVelocitiesAlign) {
  // The paper's sign: v_i is pulled towards v_j (SwarmLab's inverted sign would push it away).
  auto c = make<Controller>("{type: vasarhelyi, " + kProbe + "p_rep: 0}");
  const std::vector<Agent> a = {agent(0, Vec3::Zero(), Vec3(0.2, 0, 0)), agent(1, Vec3(0, 0.4, 0), Vec3(-0.2, 0, 0))};
  const std::vector<Agent> b = {agent(1, Vec3(0, 0.4, 0), Vec3(-0.2, 0, 0)), agent(0, Vec3::Zero(), Vec3(0.2, 0, 0))};
  // D(0.1) = 0.03 < 0.1: 0.25 (0.4 - 0.1) = 0.075 towards the other's velocity.
  EXPECT_NEAR((desired(*c, a, kOrigin) - Vec3(-0.075, 0, 0)).norm(), 0.0, 1e-12);
  const LineReference at_b(Vec3(0, 0.4, 0), Vec3::Zero());  // no tracking pull on agent 1 either
  EXPECT_NEAR((desired(*c, b, at_b) - Vec3(0.075, 0, 0)).norm(), 0.0, 1e-12);
}

// --- repulsion, tracking, cutoff ------------------------------------------------------------

TEST(Vasarhelyi, RepulsionIsLinearInsideR0Rep) {
  auto c = make<Controller>("{type: vasarhelyi, " + kProbe + "C_frict: 0}");
  // 3 (0.421 - 0.3) = 0.363 away from the neighbour; nothing at or beyond r0_rep.
  const std::vector<Agent> a = {agent(0, Vec3::Zero(), Vec3::Zero()), agent(1, Vec3(0, 0, 0.3), Vec3::Zero())};
  EXPECT_NEAR((desired(*c, a, kOrigin) - Vec3(0, 0, -0.363)).norm(), 0.0, 1e-12);
  const std::vector<Agent> b = {agent(0, Vec3::Zero(), Vec3::Zero()), agent(1, Vec3(0.3, 0.2, 0), Vec3::Zero())};
  EXPECT_NEAR((desired(*c, b, kOrigin) - 3.0 * (0.421 - std::sqrt(0.13)) * -Vec3(0.3, 0.2, 0).normalized()).norm(), 0.0,
              1e-12);
  for (double r : {0.421, 0.45}) {
    const std::vector<Agent> d = {agent(0, Vec3::Zero(), Vec3::Zero()), agent(1, Vec3(r, 0, 0), Vec3::Zero())};
    EXPECT_NEAR(desired(*c, d, kOrigin).norm(), 0.0, 1e-15) << r;
  }
}

TEST(Vasarhelyi, KnTargetScalesTheRepulsionRangeOnlyWhenAsked) {
  // Two static points far enough (3 m) that their shills are silent (D(2.9) > |v_is| = 0.1).
  const std::vector<BetaPoint> dense = {static_point(Vec3(3, 0, 0)), static_point(Vec3(-3, 0, 0))};
  const std::vector<Agent> a = {agent(0, Vec3::Zero(), Vec3::Zero(), dense), agent(1, Vec3(0, 0.5, 0), Vec3::Zero())};
  auto none = make<Controller>("{type: vasarhelyi, " + kProbe + "r_cluster: 1}");
  EXPECT_NEAR(desired(*none, a, kOrigin).norm(), 0.0, 1e-15);  // default: k_n is a no-op
  auto rep = make<Controller>("{type: vasarhelyi, " + kProbe + "r_cluster: 1, k_n_target: r0_rep}");
  // r0_rep -> 1.6 * 0.421 = 0.6736: 3 (0.6736 - 0.5) = 0.5208 along -y.
  EXPECT_NEAR((desired(*rep, a, kOrigin) - Vec3(0, -3.0 * (1.6 * 0.421 - 0.5), 0)).norm(), 0.0, 1e-12);
}

TEST(Vasarhelyi, TrackingReplacesSelfPropulsion) {
  auto c = make<Controller>("{type: vasarhelyi, " + kProbe + "}");
  const std::vector<Agent> a = {agent(0, Vec3::Zero(), Vec3(0.05, 0, 0))};
  // e = (0.2, 0, 0): 0.5 * 0.2 = 0.1 along e, plus v_r = (0, 0.1, 0).
  const LineReference near(Vec3(0.2, 0, 0), Vec3(0, 0.1, 0));
  EXPECT_NEAR((desired(*c, a, near) - Vec3(0.1, 0.1, 0)).norm(), 0.0, 1e-12);
  // e = (0, 0, 3) at t = 2 (p_r(t) = (0, -0.2, 3) + t (0, 0.1, 0)): the correction saturates at v_nav_max = 0.3.
  const LineReference far(Vec3(0, -0.2, 3), Vec3(0, 0.1, 0));
  EXPECT_NEAR((desired(*c, a, far, 2.0) - Vec3(0, 0.1, 0.3)).norm(), 0.0, 1e-12);
  // No self-propulsion: at the reference, at rest, a lone agent's command is zero.
  const std::vector<Agent> b = {agent(0, Vec3::Zero(), Vec3::Zero())};
  EXPECT_NEAR(control(*c, observation(b, kOrigin)).norm(), 0.0, 1e-15);
}

TEST(Vasarhelyi, CutoffKeepsTheDirectionAndCommandIsFeasible) {
  // Paper values, tau = dt: repulsion 3 (0.421 - 0.1) = 0.963 along -x plus tracking 0.2 along +y.
  auto c = make<Controller>("{type: vasarhelyi}");
  const LineReference ref(Vec3(0, 0.4, 0), Vec3::Zero());
  const std::vector<Agent> a = {agent(0, Vec3::Zero(), Vec3::Zero()), agent(1, Vec3(0.1, 0, 0), Vec3::Zero())};
  // v_d = 0.3 (-0.963, 0.2, 0)/|.|; u = sat_0.4(v_d / 0.05) = 0.4 unit(v_d).
  const Vec3 u = control(*c, observation(a, ref));
  EXPECT_NEAR((u - 0.4 * Vec3(-0.963, 0.2, 0).normalized()).norm(), 0.0, 1e-12);
  // With tau = 100 the cutoff is visible in v_d itself.
  auto slow = make<Controller>("{type: vasarhelyi, tau: 100}");
  const Vec3 vd = a[0].state.v + 100.0 * control(*slow, observation(a, ref));
  EXPECT_NEAR((vd - 0.3 * Vec3(-0.963, 0.2, 0).normalized()).norm(), 0.0, 1e-12);

  // Random states: |u| <= u_max and |v + dt u| <= v_max hold without the host's clipping, and the
  // host's plant step applies u unchanged.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  auto rnd = [&](double s) { return Vec3(s * U(rng), s * U(rng), s * U(rng)); };
  for (int k = 0; k < 500; ++k) {
    Vec3 v = rnd(0.3);
    if (v.norm() > 0.3) v *= 0.3 / v.norm();
    const std::vector<BetaPoint> obs = {static_point(rnd(0.4)), sphere(rnd(0.6), 0.12, rnd(0.3))};
    const std::vector<Agent> cl = {agent(0, Vec3::Zero(), v, obs), agent(1, rnd(0.45), rnd(0.3)), agent(2, rnd(0.45), rnd(0.3))};
    const LineReference r(rnd(2.0), rnd(0.2));
    const Observation o = observation(cl, r, 0.0);
    const Vec3 uk = control(*c, o);
    ASSERT_TRUE(uk.allFinite());
    EXPECT_LE(uk.norm(), o.limits.u_max + 1e-12);
    EXPECT_LE((v + o.dt * uk).norm(), o.limits.v_max + 1e-12);
    const PlantStep s = Plant(o.limits.u_max, o.limits.v_max).step(RobotState{Vec3::Zero(), v}, uk, o.dt);
    EXPECT_NEAR((s.u_applied - uk).norm(), 0.0, 1e-12);
  }
}

// --- dynamic obstacles --------------------------------------------------------------------

TEST(Vasarhelyi, MovingSphereShill) {
  // Other-group robot alongside: centre (0.42, 0, 0), radius 0.12, both moving (0.2, 0, 0).
  // Surface distance 0.3, n = -x, v_s = v_o + 0.1 n = (0.1, 0, 0), v_is = 0.1, D(0.2) = 0.06:
  // shill = 0.4 (v_s - v_i) = (-0.04, 0, 0); tracking: v_r = (0.2, 0, 0).
  auto c = make<Controller>("{type: vasarhelyi, " + kProbe + "}");
  const LineReference ref(Vec3::Zero(), Vec3(0.2, 0, 0));
  const std::vector<BetaPoint> obs = {sphere(Vec3(0.42, 0, 0), 0.12, Vec3(0.2, 0, 0))};
  const std::vector<Agent> a = {agent(0, Vec3::Zero(), Vec3(0.2, 0, 0), obs)};
  EXPECT_NEAR((desired(*c, a, ref) - Vec3(0.16, 0, 0)).norm(), 0.0, 1e-12);
  // Repulsion mode: robot-centre distance 0.42 < r0_rep = 0.421: 3 * 0.001 along -x.
  auto rep = make<Controller>("{type: vasarhelyi, " + kProbe + "dynamic_obstacles: repulsion}");
  EXPECT_NEAR((desired(*rep, a, ref) - Vec3(0.2 - 0.003, 0, 0)).norm(), 0.0, 1e-12);
}

// --- guards -------------------------------------------------------------------------------

TEST(Vasarhelyi, CoincidentAgentsSeparateById) {
  auto c = make<Controller>("{type: vasarhelyi, " + kProbe + "}");
  const Vec3 p(2, 1, 1);
  const LineReference ref(p, Vec3::Zero());
  const std::vector<Agent> a = {agent(1, p, Vec3::Zero()), agent(6, p, Vec3::Zero())};
  const std::vector<Agent> b = {agent(6, p, Vec3::Zero()), agent(1, p, Vec3::Zero())};
  const Vec3 va = desired(*c, a, ref), vb = desired(*c, b, ref);
  ASSERT_TRUE(va.allFinite() && vb.allFinite());
  EXPECT_NEAR((va - Vec3(-3 * 0.421, 0, 0)).norm(), 0.0, 1e-12);  // lower id to -x
  EXPECT_NEAR((va + vb).norm(), 0.0, 1e-15);
}

TEST(Vasarhelyi, AgentOnABetaPointOrInsideASphereStaysFinite) {
  auto c = make<Controller>("{type: vasarhelyi}");
  // On a static beta-point: the shill has no direction and stands still; D = 0 gives the full
  // correction v_s - v_i = -v_i on top of v_nav = 0, so v_d = (-0.01, 0, 0) (with self-propulsion
  // v_nav ~ v_i this would be v_d = v_s = 0; docs/baselines.md, "Reference tracking", replaces it).
  const std::vector<BetaPoint> on = {static_point(Vec3(1, 1, 1))};
  const LineReference ref(Vec3(1, 1, 1), Vec3::Zero());
  const std::vector<Agent> a = {agent(0, Vec3(1, 1, 1), Vec3(0.01, 0, 0), on)};
  const Vec3 u = control(*c, observation(a, ref));
  EXPECT_TRUE(u.allFinite());
  EXPECT_NEAR((u - Vec3(-0.4, 0, 0)).norm(), 0.0, 1e-12);  // (-0.01 - 0.01)/0.05, at u_max
  // Inside a dynamic sphere (centre 0.05 m along +x): signed distance < 0, D = 0, pushed out (-x).
  const std::vector<BetaPoint> in = {sphere(Vec3(0.05, 0, 0), 0.12, Vec3::Zero())};
  const LineReference origin(Vec3::Zero(), Vec3::Zero());
  const std::vector<Agent> b = {agent(0, Vec3::Zero(), Vec3::Zero(), in)};
  const Vec3 ub = control(*c, observation(b, origin));
  EXPECT_TRUE(ub.allFinite());
  EXPECT_NEAR((ub - Vec3(-0.4, 0, 0)).norm(), 0.0, 1e-12);  // v_d = (-0.1, 0, 0), saturated at u_max
  // At the sphere's centre: finite.
  const std::vector<BetaPoint> centre = {sphere(Vec3::Zero(), 0.12, Vec3::Zero())};
  const std::vector<Agent> d = {agent(0, Vec3::Zero(), Vec3::Zero(), centre)};
  EXPECT_TRUE(control(*c, observation(d, origin)).allFinite());
}

TEST(Vasarhelyi, Configuration) {
  EXPECT_THROW(make<Controller>("{type: vasarhelyi, tau: 0.01}"), ConfigError);  // tau < dt
  EXPECT_THROW(make<Controller>("{type: vasarhelyi, k_n_target: r0_frict}"), ConfigError);
  EXPECT_THROW(make<Controller>("{type: vasarhelyi, p_rep: -1}"), ConfigError);
  auto c = make<Controller>("{type: vasarhelyi}");
  const std::vector<Agent> clique = {agent(0, Vec3::Zero(), Vec3::Zero())};
  Observation o;
  o.clique = clique;
  ControlReport r;
  EXPECT_THROW(c->compute(o, r), std::logic_error);  // no reference
}

// --- closed loop --------------------------------------------------------------------------

TEST(Vasarhelyi, TwoAgentsStartedCloseSeparateBeyondR0RepAndStop) {
  // No tracking (k_track = 0, v_r = 0): repulsion only pushes the pair apart. The model has no
  // attraction, and |u| <= u_max lets each robot shed only 0.02 m/s per step, so the pair
  // overshoots r0_rep a little; beyond it the alignment term and v_d = 0 stop both robots.
  auto c0 = make<Controller>("{type: vasarhelyi, k_track: 0}");
  auto c1 = make<Controller>("{type: vasarhelyi, k_track: 0}");
  const Limits lim = gibbsflock::testing::default_scene().limits;
  RobotState x0{Vec3(1, 0, 1), Vec3::Zero()}, x1{Vec3(1.25, 0.02, 1), Vec3::Zero()};
  const LineReference ref(Vec3(1, 0, 1), Vec3::Zero());
  double closest = 1.0;
  for (int k = 0; k < 1200; ++k) {
    const std::vector<Agent> a = {agent(0, x0.p, x0.v), agent(1, x1.p, x1.v)};
    const std::vector<Agent> b = {agent(1, x1.p, x1.v), agent(0, x0.p, x0.v)};
    const Vec3 u0 = control(*c0, observation(a, ref)), u1 = control(*c1, observation(b, ref));
    x0 = Plant(lim.u_max, lim.v_max).step(x0, u0, 0.05).next;
    x1 = Plant(lim.u_max, lim.v_max).step(x1, u1, 0.05).next;
    closest = std::min(closest, (x1.p - x0.p).norm());
  }
  EXPECT_GE(closest, 0.25 - 1e-12);  // never closer than the start
  const double d = (x1.p - x0.p).norm();
  EXPECT_GE(d, 0.421);
  EXPECT_LT(d, 0.5);
  EXPECT_LT(x0.v.norm() + x1.v.norm(), 1e-9);
  EXPECT_NEAR((x0.p + x1.p - Vec3(2.25, 0.02, 2)).norm(), 0.0, 1e-9);  // symmetric: the midpoint stays
}

TEST(Vasarhelyi, OpenSpaceFlockFollowsTheReference) {
  const std::string scenes = std::string(GIBBSFLOCK_SOURCE_DIR) + "/scenarios";
  for (uint64_t seed : {1u, 2u, 3u}) {
    SceneOptions o;
    o.controller = "vasarhelyi";
    o.seed = seed;
    const LoadedScene s = load_scene(scenes + "/open_space.yaml", o, gibbsflock::testing::registry());
    Simulation sim(s, gibbsflock::testing::registry(), 1);
    ASSERT_EQ(sim.robot_count(), 4);
    const Vec3 v_r(0.25, 0, 0);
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
        if (t >= 40.0) {
          nn_lo = std::min(nn_lo, nn);
          nn_hi = std::max(nn_hi, nn);
          worst_dev = std::max(worst_dev, (x[i].p - p_r).norm());
          worst_dv = std::max(worst_dv, (x[i].v - v_r).norm());
        }
      }
    }
    EXPECT_GT(min_pair, 0.24) << "seed " << seed;
    // Spacing: repulsion must balance the tracking pull, so neighbours sit inside r0_rep: [0.9 r0_rep, r0_rep].
    EXPECT_GE(nn_lo, 0.9 * 0.421) << "seed " << seed;
    EXPECT_LE(nn_hi, 0.421) << "seed " << seed;
    // The end state is the tetrahedron of k_track R = p_rep (r0_rep - a) 4R/a: a = 12 r0_rep/(0.5 + 12) = 0.40416.
    for (double d : final_pairs) EXPECT_NEAR(d, 0.40416, 1e-3) << "seed " << seed;
    EXPECT_LT(worst_dev, 0.3) << "seed " << seed;
    EXPECT_LT(worst_dv, 0.02) << "seed " << seed;
  }
}

}  // namespace
}  // namespace gibbsflock
