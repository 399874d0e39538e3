// run --check-plugins (plugin_checks.hpp): a sampler or an energy that is not a pure function of
// its inputs is a named fault of the run (exit 4); a pure one gives exactly what it gives unchecked.
#include <gtest/gtest.h>

#include "gibbsflock/plugin_checks.hpp"
#include "gibbsflock/run.hpp"
#include "gibbsflock/scene.hpp"
#include "support/plugin_test.hpp"

using namespace gibbsflock;
using gibbsflock::testing::make;
using gibbsflock::testing::registry;

namespace {
const std::string kTestPlugins = GIBBSFLOCK_TEST_EXTRA_PLUGIN_DIR;
const std::string kScenes = std::string(GIBBSFLOCK_SOURCE_DIR) + "/scenarios";

void load_test_plugin(const std::string& name) {
  registry().load_library(kTestPlugins + "/libgibbsflock_" + name + ".so");
}

template <class I>
Owned<I> checked(const std::string& yaml) {
  Owned<Plugin> p = checked_plugin(I::kKind, gibbsflock::testing::make_plugin(I::kKind, yaml));
  PluginDeleter d = p.get_deleter();
  return Owned<I>(static_cast<I*>(p.release()), std::move(d));
}

std::string fault_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const PluginContractFault& e) {
    return e.what();
  }
  return "";
}

// A scene of two robots whose grf_predictive draws from `sampler`.
std::string scene_with_sampler(const std::string& sampler) {
  return R"(name: checked
time: {dt: 0.05, duration: 1.0}
arena: {min: [0, -3, 0], max: [16, 3, 3]}
groups:
  - name: a
    count: 2
    start: [2, 0, 1.5]
    goal: [3, 0, 1.5]
    reference: {type: waypoints, speed: 0.2, points: [[2, 0, 1.5], [3, 0, 1.5]]}
    controller:
      type: grf_predictive
      horizon: 0.15
      sampler: )" + sampler + R"(
      energies:
        - {type: inter_robot}
        - {type: goal_velocity, k_rv: 15}
)";
}
}  // namespace

TEST(PluginChecks, ASamplerWithAMutableGeneratorIsANamedFault) {
  load_test_plugin("broken_sampler");
  const Owned<Sampler> s = checked<Sampler>("{type: broken_sampler, fault: nondeterministic}");
  Eigen::Matrix3Xd out(3, s->capacity());
  const std::string fault = fault_of([&] { s->sample(Vec3(0.1, 0, 0), 0.4, out); });
  EXPECT_NE(fault.find("sampler 'broken_sampler' (type broken_sampler) is not a pure function of its inputs: sample() "
                       "called twice with the same inputs gave different candidates"),
            std::string::npos)
      << fault;
  EXPECT_NE(fault.find("--check-plugins"), std::string::npos) << fault;
}

TEST(PluginChecks, APureSamplerGivesExactlyItsCandidates) {
  const std::string entry = "{type: heuristic_cone, k_theta: 6, k_phi: 6, n_u: 2, k_u: 0.2}";
  const Owned<Sampler> plain = make<Sampler>(entry), wrapped = checked<Sampler>(entry);
  ASSERT_EQ(wrapped->capacity(), plain->capacity());
  Eigen::Matrix3Xd a = Eigen::Matrix3Xd::Zero(3, plain->capacity()), b = a;
  for (const Vec3& u_g : {Vec3(0.3, 0.1, 0.0), Vec3(0, 0, 0), Vec3(-2, 1, 0.5)}) {
    const int n = plain->sample(u_g, 0.4, a);
    ASSERT_EQ(wrapped->sample(u_g, 0.4, b), n);
    EXPECT_EQ(a.leftCols(n), b.leftCols(n));
  }
  EXPECT_EQ(wrapped->type_name(), "heuristic_cone");  // the wrapper has the plugin's identity
}

TEST(PluginChecks, AnEnergyThatDriftsIsANamedFault) {
  load_test_plugin("broken_energy");
  const Owned<Energy> e = checked<Energy>("{type: broken_energy, fault: nondeterministic, name: drifting}");
  const Agent self = gibbsflock::testing::agent(0, Vec3(1, 0, 1), Vec3::Zero());
  const UnaryInput in{self, {}, ReferenceSample{}, 0.15, Vec3::Zero(), Vec3::Zero(), gibbsflock::testing::paper_limits()};
  Eigen::Matrix3Xd p = Eigen::Matrix3Xd::Ones(3, 4), v = Eigen::Matrix3Xd::Zero(3, 4);
  Eigen::VectorXd out = Eigen::VectorXd::Zero(4);
  const std::string fault = fault_of([&] { e->add_unary(in, p, v, out); });
  EXPECT_NE(fault.find("energy 'drifting' (type broken_energy) is not a pure function of its inputs: add_unary() "
                       "called twice with the same inputs gave different values (first at (0, 0))"),
            std::string::npos)
      << fault;
  HeuristicSum sum;  // its heuristic is pure: no fault
  EXPECT_EQ(fault_of([&] { e->add_heuristic(HeuristicInput{self, {}, ReferenceSample{}, in.limits}, sum); }), "");
}

// Checked, an energy still adds into the caller's buffers exactly what it adds unchecked.
TEST(PluginChecks, APureEnergyAddsExactlyItsValues) {
  const std::string entry = "{type: inter_robot, k_a: 12, k_t: 2, r_f: 0.421, k_av: 40}";
  const Owned<Energy> plain = make<Energy>(entry), wrapped = checked<Energy>(entry);
  ASSERT_TRUE(wrapped->is_pairwise());
  Eigen::Matrix3Xd pa(3, 3), va = Eigen::Matrix3Xd::Zero(3, 3), pb(3, 2), vb = Eigen::Matrix3Xd::Zero(3, 2);
  pa << 0, 0.1, 0.3, 0, 0, 0.1, 1, 1, 1;
  pb << 0.4, 0.2, 0, 0.1, 1, 1.1;
  Eigen::MatrixXd m1 = Eigen::MatrixXd::Constant(3, 2, 0.5), m2 = m1;
  plain->add_pairwise(pa, va, pb, vb, m1);
  wrapped->add_pairwise(pa, va, pb, vb, m2);
  EXPECT_EQ(m1, m2);
  EXPECT_NE(m1, Eigen::MatrixXd::Constant(3, 2, 0.5));  // it did add something
}

TEST(PluginChecks, ARunWithAnImpureSamplerFailsOnlyWhenChecked) {
  const std::string sampler =
      "{type: broken_sampler, fault: nondeterministic, library: " + kTestPlugins + "/libgibbsflock_broken_sampler.so}";
  const LoadedScene s = load_scene_text(scene_with_sampler(sampler), "scene.yaml", kScenes, {}, registry());
  RunOptions plain;
  EXPECT_NO_THROW(run_scene(s, registry(), plain));  // unchecked, the mistake goes unnoticed
  RunOptions check;
  check.check_plugins = true;
  try {
    run_scene(s, registry(), check);
    FAIL() << "the impure sampler went unnoticed";
  } catch (const RunError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("sampler 'broken_sampler' (type broken_sampler) is not a pure function of its inputs"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find(", step 0"), std::string::npos) << m;  // the host names the robot and the step
  }
}

// The shipped controller with every shipped energy and sampler: checked, the same bytes.
TEST(PluginChecks, ACheckedRunOfDoorsIsTheRunItself) {
  SceneOptions o;
  o.overrides = {parse_override("time.duration=4")};
  const LoadedScene s = load_scene(kScenes + "/doors.yaml", o, registry());
  RunOptions plain, check;
  plain.keep_trajectory = check.keep_trajectory = true;
  check.check_plugins = true;
  const RunResult a = run_scene(s, registry(), plain), b = run_scene(s, registry(), check);
  ASSERT_FALSE(a.trajectory.states.empty());
  ASSERT_EQ(a.trajectory.states.size(), b.trajectory.states.size());
  for (size_t k = 0; k < a.trajectory.states.size(); ++k) {
    ASSERT_EQ(a.trajectory.states[k].p, b.trajectory.states[k].p) << k;
    ASSERT_EQ(a.trajectory.states[k].v, b.trajectory.states[k].v) << k;
    ASSERT_EQ(a.trajectory.u_cmd[k], b.trajectory.u_cmd[k]) << k;
  }
}
