// The templates of `gibbsflock new` (scaffold.hpp). Each kind writes a plugin
// with declared parameters and FILL IN comments, its test (the installed test
// kit), a CMakeLists.txt, a controller preset and a scene that use it; the
// example code in each is complete and passes the contract kit, so the project
// builds, tests and flies before anything is changed. @NAME@ is the type name,
// @CLASS@ its CamelCase.
#include "scaffold.hpp"

#include <cctype>

namespace gibbsflock::cli {

namespace {

std::string replaced(std::string text, const std::string& name) {
  std::string cls;
  bool upper = true;
  for (char c : name) {
    if (c == '_') {
      upper = true;
      continue;
    }
    cls += upper ? static_cast<char>(std::toupper(static_cast<unsigned char>(c))) : c;
    upper = false;
  }
  for (const auto& [key, value] : {std::pair<std::string, std::string>{"@NAME@", name}, {"@CLASS@", cls}})
    for (size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + value.size()))
      text.replace(at, key.size(), value);
  return text;
}

constexpr const char* kCMakeLists = R"T(# The @NAME@ plugin, built against an installed gibbsflock (written by `gibbsflock new`).
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<gibbsflock's prefix> -DCMAKE_CXX_COMPILER=<its compiler>
#   cmake --build build && ctest --test-dir build
cmake_minimum_required(VERSION 3.22)
project(@NAME@ LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(gibbsflock REQUIRED)

# lib gibbsflock_@NAME@.so in build/plugins: put that folder on GIBBSFLOCK_PLUGIN_PATH, or
# `cmake --install build --prefix <gibbsflock's prefix>` to install it beside the shipped plugins.
gibbsflock_add_plugin(@NAME@ @NAME@.cpp)

enable_testing()
# Your tests (test_@NAME@.cpp) and the contract kit over every plugin of this project: gibbsflock's
# test kit, found with GoogleTest (libgtest-dev).
if(COMMAND gibbsflock_add_plugin_test)
  gibbsflock_add_plugin_test(test_@NAME@ SOURCES test_@NAME@.cpp)
  gibbsflock_add_contract_tests(NAME @NAME@_contracts PLUGIN_DIRS ${GIBBSFLOCK_PLUGIN_BUILD_DIR})
else()
  message(WARNING "gibbsflock's test kit was not found (it needs GoogleTest: libgtest-dev): no tests")
endif()
)T";

constexpr const char* kScene = R"T(# A scene that flies @NAME@ (its preset: controllers/@NAME@_grf.yaml, found beside this file).
#   GIBBSFLOCK_PLUGIN_PATH=build/plugins gibbsflock run scene.yaml --out results/@NAME@
name: @NAME@_demo
time: {dt: 0.05, duration: 6.0}
arena: {min: [0, -3, 0], max: [16, 3, 3]}
groups:
  - name: a
    count: 4
    start: [2, 0, 1.6]
    goal: [3.2, 0, 1.6]
    reference: {type: waypoints, speed: 0.2, points: [[2, 0, 1.6], [3.2, 0, 1.6]]}
    controller: @NAME@_grf
)T";

// ---- energy ----

constexpr const char* kEnergy = R"T(// @NAME@: an energy term of the Gibbs random field, written by `gibbsflock new energy`.
// FILL IN: replace the example below (a ceiling: psi = k max(0, z - z_max)^2) with your term.
// The rules a term must keep are in gibbsflock's docs/plugins.md, "Contracts": a pure
// function of its inputs, add (+=) into the buffers, no allocation in the calls, SI units.
#include <gibbsflock/bind.hpp>
#include <gibbsflock/energy.hpp>

#include <algorithm>

namespace {

using namespace gibbsflock;

class @CLASS@ final : public Energy {
 public:
  // FILL IN: your parameters, each bound to the member that takes it (name, default, unit, doc).
  // `gibbsflock plugins --describe @NAME@` shows them; scenes, --set and the tuner address them.
  static const ParamBindings<@CLASS@>& bindings() {
    static const ParamBindings<@CLASS@> b{
        {ParamSpec::positive("k", 5.0, "1/(m^2)", "gain of the penalty above the ceiling"), &@CLASS@::k_},
        {ParamSpec::real("z_max", 2.0, "m", -1e6, 1e6, "the ceiling's altitude"), &@CLASS@::z_max_},
    };
    return b;
  }
  void configure(const Params& p, const BuildContext&) override {
    bindings().apply(p, *this);
    // FILL IN: checks across parameters, e.g. if (a_ > b_) p.fail("a", "a must not exceed b");
  }

  // FILL IN: minus the gradient of psi at the robot's own state (plus any damping), added to u_g.
  // A term that steers away from obstacles also adds it to sum.avoidance (the heuristic cone's
  // axis); this one does not.
  void add_heuristic(const HeuristicInput& in, HeuristicSum& sum) const override {
    sum.total.z() += -2.0 * k_ * above(in.self.state.p.z());
  }
  // True when add_heuristic is exactly -grad psi: the contract kit then checks it by finite
  // differences. Return false (or delete this) if yours is not.
  bool heuristic_is_gradient() const override { return true; }

  // FILL IN: psi for every candidate state (the columns of p and v at t + H), added to out.
  void add_unary(const UnaryInput&, const Eigen::Ref<const Eigen::Matrix3Xd>& p,
                 const Eigen::Ref<const Eigen::Matrix3Xd>&, Eigen::Ref<Eigen::VectorXd> out) const override {
    for (Eigen::Index m = 0; m < p.cols(); ++m) {
      const double e = above(p(2, m));
      out[m] += k_ * e * e;
    }
  }
  // A term between two clique members overrides is_pairwise() and add_pairwise() as well.

 private:
  double above(double z) const { return std::max(0.0, z - z_max_); }
  double k_ = 5.0, z_max_ = 2.0;
};

}  // namespace

GIBBSFLOCK_PLUGIN(@CLASS@, "@NAME@", "FILL IN: one line for `gibbsflock plugins` (a ceiling penalty)")
)T";

constexpr const char* kEnergyTest = R"T(// Tests of @NAME@ with gibbsflock's installed test kit: the term is built from YAML through
// the real registry and validation. FILL IN: values of your term, worked out by hand.
#include <gtest/gtest.h>

#include <gibbsflock/energy.hpp>
#include <gibbsflock/testing/builders.hpp>
#include <gibbsflock/testing/make.hpp>

using namespace gibbsflock;
using gibbsflock::testing::make;

TEST(@CLASS@, PenaltyAboveTheCeilingOnly) {
  const auto term = make<Energy>("{type: @NAME@, k: 2, z_max: 1.5}");
  const Agent self = gibbsflock::testing::agent(0, Vec3(0, 0, 1), Vec3::Zero());
  Eigen::Matrix3Xd p(3, 2), v = Eigen::Matrix3Xd::Zero(3, 2);
  p << 0, 0, 0, 0, 1.0, 2.0;  // candidates at z = 1 (below) and z = 2 (0.5 m above)
  Eigen::VectorXd out = Eigen::VectorXd::Zero(2);
  term->add_unary(UnaryInput{self, {}, ReferenceSample{}, 0.15, Vec3::Zero(), Vec3::Zero(),
                             gibbsflock::testing::paper_limits()},
                  p, v, out);
  EXPECT_EQ(out[0], 0.0);
  EXPECT_NEAR(out[1], 2 * 0.5 * 0.5, 1e-12);
}

TEST(@CLASS@, HeuristicPushesDownFromAbove) {
  const auto term = make<Energy>("{type: @NAME@, k: 2, z_max: 1.5}");
  const Agent self = gibbsflock::testing::agent(0, Vec3(0, 0, 2.0), Vec3::Zero());
  HeuristicSum sum;
  term->add_heuristic(HeuristicInput{self, {}, ReferenceSample{}, gibbsflock::testing::paper_limits()}, sum);
  EXPECT_NEAR(sum.total.z(), -2 * 2 * 0.5, 1e-12);
}
)T";

constexpr const char* kEnergyPreset = R"T(# grf_predictive with the shipped terms and @NAME@ (written by `gibbsflock new energy`).
# FILL IN: your term's parameters in its entry; `enabled: false` leaves it out for a comparison.
type: grf_predictive
horizon: 0.15
sampler: {type: heuristic_cone, k_theta: 12, k_phi: 12, n_u: 2, k_u: 0.2}
energies:
  - {type: inter_robot, k_a: 12, k_t: 2, r_f: 0.421, k_av: 40}
  - {type: goal_position, k_rp: 5, k_rv_prime: 0.1}
  - {type: goal_velocity, k_rv: 15}
  - {type: @NAME@, k: 5, z_max: 2.0}
)T";

// ---- sampler ----

constexpr const char* kSampler = R"T(// @NAME@: a candidate sampler, written by `gibbsflock new sampler`.
// FILL IN: replace the example below (u_g clamped to u_max, then K fixed random candidates in the
// ball |u| <= u_max) with yours. The rules a sampler must keep are in gibbsflock's
// docs/plugins.md, "Contracts": a pure function of (u_g, u_max) and its configuration, its
// randomness drawn from the scene's seed in configure, at most capacity() candidates, each with
// |u| <= u_max, std::length_error on a short buffer, no allocation in sample().
#include <gibbsflock/bind.hpp>
#include <gibbsflock/sampler.hpp>
#include <gibbsflock/splitmix.hpp>

#include <stdexcept>
#include <vector>

namespace {

using namespace gibbsflock;

class @CLASS@ final : public Sampler {
 public:
  // FILL IN: your parameters (name, default, bounds, doc).
  static const ParamBindings<@CLASS@>& bindings() {
    static const ParamBindings<@CLASS@> b{
        {ParamSpec::integer("candidates", 32, 1, 4096, "K: random candidates in the ball |u| <= u_max"),
         &@CLASS@::k_},
    };
    return b;
  }
  // The random directions are drawn once, here, from the scene's seed: every call of sample()
  // is then a pure function of its inputs (as grf_predictive's shared cliques need).
  void configure(const Params& p, const BuildContext& ctx) override {
    bindings().apply(p, *this);
    uint64_t state = ctx.scene().seed ^ 0x5eed5a3b1e0000ULL;
    const auto uniform = [&state] {  // in [-1, 1)
      state += kSplitMixGamma;
      return static_cast<double>(splitmix64(state) >> 11) * 0x1.0p-52 - 1.0;
    };
    ball_.clear();
    while (static_cast<int>(ball_.size()) < k_) {
      const Vec3 u(uniform(), uniform(), uniform());
      if (u.squaredNorm() <= 1.0) ball_.push_back(u);  // rejection: uniform in the unit ball
    }
  }
  int capacity() const override { return k_ + 1; }
  int sample(const Vec3& u_g, double u_max, Eigen::Ref<Eigen::Matrix3Xd> out) const override {
    if (out.cols() < capacity()) throw std::length_error("@NAME@ sampler: output buffer is smaller than capacity()");
    const double n = u_g.norm();
    out.col(0) = n > u_max ? Vec3(u_g * (u_max / n)) : u_g;  // the heuristic control itself, saturated
    for (int k = 0; k < k_; ++k) out.col(k + 1) = u_max * ball_[static_cast<size_t>(k)];
    return k_ + 1;
  }

 private:
  int k_ = 32;
  std::vector<Vec3> ball_;
};

}  // namespace

GIBBSFLOCK_PLUGIN(@CLASS@, "@NAME@", "FILL IN: one line for `gibbsflock plugins` (K random candidates in the ball)")
)T";

constexpr const char* kSamplerTest = R"T(// Tests of @NAME@ with gibbsflock's installed test kit. FILL IN: your sampler's own properties.
#include <gtest/gtest.h>

#include <gibbsflock/sampler.hpp>
#include <gibbsflock/testing/make.hpp>

#include <stdexcept>

using namespace gibbsflock;
using gibbsflock::testing::make;

TEST(@CLASS@, TheHeuristicControlFirstThenKCandidatesInTheBall) {
  const auto s = make<Sampler>("{type: @NAME@, candidates: 5}");
  ASSERT_EQ(s->capacity(), 6);
  Eigen::Matrix3Xd out(3, 6);
  ASSERT_EQ(s->sample(Vec3(0.1, 0, 0), 0.4, out), 6);
  EXPECT_EQ(out.col(0), Vec3(0.1, 0, 0));
  for (int k = 0; k < 6; ++k) EXPECT_LE(out.col(k).norm(), 0.4) << k;
  ASSERT_EQ(s->sample(Vec3(3, 4, 0), 0.4, out), 6);
  EXPECT_NEAR((out.col(0) - Vec3(0.24, 0.32, 0)).norm(), 0, 1e-15);  // saturated at u_max along u_g
}

TEST(@CLASS@, AShortBufferIsRefused) {
  const auto s = make<Sampler>("{type: @NAME@, candidates: 5}");
  Eigen::Matrix3Xd out(3, 5);
  EXPECT_THROW(s->sample(Vec3::Zero(), 0.4, out), std::length_error);
}
)T";

constexpr const char* kSamplerPreset = R"T(# grf_predictive drawing its candidates from @NAME@ (written by `gibbsflock new sampler`).
# FILL IN: your sampler's parameters in its entry.
type: grf_predictive
horizon: 0.15
sampler: {type: @NAME@, candidates: 32}
energies:
  - {type: inter_robot, k_a: 12, k_t: 2, r_f: 0.421, k_av: 40}
  - {type: goal_position, k_rp: 5, k_rv_prime: 0.1}
  - {type: goal_velocity, k_rv: 15}
)T";

}  // namespace

const std::vector<std::string>& scaffold_kinds() {
  static const std::vector<std::string> kinds = {"energy", "sampler"};
  return kinds;
}

std::vector<std::pair<std::string, std::string>> scaffold_files(const std::string& kind, const std::string& name) {
  const char* plugin = kind == "energy" ? kEnergy : kind == "sampler" ? kSampler : nullptr;
  if (!plugin) return {};
  const char* test = kind == "energy" ? kEnergyTest : kSamplerTest;
  const char* preset = kind == "energy" ? kEnergyPreset : kSamplerPreset;
  std::vector<std::pair<std::string, std::string>> files = {
      {"CMakeLists.txt", kCMakeLists},           {name + ".cpp", plugin},
      {"test_" + name + ".cpp", test},           {"controllers/" + name + "_grf.yaml", preset},
      {"scene.yaml", kScene},
  };
  for (auto& [path, text] : files) text = replaced(text, name);
  return files;
}

}  // namespace gibbsflock::cli
