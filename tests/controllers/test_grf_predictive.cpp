// grf_predictive: the paper's controller on small cliques. A probe energy,
// built into the controller through a test BuildContext, records what the
// controller hands to its energies (predicted states, moved obstacles, the
// reference at t + H, each member's neighbours, the pairs), so the predictor,
// the clique structure and the neighbour models are checked directly; the
// choice of control is checked against an independent evaluation with the
// real energy plugins.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "gibbsflock/plant.hpp"
#include "gibbsflock/config.hpp"
#include "gibbsflock/registry.hpp"
#include "gibbsflock/simulator.hpp"
#include "gibbsflock/testing/alloc_counter.hpp"
#include "gibbsflock/testing/builders.hpp"
#include "support/plugin_test.hpp"

namespace gibbsflock {
namespace {

using testing::make;
constexpr double kH = 0.15;
constexpr double kDt = 0.05;

using testing::sphere;
using testing::static_point;

// Robots of one clique (robot 0 first, ids from 10), their obstacles and a
// constant-velocity reference, at t = 2 s, step 40.
struct Snapshot : testing::Clique {
  Snapshot() {
    reference = testing::LineReference(Vec3(3.0, 0.0, 1.0), Vec3(0.2, 0.0, 0.0));
    t = 2.0;
    dt = kDt;
    step = 40;
    first_id = 10;
  }
};

// ---- the probe energy ----
struct ProbeLog {
  struct Unary {
    int id;
    Eigen::Matrix3Xd p, v;
    std::vector<BetaPoint> obstacles;
    ReferenceSample reference;
    double horizon;
    Vec3 u_g;
  };
  struct Heuristic {
    int id;
    std::vector<RobotState> neighbours;
    ReferenceSample reference;
  };
  struct Pair {
    Eigen::Matrix3Xd pa, pb;
  };
  std::vector<Unary> unary;
  std::vector<Heuristic> heuristic;
  std::vector<Pair> pairs;
  void clear() { *this = ProbeLog{}; }
};
ProbeLog g_log;

class Probe final : public Energy {
 public:
  explicit Probe(bool pairwise) : pairwise_(pairwise) {}
  void configure(const Params&, const BuildContext&) override {}
  void add_heuristic(const HeuristicInput& in, HeuristicSum&) const override {
    g_log.heuristic.push_back({in.self.id, {in.neighbours.begin(), in.neighbours.end()}, in.reference});
  }
  void add_unary(const UnaryInput& in, const Eigen::Ref<const Eigen::Matrix3Xd>& p,
                 const Eigen::Ref<const Eigen::Matrix3Xd>& v, Eigen::Ref<Eigen::VectorXd>) const override {
    g_log.unary.push_back({in.member.id, p, v, {in.obstacles.begin(), in.obstacles.end()}, in.reference, in.horizon, in.u_g});
  }
  bool is_pairwise() const override { return pairwise_; }
  void add_pairwise(const Eigen::Ref<const Eigen::Matrix3Xd>& pa, const Eigen::Ref<const Eigen::Matrix3Xd>&,
                    const Eigen::Ref<const Eigen::Matrix3Xd>& pb, const Eigen::Ref<const Eigen::Matrix3Xd>&,
                    Eigen::Ref<Eigen::MatrixXd>) const override {
    g_log.pairs.push_back({pa, pb});
  }

 private:
  bool pairwise_;
};

// Builds `probe` energies itself and everything else through the registry.
class ProbeContext final : public HostBuildContext {
 public:
  ProbeContext() : HostBuildContext(testing::registry(), testing::default_scene()) {}
  Owned<Plugin> create_plugin(const PluginEntry& e) const override {
    if (e.type != "probe") return HostBuildContext::create_plugin(e);
    auto* p = new Probe(e.name == "pairwise_probe");
    p->set_identity("probe", e.name);
    return Owned<Plugin>(p, PluginDeleter{&destroy_plugin_object<Probe>, nullptr});
  }
};

// The controller of `yaml` with a probe appended to its energies.
Owned<Controller> with_probe(const std::string& yaml, bool pairwise = false) {
  const ConfigNode node = parse_yaml_string(yaml, "<test>");
  PluginEntry entry = validate_plugin(node, "controller", testing::registry(), "test");
  for (auto& [key, value] : entry.params.items)
    if (key == "energies") {
      PluginEntry probe;
      probe.kind = "energy";
      probe.type = "probe";
      probe.name = pairwise ? "pairwise_probe" : "probe";
      value.plugins.push_back(probe);
    }
  ProbeContext ctx;
  Owned<Plugin> p = ctx.create_plugin(entry);
  PluginDeleter d = p.get_deleter();
  return Owned<Controller>(static_cast<Controller*>(p.release()), std::move(d));
}

// ---- independent evaluation with the real plugins ----
struct Energies {
  std::vector<Owned<Energy>> list;
  explicit Energies(const std::vector<std::string>& yamls) {
    for (const auto& y : yamls) list.push_back(make<Energy>(y));
  }
  HeuristicSum heuristic(const Agent& a, std::span<const RobotState> nb, const ReferenceSample& ref) const {
    const HeuristicInput in{a, nb, ref, testing::default_scene().limits};
    HeuristicSum s;
    for (const auto& e : list) e->add_heuristic(in, s);
    return s;
  }
};

Eigen::Matrix3Xd candidates(const Sampler& s, const Vec3& u_g) {
  Eigen::Matrix3Xd out(3, s.capacity());
  return out.leftCols(s.sample(u_g, 0.4, out));
}

// Closed-form prediction without saturation (the test keeps |v| small).
void predict(const RobotState& x, const Eigen::Matrix3Xd& u, Eigen::Matrix3Xd& p, Eigen::Matrix3Xd& v) {
  p = (x.p + kH * x.v).replicate(1, u.cols()) + 0.5 * kH * kH * u;
  v = x.v.replicate(1, u.cols()) + kH * u;
  for (Eigen::Index k = 0; k < v.cols(); ++k) ASSERT_LT(v.col(k).norm(), 0.3);
}

int argmin(const Eigen::VectorXd& e, double* gap = nullptr) {
  int best = 0;
  for (int k = 1; k < e.size(); ++k)
    if (e[k] < e[best]) best = k;
  if (gap) {
    *gap = std::numeric_limits<double>::infinity();
    for (int k = 0; k < e.size(); ++k)
      if (k != best) *gap = std::min(*gap, e[k] - e[best]);
  }
  return best;
}

// Clearance of holding u for 0.5 s (10 plant steps) against constant-velocity
// predictions of the neighbours and obstacles, minus the safety distances.
double clearance(const Observation& obs, const Vec3& u) {
  const Limits lim = obs.limits;
  RobotState x = obs.clique[0].state;
  double c = std::numeric_limits<double>::infinity();
  for (int k = 1; k <= 10; ++k) {
    x = Plant(lim.u_max, lim.v_max).step(x, u, kDt).next;
    const double tau = k * kDt;
    for (size_t j = 1; j < obs.clique.size(); ++j)
      c = std::min(c, (x.p - obs.clique[j].state.p - tau * obs.clique[j].state.v).norm() - 2 * lim.radius);
    for (const BetaPoint& b : obs.clique[0].obstacles)
      c = std::min(c, b.dynamic ? (x.p - b.p - tau * b.v).norm() - lim.radius - b.radius : (x.p - b.p).norm() - lim.radius);
  }
  return c;
}

const char* kGoal = "energies: [{type: goal_position}, {type: goal_velocity}]";
const char* kAll =
    "energies: [{type: inter_robot}, {type: obstacle_repulsion}, {type: obstacle_direction}, "
    "{type: goal_position}, {type: goal_velocity}]";
std::string controller(const std::string& sampler, const std::string& energies, const std::string& extra = "") {
  return "{type: grf_predictive, sampler: " + sampler + ", " + energies + (extra.empty() ? "" : ", " + extra) + "}";
}

// ---- tests ----

TEST(GrfPredictive, OneRobotWithGoalTermsPicksTheUnaryMinimiser) {
  for (const char* sampler : {"{type: uniform}", "{type: heuristic_cone}", "{type: heuristic_cone, frame: heuristic}"}) {
    Snapshot s;
    s.reference = testing::LineReference(Vec3(1.3, 0.4, 1.25), Vec3(0.1, 0.05, 0.0));
    s.add(Vec3(1.0, 0.0, 1.0), Vec3(0.05, 0.02, -0.01));
    const Observation obs = s.observation();
    auto ctrl = make<Controller>(controller(sampler, kGoal));
    ControlReport rep;
    const Vec3 u = ctrl->compute(obs, rep);

    const Energies en({"{type: goal_position}", "{type: goal_velocity}"});
    const HeuristicSum hs = en.heuristic(s.agents[0], {}, s.reference.sample(s.t));
    auto smp = make<Sampler>(sampler);
    const Eigen::Matrix3Xd cand = candidates(*smp, hs.total);
    Eigen::Matrix3Xd p, v;
    predict(s.agents[0].state, cand, p, v);
    const UnaryInput in{s.agents[0], {}, s.reference.sample(s.t + kH), kH, hs.total, hs.avoidance, obs.limits};
    Eigen::VectorXd phi = Eigen::VectorXd::Zero(cand.cols());
    for (const auto& e : en.list) e->add_unary(in, p, v, phi);
    double gap = 0;
    const int best = argmin(phi, &gap);
    ASSERT_GT(gap, 1e-9) << "the minimiser must be unique for this check";
    EXPECT_LT((u - cand.col(best)).norm(), 1e-15) << sampler << ": got " << u.transpose() << ", expected "
                                                  << cand.col(best).transpose();
    EXPECT_EQ(rep.candidates, cand.cols());
    EXPECT_EQ(rep.energy_evaluations, cand.cols());  // unary entries only
    EXPECT_EQ(rep.iterations, 2);  // one sweep gives the softmax, the second confirms it
  }
}

TEST(GrfPredictive, PredictionEqualsThreePlantStepsWithTheInputHeld) {
  auto ctrl = with_probe(controller("{type: uniform}", "energies: [{type: goal_position}]", "horizon: 0.15"));
  Snapshot s;
  s.add(Vec3(0.5, -0.2, 1.1), Vec3(0.1, -0.05, 0.02), Vec3::Zero(),
        {static_point(Vec3(0.7, -0.2, 1.1)), sphere(Vec3(0.2, 0.1, 1.0), 0.12, Vec3(0.1, -0.2, 0.05))});
  const Observation obs = s.observation();
  g_log.clear();
  ControlReport rep;
  ctrl->compute(obs, rep);
  ASSERT_EQ(g_log.unary.size(), 1u);
  const ProbeLog::Unary& rec = g_log.unary[0];
  auto smp = make<Sampler>("{type: uniform}");
  const Eigen::Matrix3Xd cand = candidates(*smp, Vec3::Zero());
  ASSERT_EQ(rec.p.cols(), cand.cols());
  const Limits lim = obs.limits;
  for (Eigen::Index m = 0; m < cand.cols(); ++m) {
    RobotState x = s.agents[0].state;
    for (int k = 0; k < 3; ++k) {  // H = 3 dt, input held
      const PlantStep st = Plant(lim.u_max, lim.v_max).step(x, cand.col(m), kDt);
      ASSERT_LT((st.u_applied - cand.col(m)).norm(), 1e-12) << "no saturation in this check";
      x = st.next;
    }
    EXPECT_LT((rec.p.col(m) - x.p).norm(), 1e-14) << m;
    EXPECT_LT((rec.v.col(m) - x.v).norm(), 1e-14) << m;
  }
  // The energies see t + H: the reference there, dynamic obstacles moved by H v, static ones unchanged.
  EXPECT_EQ(rec.horizon, kH);
  EXPECT_LT((rec.reference.p - s.reference.sample(s.t + kH).p).norm(), 1e-15);
  ASSERT_EQ(rec.obstacles.size(), 2u);
  EXPECT_EQ(rec.obstacles[0].p, Vec3(0.7, -0.2, 1.1));
  EXPECT_LT((rec.obstacles[1].p - (Vec3(0.2, 0.1, 1.0) + kH * Vec3(0.1, -0.2, 0.05))).norm(), 1e-15);
  EXPECT_EQ(rec.obstacles[1].v, Vec3(0.1, -0.2, 0.05));
  EXPECT_TRUE(rec.obstacles[1].dynamic);
  // u_g handed to the energies is the heuristic at t.
  const Energies en({"{type: goal_position}"});
  const HeuristicSum hs = en.heuristic(s.agents[0], {}, s.reference.sample(s.t));
  EXPECT_LT((rec.u_g - hs.total).norm(), 1e-15);
  ASSERT_EQ(g_log.heuristic.size(), 1u);
  EXPECT_LT((g_log.heuristic[0].reference.p - s.reference.sample(s.t).p).norm(), 1e-15);
}

TEST(GrfPredictive, PredictedVelocityIsSaturatedLikeThePlant) {
  auto ctrl = with_probe(controller("{type: uniform}", kGoal));
  Snapshot s;
  s.add(Vec3(0.0, 0.0, 1.0), Vec3(0.28, 0.0, 0.0));
  const Observation obs = s.observation();
  g_log.clear();
  ControlReport rep;
  ctrl->compute(obs, rep);
  ASSERT_EQ(g_log.unary.size(), 1u);
  const auto& rec = g_log.unary[0];
  const Eigen::Matrix3Xd cand = candidates(*make<Sampler>("{type: uniform}"), Vec3::Zero());
  int saturated = 0;
  for (Eigen::Index m = 0; m < cand.cols(); ++m) {
    const PlantStep st = Plant(0.4, 0.3).step(s.agents[0].state, cand.col(m), kH);  // one step of length H
    EXPECT_LE(rec.v.col(m).norm(), 0.3 + 1e-15);
    EXPECT_LT((rec.v.col(m) - st.next.v).norm(), 1e-15) << m;
    EXPECT_LT((rec.p.col(m) - st.next.p).norm(), 1e-15) << m;
    saturated += (st.u_applied - cand.col(m)).norm() > 1e-9 ? 1 : 0;
  }
  EXPECT_GT(saturated, 10);
}

TEST(GrfPredictive, CliqueNeighboursAndPairsFollowTheSensingRadius) {
  auto ctrl = with_probe(controller("{type: uniform}", "energies: [{type: inter_robot}, {type: goal_position}]"), true);
  // Members 1 and 2 both see robot 0 (0.4 m < r_s = 0.4631) but not each other (0.8 m).
  Snapshot s;
  s.add(Vec3(0.0, 0.0, 1.0), Vec3(0.1, 0.0, 0.0));
  s.add(Vec3(0.4, 0.0, 1.0), Vec3(0.1, 0.05, 0.0));
  s.add(Vec3(-0.4, 0.0, 1.0), Vec3(0.05, 0.0, 0.0));
  Observation obs = s.observation();
  g_log.clear();
  ControlReport rep;
  ctrl->compute(obs, rep);
  ASSERT_EQ(g_log.heuristic.size(), 3u);
  EXPECT_EQ(g_log.heuristic[0].id, 10);
  EXPECT_EQ(g_log.heuristic[0].neighbours.size(), 2u);
  ASSERT_EQ(g_log.heuristic[1].neighbours.size(), 1u);
  EXPECT_EQ(g_log.heuristic[1].neighbours[0].p, s.agents[0].state.p);
  ASSERT_EQ(g_log.heuristic[2].neighbours.size(), 1u);
  EXPECT_EQ(g_log.heuristic[2].neighbours[0].p, s.agents[0].state.p);
  EXPECT_EQ(g_log.unary.size(), 3u);
  ASSERT_EQ(g_log.pairs.size(), 2u);  // (0, 1) and (0, 2), not (1, 2)
  const int64_t n = 124;
  EXPECT_EQ(rep.candidates, 3 * n);
  EXPECT_EQ(rep.energy_evaluations, 3 * n + 2 * n * n);
  EXPECT_GE(rep.iterations, 2);
  // Pairs get the members' predicted states: rows of a = member 0's block, b = the other's.
  EXPECT_EQ(g_log.pairs[0].pa, g_log.unary[0].p);
  EXPECT_EQ(g_log.pairs[0].pb, g_log.unary[1].p);
  EXPECT_EQ(g_log.pairs[1].pb, g_log.unary[2].p);

  // Move member 2 within r_s of both: three pairs, two neighbours each.
  s.agents[2].state.p = Vec3(0.2, 0.35, 1.0);
  obs = s.observation();
  g_log.clear();
  ctrl->compute(obs, rep);
  EXPECT_EQ(g_log.pairs.size(), 3u);
  for (const auto& h : g_log.heuristic) EXPECT_EQ(h.neighbours.size(), 2u);
  EXPECT_EQ(rep.energy_evaluations, 3 * n + 3 * n * n);
}

TEST(GrfPredictive, CurrentInputNeighboursArePointMasses) {
  const std::string energies = "energies: [{type: inter_robot}, {type: goal_position}, {type: goal_velocity}]";
  auto ctrl = with_probe(controller("{type: heuristic_cone}", energies, "neighbor_model: current_input"));
  Snapshot s;
  // Nothing symmetric about a plane, so the minimiser is unique.
  s.reference = testing::LineReference(Vec3(1.0, 0.2, 1.1), Vec3(0.15, 0.0, 0.01));
  s.add(Vec3(0.0, 0.0, 1.0), Vec3(0.1, 0.0, 0.02));
  s.add(Vec3(0.3, 0.1, 1.0), Vec3(0.05, 0.1, 0.0), Vec3(0.0, 0.3, 0.0));
  const Observation obs = s.observation();
  g_log.clear();
  ControlReport rep;
  const Vec3 u = ctrl->compute(obs, rep);
  ASSERT_EQ(g_log.unary.size(), 2u);
  // The neighbour is one candidate: its last input held for H.
  ASSERT_EQ(g_log.unary[1].p.cols(), 1);
  const PlantStep held = Plant(0.4, 0.3).step(s.agents[1].state, s.agents[1].u_prev, kH);
  EXPECT_LT((g_log.unary[1].p.col(0) - held.next.p).norm(), 1e-15);
  EXPECT_LT((g_log.unary[1].v.col(0) - held.next.v).norm(), 1e-15);
  const int64_t n0 = g_log.unary[0].p.cols();
  EXPECT_EQ(rep.candidates, n0 + 1);
  EXPECT_EQ(rep.energy_evaluations, n0 + 1 + n0);
  EXPECT_EQ(rep.iterations, 2);

  // q_0 is one softmax of phi_0 + Psi_01[:, 0]: its argmax is the minimiser of that sum.
  const Energies en({"{type: inter_robot}", "{type: goal_position}", "{type: goal_velocity}"});
  const RobotState nb[1] = {s.agents[1].state};
  const HeuristicSum hs = en.heuristic(s.agents[0], nb, s.reference.sample(s.t));
  const Eigen::Matrix3Xd cand = candidates(*make<Sampler>("{type: heuristic_cone}"), hs.total);
  ASSERT_EQ(cand.cols(), n0);
  Eigen::Matrix3Xd p0, v0;
  predict(s.agents[0].state, cand, p0, v0);
  const UnaryInput in{s.agents[0], {}, s.reference.sample(s.t + kH), kH, hs.total, hs.avoidance, obs.limits};
  Eigen::VectorXd total = Eigen::VectorXd::Zero(n0);
  for (const auto& e : en.list) e->add_unary(in, p0, v0, total);
  Eigen::MatrixXd psi = Eigen::MatrixXd::Zero(n0, 1);
  const Eigen::Matrix3Xd p1 = held.next.p, v1 = held.next.v;
  for (const auto& e : en.list)
    if (e->is_pairwise()) e->add_pairwise(p0, v0, p1, v1, psi);
  ASSERT_GT(psi.cwiseAbs().maxCoeff(), 0.0);  // the coupling matters
  total += psi.col(0);
  double gap = 0;
  const int best = argmin(total, &gap);
  ASSERT_GT(gap, 1e-9);
  EXPECT_LT((u - cand.col(best)).norm(), 1e-15);

  // full_set: the neighbour gets its own candidate set.
  auto full = with_probe(controller("{type: heuristic_cone}", energies));
  g_log.clear();
  full->compute(obs, rep);
  ASSERT_EQ(g_log.unary.size(), 2u);
  EXPECT_GT(g_log.unary[1].p.cols(), 1);
  EXPECT_EQ(rep.candidates, g_log.unary[0].p.cols() + g_log.unary[1].p.cols());
}

// Robot 0 moves along +x at 0.2 m/s, its reference is at rest 1 m along +y:
// u_g = -k'_rv v - k_rp e^1 (0, -1, 0) points nearly along +y, so the cone's
// candidates (within 36 deg of u_g) can slow it only partly. With
// braking_candidate, -u_max v/|v| = (-0.4, 0, 0) joins its set (and not the
// set of robot 1, at rest) and wins: psi_rv of its predicted speed 0.2 - 0.06
// = 0.14 m/s is 15 (e^0.14 - 1) = 2.254, the best cone candidate's (0.4 at
// 36 deg from +y: speed 0.172 m/s) 2.81, while psi_rp differs by < 0.1.
TEST(GrfPredictive, BrakingCandidateJoinsTheSetOfEveryMovingMember) {
  Snapshot s;
  s.reference = testing::LineReference(Vec3(0.0, 1.0, 1.0), Vec3::Zero());
  s.add(Vec3(0.0, 0.0, 1.0), Vec3(0.2, 0.0, 0.0));
  s.add(Vec3(0.0, 0.3, 1.0), Vec3::Zero());
  const Observation obs = s.observation();
  const std::string cone = "{type: heuristic_cone}";
  auto plain = with_probe(controller(cone, kGoal));
  auto braking = with_probe(controller(cone, kGoal, "braking_candidate: true"));
  ControlReport r0, r1;
  g_log.clear();
  const Vec3 u0 = plain->compute(obs, r0);
  ASSERT_EQ(g_log.unary.size(), 2u);
  const Eigen::Index n0 = g_log.unary[0].v.cols(), n1 = g_log.unary[1].v.cols();
  g_log.clear();
  const Vec3 u1 = braking->compute(obs, r1);
  ASSERT_EQ(g_log.unary.size(), 2u);
  ASSERT_EQ(g_log.unary[0].id, 10);
  // One more candidate for the moving robot, none for the one at rest.
  EXPECT_EQ(g_log.unary[0].v.cols(), n0 + 1);
  EXPECT_EQ(g_log.unary[1].v.cols(), n1);
  EXPECT_EQ(r1.candidates, r0.candidates + 1);
  // The extra column is full braking held for H: v = 0.2 - 0.15 * 0.4 = 0.14 along +x, p = 0.2 H - 0.2 H^2 / 2.
  const Eigen::Index last = n0;
  EXPECT_NEAR((g_log.unary[0].v.col(last) - Vec3(0.14, 0.0, 0.0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((g_log.unary[0].p.col(last) - Vec3(0.2 * kH - 0.2 * kH * kH, 0.0, 1.0)).norm(), 0.0, 1e-15);
  EXPECT_GT(u0.y(), 0.1) << "without it a cone control is chosen: " << u0.transpose();
  EXPECT_LT((u1 - Vec3(-0.4, 0.0, 0.0)).norm(), 1e-15) << u1.transpose();
  // Off by default, validated like every boolean.
  EXPECT_THROW(make<Controller>(controller(cone, kGoal, "braking_candidate: 3")), std::exception);
}

TEST(GrfPredictive, SafetyFilterDropsCandidatesHeadingIntoACloseObstacle) {
  struct Case {
    const char* what;
    BetaPoint obstacle;
    Vec3 v;
  };
  const Case cases[] = {{"static", static_point(Vec3(0.25, 0.0, 1.0)), Vec3(0.2, 0.0, 0.0)},
                        {"dynamic", sphere(Vec3(0.5, 0.0, 1.0), 0.12, Vec3(-0.3, 0.0, 0.0)), Vec3(0.1, 0.0, 0.0)}};
  for (const Case& c : cases) {
    Snapshot s;
    s.reference = testing::LineReference(Vec3(3.0, 0.0, 1.0), Vec3(0.2, 0.0, 0.0));
    s.add(Vec3(0.0, 0.0, 1.0), c.v, Vec3::Zero(), {c.obstacle});
    const Observation obs = s.observation();
    auto plain = make<Controller>(controller("{type: uniform}", kGoal));
    auto safe = make<Controller>(controller("{type: uniform}", kGoal, "safety_filter: {enabled: true}"));
    ControlReport r0, r1;
    const Vec3 u0 = plain->compute(obs, r0);
    const Vec3 u1 = safe->compute(obs, r1);
    // Without the filter the goal terms head into the obstacle; with it the path keeps the margin.
    EXPECT_LT(clearance(obs, u0), 0.03) << c.what;
    EXPECT_GE(clearance(obs, u1), 0.03) << c.what;
    // Exactly the candidates with clearance >= margin are kept.
    const Eigen::Matrix3Xd cand = candidates(*make<Sampler>("{type: uniform}"), Vec3::Zero());
    int kept = 0;
    for (Eigen::Index m = 0; m < cand.cols(); ++m) kept += clearance(obs, cand.col(m)) >= 0.03 ? 1 : 0;
    EXPECT_GT(kept, 0) << c.what;
    EXPECT_LT(kept, cand.cols()) << c.what;
    EXPECT_EQ(r1.candidates, kept) << c.what;
    EXPECT_EQ(r0.candidates, cand.cols());
  }
}

TEST(GrfPredictive, SafetyFilterAlsoWatchesNeighbours) {
  Snapshot s;
  s.add(Vec3(0.0, 0.0, 1.0), Vec3(0.2, 0.0, 0.0));
  s.add(Vec3(0.4, 0.0, 1.0), Vec3(-0.1, 0.0, 0.0));  // a clique neighbour closing head-on
  const Observation obs = s.observation();
  auto safe = make<Controller>(controller("{type: uniform}", kGoal, "safety_filter: {enabled: true}"));
  ControlReport rep;
  const Vec3 u = safe->compute(obs, rep);
  EXPECT_GE(clearance(obs, u), 0.03);
  const Eigen::Matrix3Xd cand = candidates(*make<Sampler>("{type: uniform}"), Vec3::Zero());
  int kept = 0;
  for (Eigen::Index m = 0; m < cand.cols(); ++m) kept += clearance(obs, cand.col(m)) >= 0.03 ? 1 : 0;
  ASSERT_GT(kept, 0);
  EXPECT_LT(kept, cand.cols());
  // Robot 0's survivors plus the neighbour's full set.
  EXPECT_EQ(rep.candidates, kept + cand.cols());
}

TEST(GrfPredictive, SafetyFilterKeepsTheLargestClearanceWhenNoneSurvives) {
  Snapshot s;
  s.add(Vec3(0.0, 0.0, 1.0), Vec3::Zero(), Vec3::Zero(), {static_point(Vec3(0.14, 0.0, 1.0))});
  const Observation obs = s.observation();
  auto safe = make<Controller>(controller("{type: uniform}", kGoal, "safety_filter: {enabled: true}"));
  ControlReport rep;
  const Vec3 u = safe->compute(obs, rep);
  EXPECT_EQ(rep.candidates, 1);
  EXPECT_LT((u - Vec3(-0.4, 0.0, 0.0)).norm(), 1e-12) << u.transpose();  // straight away, full magnitude
}

// Heading at a close static point with the goal straight ahead: u_g points at
// the point, so no candidate of the heuristic cone (36 degrees around u_g)
// keeps the margin, while braking and sideways controls of the full grid do.
TEST(GrfPredictive, SafetyFilterFallbackWhenNoConeCandidatePasses) {
  Snapshot s;
  s.reference = testing::LineReference(Vec3(3.0, 0.0, 1.0), Vec3(0.2, 0.0, 0.0));
  s.add(Vec3(0.0, 0.0, 1.0), Vec3(0.2, 0.0, 0.0), Vec3::Zero(), {static_point(Vec3(0.25, 0.0, 1.0))});
  const Observation obs = s.observation();
  const Energies en({"{type: goal_position}", "{type: goal_velocity}"});
  const HeuristicSum hs = en.heuristic(s.agents[0], {}, s.reference.sample(s.t));
  const Eigen::Matrix3Xd cone = candidates(*make<Sampler>("{type: heuristic_cone}"), hs.total);
  const Eigen::Matrix3Xd grid = candidates(*make<Sampler>("{type: uniform}"), Vec3::Zero());
  int grid_pass = 0;
  for (Eigen::Index m = 0; m < cone.cols(); ++m) ASSERT_LT(clearance(obs, cone.col(m)), 0.03) << m;
  for (Eigen::Index m = 0; m < grid.cols(); ++m) grid_pass += clearance(obs, grid.col(m)) >= 0.03 ? 1 : 0;
  ASSERT_GT(grid_pass, 0);
  auto run = [&](const std::string& filter, ControlReport& rep) {
    return make<Controller>(controller("{type: heuristic_cone}", kGoal, "safety_filter: " + filter))->compute(obs, rep);
  };
  auto is_cone_candidate = [&](const Vec3& u) {
    for (Eigen::Index m = 0; m < cone.cols(); ++m)
      if ((cone.col(m) - u).norm() < 1e-12) return true;
    return false;
  };
  ControlReport r_def, r_best, r_uni, r_brk;
  // Default (docs/algorithm.md) = best_sampled: the cone's candidate of largest clearance, still too close.
  const Vec3 u_def = run("{enabled: true}", r_def);
  const Vec3 u_best = run("{enabled: true, fallback: best_sampled}", r_best);
  EXPECT_EQ(u_def, u_best);
  EXPECT_EQ(r_best.candidates, 1);
  EXPECT_TRUE(is_cone_candidate(u_best)) << u_best.transpose();
  EXPECT_LT(clearance(obs, u_best), 0.03);
  // uniform: the passing candidates of the full grid go to the mean field.
  const Vec3 u_uni = run("{enabled: true, fallback: uniform}", r_uni);
  EXPECT_EQ(r_uni.candidates, grid_pass);
  EXPECT_GE(clearance(obs, u_uni), 0.03) << u_uni.transpose();
  EXPECT_FALSE(is_cone_candidate(u_uni));
  // braking: full braking passes here and is kept alone.
  const Vec3 u_brk = run("{enabled: true, fallback: braking}", r_brk);
  EXPECT_EQ(r_brk.candidates, 1);
  EXPECT_LT((u_brk - Vec3(-0.4, 0.0, 0.0)).norm(), 1e-12) << u_brk.transpose();
  EXPECT_GE(clearance(obs, u_brk), 0.03);
  // The fallbacks work in the workspace: no allocation once it is sized.
  if (gibbsflock::testing::allocation_counting()) {
    for (const char* f : {"{enabled: true, fallback: uniform}", "{enabled: true, fallback: braking}"}) {
      auto c = make<Controller>(controller("{type: heuristic_cone}", kGoal, std::string("safety_filter: ") + f));
      ControlReport r;
      const Vec3 first = c->compute(obs, r);
      const gibbsflock::testing::AllocationScope scope;
      const Vec3 again = c->compute(obs, r);
      const long n = scope.count();
      EXPECT_EQ(n, 0) << f;
      EXPECT_EQ(first, again) << f;
    }
  }
}

// Nothing passes anywhere (at rest, 2 cm from a static point): uniform keeps the
// grid's candidate of largest clearance (straight away), which the cone around the
// goal direction does not contain; braking has nothing to add at rest.
TEST(GrfPredictive, SafetyFilterFallbackWhenNothingPasses) {
  Snapshot s;
  s.add(Vec3(0.0, 0.0, 1.0), Vec3::Zero(), Vec3::Zero(), {static_point(Vec3(0.14, 0.0, 1.0))});
  const Observation obs = s.observation();
  auto run = [&](const std::string& filter, ControlReport& rep) {
    return make<Controller>(controller("{type: heuristic_cone}", kGoal, "safety_filter: " + filter))->compute(obs, rep);
  };
  ControlReport r_best, r_uni, r_brk;
  const Vec3 u_best = run("{enabled: true}", r_best);
  const Vec3 u_uni = run("{enabled: true, fallback: uniform}", r_uni);
  const Vec3 u_brk = run("{enabled: true, fallback: braking}", r_brk);
  EXPECT_EQ(r_best.candidates, 1);
  EXPECT_EQ(r_uni.candidates, 1);
  EXPECT_EQ(r_brk.candidates, 1);
  EXPECT_GT(u_best.x(), 0.0) << u_best.transpose();  // within 36 degrees of the goal direction (+x)
  EXPECT_LT((u_uni - Vec3(-0.4, 0.0, 0.0)).norm(), 1e-12) << u_uni.transpose();
  EXPECT_EQ(u_brk, u_best);
  EXPECT_GT(clearance(obs, u_uni), clearance(obs, u_best));
}

TEST(GrfPredictive, DeterministicAndWorkspaceReuse) {
  Snapshot a;
  a.add(Vec3(1.0, 0.0, 1.0), Vec3(0.15, 0.02, 0.0), Vec3(0.1, 0.0, 0.0),
        {static_point(Vec3(1.2, 0.35, 1.0)), sphere(Vec3(1.5, -0.1, 1.0), 0.12, Vec3(-0.2, 0.0, 0.0))});
  a.add(Vec3(1.3, 0.2, 1.05), Vec3(0.12, 0.0, 0.01), Vec3(0.0, 0.2, 0.0), {static_point(Vec3(1.3, 0.4, 1.0))});
  a.add(Vec3(0.8, -0.3, 0.95), Vec3(0.1, 0.05, 0.0), Vec3(0.2, 0.0, 0.0));
  a.add(Vec3(1.1, 0.35, 1.0), Vec3(0.13, -0.03, 0.0), Vec3::Zero(), {static_point(Vec3(1.1, 0.5, 1.0))});
  Snapshot b = a;  // a larger clique with more obstacles, to grow the workspace
  b.add(Vec3(0.7, 0.1, 1.2), Vec3(0.1, 0.0, 0.0));
  b.add(Vec3(1.0, -0.35, 1.1), Vec3(0.1, 0.1, 0.0), Vec3::Zero(),
        {static_point(Vec3(1.0, -0.5, 1.1)), static_point(Vec3(0.9, -0.5, 1.1)), sphere(Vec3(1.2, -0.6, 1.0), 0.12, Vec3(0, 0.1, 0))});
  for (const char* model : {"full_set", "current_input"}) {
    const std::string yaml = controller("{type: heuristic_cone}", kAll, std::string("neighbor_model: ") + model);
    auto c1 = make<Controller>(yaml);
    auto c2 = make<Controller>(yaml);
    const Observation oa = a.observation(), ob = b.observation();
    ControlReport r1, r2, r3, r4;
    const Vec3 u1 = c1->compute(oa, r1);
    const Vec3 u2 = c1->compute(oa, r2);
    c1->compute(ob, r3);
    const Vec3 u3 = c1->compute(oa, r4);
    ControlReport r5;
    const Vec3 u4 = c2->compute(oa, r5);
    EXPECT_EQ(u1, u2) << model;
    EXPECT_EQ(u1, u3) << model;
    EXPECT_EQ(u1, u4) << model;
    for (const ControlReport* r : {&r2, &r4, &r5}) {
      EXPECT_EQ(r->candidates, r1.candidates);
      EXPECT_EQ(r->iterations, r1.iterations);
      EXPECT_EQ(r->energy_evaluations, r1.energy_evaluations);
    }
    EXPECT_GT(r3.candidates, r1.candidates);
    EXPECT_GT(u1.norm(), 0.0);
  }
}

TEST(GrfPredictive, NoAllocationInSteadyState) {
  if (!gibbsflock::testing::allocation_counting()) GTEST_SKIP() << "allocation counting is off under AddressSanitizer";
  ASSERT_GE(gibbsflock::testing::allocation_self_check(), 4);
  Snapshot a;
  a.add(Vec3(1.0, 0.0, 1.0), Vec3(0.15, 0.02, 0.0), Vec3(0.1, 0.0, 0.0),
        {static_point(Vec3(1.2, 0.35, 1.0)), sphere(Vec3(1.5, -0.1, 1.0), 0.12, Vec3(-0.2, 0.0, 0.0))});
  a.add(Vec3(1.3, 0.2, 1.05), Vec3(0.12, 0.0, 0.01), Vec3(0.0, 0.2, 0.0), {static_point(Vec3(1.3, 0.4, 1.0))});
  a.add(Vec3(0.8, -0.3, 0.95), Vec3(0.1, 0.05, 0.0));
  Snapshot b = a;
  b.add(Vec3(0.7, 0.1, 1.2), Vec3(0.1, 0.0, 0.0));
  for (const char* extra : {"safety_filter: {enabled: true}", "safety_filter: {enabled: true, fallback: uniform}",
                            "safety_filter: {enabled: true, fallback: braking}", "neighbor_model: current_input",
                            "horizon: 0.15"}) {
    auto c = make<Controller>(controller("{type: heuristic_cone}", kAll, extra));
    const Observation oa = a.observation(), ob = b.observation();
    ControlReport r;
    c->compute(ob, r);  // first use sizes the workspace
    c->compute(oa, r);
    long allocations = 0;
    {
      const gibbsflock::testing::AllocationScope scope;
      for (int k = 0; k < 3; ++k) {
        c->compute(oa, r);
        c->compute(ob, r);
      }
      allocations = scope.count();
    }
    EXPECT_EQ(allocations, 0) << extra;
  }
}

TEST(GrfPredictive, FirstCallDoesNotAllocateWithinTheSceneBounds) {
  // configure() sizes everything from SceneInfo (group size, obstacle bound,
  // threads), so even the first call of a scratch allocates nothing: with
  // threads, a scratch may first be used long after the first step.
  if (!gibbsflock::testing::allocation_counting()) GTEST_SKIP() << "allocation counting is off under AddressSanitizer";
  SceneInfo scene = testing::default_scene();
  scene.group_count = 4;
  scene.max_obstacle_points = 2;
  scene.threads = 1;
  Snapshot a;
  a.add(Vec3(1.0, 0.0, 1.0), Vec3(0.15, 0.02, 0.0), Vec3(0.1, 0.0, 0.0),
        {static_point(Vec3(1.2, 0.35, 1.0)), sphere(Vec3(1.5, -0.1, 1.0), 0.12, Vec3(-0.2, 0.0, 0.0))});
  a.add(Vec3(1.3, 0.2, 1.05), Vec3(0.12, 0.0, 0.01), Vec3(0.0, 0.2, 0.0), {static_point(Vec3(1.3, 0.4, 1.0))});
  a.add(Vec3(0.8, -0.3, 0.95), Vec3(0.1, 0.05, 0.0));
  a.add(Vec3(0.7, 0.1, 1.2), Vec3(0.1, 0.0, 0.0));
  for (const char* sampler : {"{type: heuristic_cone}", "{type: uniform}"}) {
    for (const char* extra : {"safety_filter: {enabled: true, fallback: braking}", "neighbor_model: current_input"}) {
      auto c = make<Controller>(controller(sampler, kAll, extra), scene);
      const Observation o = a.observation();
      ControlReport r;
      long allocations = 0;
      {
        const gibbsflock::testing::AllocationScope scope;
        c->compute(o, r);
        allocations = scope.count();
      }
      EXPECT_EQ(allocations, 0) << sampler << " " << extra;
    }
  }
}

// inference.memory_mib bounds a call's pair matrices and candidate buffers:
// the largest possible pair and the configure-time scratch when configured,
// the clique's actual pairs within r_s and candidates per call.
TEST(GrfPredictive, MemoryLimitIsCheckedAtConfigurationAndPerClique) {
  auto message = [](const std::string& yaml) -> std::string {
    try {
      make<Controller>(yaml);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  };
  const char* kPairwise = "energies: [{type: inter_robot}, {type: goal_position}]";
  // 124 candidates: one pair is 124 * 124 * 8 B = 0.1173 MiB; the scratch of
  // a one-member clique (group size unknown: two blocks with robot i's
  // filtered one) 124 * (2 * 12 + 17) * 8 B = 0.0388 MiB.
  const std::string one_pair = message(controller("{type: uniform}", kPairwise, "inference: {memory_mib: 0.14}"));
  EXPECT_NE(one_pair.find("test.sampler: the sampler offers up to 124 candidates per robot: one pair matrix of 124 x "
                          "124 doubles takes 0.11731 MiB and the candidate buffers for cliques of up to 1 member(s) "
                          "take 0.0387878 MiB, more than inference.memory_mib (0.14 MiB)"),
            std::string::npos)
      << one_pair;
  EXPECT_EQ(message(controller("{type: uniform}", kPairwise, "inference: {memory_mib: 0.16}")), "");
  // No pairwise energy, or neighbours holding their input: no 124 x 124 pair.
  EXPECT_EQ(message(controller("{type: uniform}", kGoal, "inference: {memory_mib: 0.04}")), "");
  EXPECT_EQ(message(controller("{type: uniform}", kPairwise, "neighbor_model: current_input, inference: {memory_mib: 0.04}")),
            "");
  // The largest grid the sampler accepts is refused by the default (it would
  // otherwise reserve gigabytes, then ask for petabytes at the first pair).
  const std::string grid = message(controller("{type: uniform, k_theta: 360, k_phi: 360, n_u: 100}", kGoal));
  EXPECT_NE(grid.find("offers up to 6444200 candidates"), std::string::npos) << grid;
  EXPECT_NE(grid.find("more than inference.memory_mib (1024 MiB)"), std::string::npos) << grid;

  // Per call, from the actual counts (a cone offers fewer than its
  // capacity): pair entries = evaluations - candidates, 12 doubles per
  // candidate and 17 per candidate of the capacity. Six members at the
  // vertices of an octahedron (0.28 or 0.4 m apart, all within r_s): 15
  // pairs, more than the one capacity x capacity pair configure allows for.
  Snapshot s;
  for (const Vec3& d : {Vec3(0.2, 0, 0), Vec3(-0.2, 0, 0), Vec3(0, 0.2, 0), Vec3(0, -0.2, 0), Vec3(0, 0, 0.2),
                        Vec3(0, 0, -0.2)})
    s.add(Vec3(0.0, 0.0, 1.0) + d, Vec3(0.1, 0.0, 0.0));
  const std::string cone = "{type: heuristic_cone, k_u: 0.5}";
  ControlReport rep;
  make<Controller>(controller(cone, kPairwise))->compute(s.observation(), rep);
  const int64_t capacity = make<Sampler>(cone)->capacity();
  ASSERT_LT(rep.candidates, 6 * capacity);
  const int64_t doubles = (rep.energy_evaluations - rep.candidates) + 12 * rep.candidates + 17 * capacity;
  ASSERT_GT(doubles, capacity * capacity + 41 * capacity);  // so that configure accepts the limit below
  const double exact = static_cast<double>(doubles) * 8.0 / (1024.0 * 1024.0);
  auto limited = [&](double mib) {
    char limit[64];
    std::snprintf(limit, sizeof limit, "inference: {memory_mib: %.17g}", mib);
    return make<Controller>(controller(cone, kPairwise, limit));
  };
  ControlReport at_rep;
  EXPECT_NO_THROW(limited(exact)->compute(s.observation(), at_rep));
  EXPECT_EQ(at_rep.energy_evaluations, rep.energy_evaluations);
  auto below = limited(std::nextafter(exact, 0.0));
  try {
    below->compute(s.observation(), rep);
    ADD_FAILURE() << "a clique needing " << exact << " MiB was accepted under less";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("the clique of 6 members (15 pairs within r_s) needs"), std::string::npos)
        << e.what();
  }
  // One member moved out of everyone's r_s: 5 pairs fewer, within the limit.
  s.agents[5].state.p = Vec3(0.0, 0.0, 0.2);
  EXPECT_NO_THROW(below->compute(s.observation(), rep));

  // Without pairs, the member blocks are checked as they come: 124 * (12 k +
  // 17) * 8 B passes 0.06 MiB for k = 3 (0.0502) and not for k = 4 (0.0615).
  auto blocks_only = make<Controller>(controller("{type: uniform}", kGoal, "inference: {memory_mib: 0.06}"));
  try {
    blocks_only->compute(s.observation(), rep);
    ADD_FAILURE() << "six member blocks of 124 candidates were accepted under 0.06 MiB";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("the clique of 6 members needs at least 0.0614929 MiB for its candidate buffers"),
              std::string::npos)
        << e.what();
  }
  s.agents.resize(3);
  s.obstacles.resize(3);
  EXPECT_NO_THROW(blocks_only->compute(s.observation(), rep));
}

TEST(GrfPredictive, EdgeCasesAndValidation) {
  auto c = make<Controller>(controller("{type: uniform}", kGoal));
  Observation empty;
  ControlReport rep;
  rep.candidates = 99;
  EXPECT_EQ(c->compute(empty, rep), Vec3::Zero());
  EXPECT_EQ(rep.candidates, 0);
  Snapshot s;
  s.add(Vec3(0, 0, 1), Vec3::Zero());
  Observation no_ref = s.observation();
  no_ref.reference = nullptr;
  EXPECT_THROW(c->compute(no_ref, rep), std::invalid_argument);
  // No energies at all: every candidate ties, the first one wins.
  auto none = make<Controller>("{type: grf_predictive, sampler: {type: uniform}}");
  EXPECT_EQ(none->compute(s.observation(), rep), Vec3(0.2, 0.0, 0.0));
  EXPECT_THROW(make<Controller>(controller("{type: uniform}", kGoal, "horizon: 0")), ConfigError);
  EXPECT_THROW(make<Controller>(controller("{type: uniform}", kGoal, "neighbor_model: bogus")), ConfigError);
  EXPECT_THROW(make<Controller>(controller("{type: uniform}", kGoal, "inference: {max_iterations: 0}")), ConfigError);
  EXPECT_THROW(make<Controller>(controller("{type: uniform}", kGoal, "safety_filter: {margin: -0.1}")), ConfigError);
  EXPECT_THROW(make<Controller>(controller("{type: uniform}", kGoal, "safety_filter: {fallback: bogus}")), ConfigError);
  EXPECT_THROW(make<Controller>(std::string("{type: grf_predictive, ") + kGoal + "}"), ConfigError);  // no sampler
  EXPECT_THROW(make<Controller>(controller("{type: goal_position}", kGoal)), ConfigError);  // not a sampler
}

}  // namespace
}  // namespace gibbsflock


namespace gibbsflock {
namespace {
// One plant model (plant.hpp): with H = dt and no filter, the candidate the
// controller chose was predicted to land exactly where the simulator's plant
// puts the robot, bit for bit, at every step of doors. A shadow controller of
// the same configuration, fed each robot's observation, logs its predictions.
TEST(GrfPredictive, PredictionAtHorizonDtIsTheSimulatorsNextStateBitForBit) {
  const std::string ctrl =
      "{type: grf_predictive, horizon: 0.05, safety_filter: {enabled: false},"
      " sampler: {type: heuristic_cone, k_theta: 12, k_phi: 12, n_u: 2, k_u: 0.2},"
      " energies: [{type: inter_robot, k_a: 12, k_t: 2, r_f: 0.421, k_av: 40},"
      " {type: obstacle_repulsion, k_or: 20, r_f: 0.421, k_n: 1.6},"
      " {type: obstacle_direction, k_od: 10, k_delta: 0.5, delta: 0.3, k_rho: 2, k_ob: 10},"
      " {type: goal_position, k_rp: 5, k_rv_prime: 0.1}, {type: goal_velocity, k_rv: 15}]}";
  SceneOptions o;
  o.overrides = {parse_override("groups.*.controller=" + ctrl)};
  const LoadedScene scene = load_scene(std::string(GIBBSFLOCK_SOURCE_DIR) + "/scenarios/doors.yaml", o, testing::registry());
  Simulation sim(scene, testing::registry(), 1);
  const int n = sim.robot_count();
  std::vector<Owned<Controller>> shadow;
  for (int i = 0; i < n; ++i) shadow.push_back(with_probe(ctrl));
  std::vector<Vec3> u(static_cast<size_t>(n));
  std::vector<std::vector<ProbeLog::Unary>> own(static_cast<size_t>(n));
  int64_t checked = 0;
  while (sim.step_index() < sim.total_steps()) {
    sim.sense();
    for (int i = 0; i < n; ++i) {
      g_log.clear();
      ControlReport rep;
      u[static_cast<size_t>(i)] = shadow[static_cast<size_t>(i)]->compute(sim.observation(i), rep);
      own[static_cast<size_t>(i)].clear();
      for (const auto& rec : g_log.unary)
        if (rec.id == i) own[static_cast<size_t>(i)].push_back(rec);
    }
    const std::vector<RobotState> before = sim.states();
    sim.step();
    for (int i = 0; i < n; ++i) {
      const size_t ui = static_cast<size_t>(i);
      ASSERT_EQ(sim.u_cmd()[ui], sim.scene().plant().saturate(u[ui])) << "the shadow flies as the robot, step " << sim.step_index();
      const RobotState& next = sim.states()[ui];
      bool found = false;
      for (const auto& rec : own[ui])
        for (Eigen::Index m = 0; m < rec.p.cols() && !found; ++m)
          found = rec.p.col(m) == next.p && rec.v.col(m) == next.v;
      ASSERT_TRUE(found) << "robot " << i << ", step " << sim.step_index() - 1 << ": no candidate predicted "
                         << next.p.transpose() << " from " << before[ui].p.transpose();
      ++checked;
    }
  }
  EXPECT_EQ(checked, sim.total_steps() * n);
}

}  // namespace
}  // namespace gibbsflock
