// The optimiser backends on synthetic objectives (no simulation): they reach the
// optimum of a noisy quadratic and of Rosenbrock in a box within stated
// tolerances, honour the budget and the seed, and reject unusable algorithms.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "gibbsflock/params.hpp"
#include "gibbsflock/tuning/optimizer.hpp"

using namespace gibbsflock;
using namespace gibbsflock::tuning;

namespace {

// Deterministic "noise" in [-1, 1]: a hash of the point's bits (frozen, like common random numbers).
double hash_noise(const Point& x, uint64_t salt) {
  uint64_t h = 0x9E3779B97F4A7C15ull ^ salt;
  for (double v : x) {
    uint64_t b = 0;
    std::memcpy(&b, &v, sizeof b);
    h ^= b + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
    h *= 0xBF58476D1CE4E5B9ull;
    h ^= h >> 31;
  }
  return static_cast<double>(h >> 11) / static_cast<double>(1ull << 53) * 2.0 - 1.0;
}

const Point kCentre = {0.3, 0.7, 0.55, 0.2};
constexpr double kNoise = 1e-3;

// Noisy quadratic on [0,1]^4: per-coordinate residuals (u_i - c_i) + noise; value 0.5 * sum of squares.
FunctionProblem noisy_quadratic() {
  return FunctionProblem(4, 1, 4, [](const Point& u) {
    std::vector<double> r;
    for (size_t i = 0; i < 4; ++i) r.push_back(u[i] - kCentre[i] + kNoise * hash_noise(u, i));
    return std::vector<std::vector<double>>{r};
  });
}

// Rosenbrock on the box [-2, 2]^2 (x = -2 + 4u): residuals 10 (y - x^2), 1 - x; minimum 0 at (1, 1), u = (0.75, 0.75).
FunctionProblem rosenbrock() {
  return FunctionProblem(2, 1, 2, [](const Point& u) {
    const double x = -2 + 4 * u[0], y = -2 + 4 * u[1];
    return std::vector<std::vector<double>>{{10 * (y - x * x), 1 - x}};
  });
}

double max_err(const Point& a, const Point& b) {
  double e = 0;
  for (size_t i = 0; i < a.size(); ++i) e = std::max(e, std::abs(a[i] - b[i]));
  return e;
}

BackendOptions options(int budget, uint64_t seed = 1) {
  BackendOptions o;
  o.budget = budget;
  o.seed = seed;
  return o;
}

}  // namespace

TEST(TuningBackends, NloptDefaultReachesTheNoisyQuadraticOptimum) {
  auto p = noisy_quadratic();
  Tracker t(p);
  const auto r = run_nlopt(t, {0.9, 0.1, 0.9, 0.9}, parse_backend("nlopt").stages, options(1500));
  EXPECT_LE(t.evaluations(), 1500);
  EXPECT_LT(max_err(r.best, kCentre), 0.03) << "tolerance: 0.03 per coordinate in the unit cube (noise 1e-3)";
  EXPECT_LT(r.best_value, 1e-3);
}

TEST(TuningBackends, NloptSubplexReachesTheNoisyQuadraticOptimum) {
  auto p = noisy_quadratic();
  Tracker t(p);
  const auto r = run_nlopt(t, {0.5, 0.5, 0.5, 0.5}, {"LN_SBPLX"}, options(800));
  EXPECT_LT(max_err(r.best, kCentre), 0.03);
}

TEST(TuningBackends, CeresReachesTheNoisyQuadraticOptimum) {
  auto p = noisy_quadratic();
  Tracker t(p);
  const auto r = run_ceres(t, {0.9, 0.1, 0.9, 0.9}, options(400));
  EXPECT_LE(t.evaluations(), 400);
  EXPECT_LT(max_err(r.best, kCentre), 0.01) << "tolerance: 0.01 per coordinate (step 1e-2, noise 1e-3)";
}

TEST(TuningBackends, NloptDefaultReachesRosenbrockInABox) {
  auto p = rosenbrock();
  Tracker t(p);
  const auto r = run_nlopt(t, {0.25, 0.75}, parse_backend("nlopt").stages, options(3000));
  EXPECT_LT(max_err(r.best, {0.75, 0.75}), 0.01) << "tolerance: 0.01 in the unit cube = 0.04 in x, y";
  EXPECT_LT(r.best_value, 1e-3);
}

TEST(TuningBackends, CeresReachesRosenbrockInABox) {
  auto p = rosenbrock();
  Tracker t(p);
  const auto r = run_ceres(t, {0.25, 0.75}, options(500), "none");
  EXPECT_LT(max_err(r.best, {0.75, 0.75}), 1e-3);
  EXPECT_LT(r.best_value, 1e-6);
}

TEST(TuningBackends, CeresRespectsTheBoundsWhenTheOptimumIsOutside) {
  // Minimum of (u - 1.3)^2 lies outside the cube: the result sits on the bound u = 1.
  FunctionProblem p(1, 1, 1, [](const Point& u) { return std::vector<std::vector<double>>{{u[0] - 1.3}}; });
  Tracker t(p);
  const auto r = run_ceres(t, {0.2}, options(200));
  EXPECT_NEAR(r.best[0], 1.0, 1e-6);
  for (const auto& e : t.history()) {
    EXPECT_GE(e.x[0], 0.0);
    EXPECT_LE(e.x[0], 1.0);
  }
}

TEST(TuningBackends, TheBudgetIsHonouredExactly) {
  for (const std::string b : {"nlopt", "nlopt:GN_CRS2_LM", "nlopt:GN_ISRES", "nlopt:G_MLSL_LDS", "nlopt:LN_BOBYQA+LN_SBPLX"}) {
    auto p = rosenbrock();
    Tracker t(p);
    run_backend(t, {0.1, 0.1}, parse_backend(b), options(60));
    EXPECT_LE(t.evaluations(), 60) << b;
    EXPECT_GE(t.evaluations(), 20) << b;
  }
  auto p = rosenbrock();
  Tracker t(p);
  run_ceres(t, {0.1, 0.1}, options(12));
  EXPECT_LE(t.evaluations(), 12);
}

TEST(TuningBackends, SameSeedSameHistoryOtherSeedOtherHistory) {
  auto history = [](uint64_t seed) {
    auto p = noisy_quadratic();
    Tracker t(p);
    run_nlopt(t, {0.5, 0.5, 0.5, 0.5}, parse_backend("nlopt").stages, options(200, seed));
    std::vector<Point> xs;
    for (const auto& e : t.history()) xs.push_back(e.x);
    return xs;
  };
  const auto a = history(7), b = history(7), c = history(8);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(TuningBackends, TheStartIsEvaluatedFirstAndTheBestIsTracked) {
  auto p = rosenbrock();
  Tracker t(p);
  run_nlopt(t, {0.75, 0.75}, {"LN_SBPLX"}, options(30));
  ASSERT_GE(t.evaluations(), 1);
  EXPECT_EQ(t.history()[0].stage, "start");
  EXPECT_EQ(t.history()[0].x, (Point{0.75, 0.75}));
  EXPECT_EQ(t.best().result.value, 0.0);  // the start is the optimum; nothing beats it
}

TEST(TuningBackends, RepeatedPointsAreEvaluatedOnce) {
  int calls = 0;
  FunctionProblem p(1, [&](const Point& u) {
    ++calls;
    return u[0];
  });
  Tracker t(p);
  t.evaluate({{0.5}, {0.5}, {0.25}});
  t.evaluate_one({0.5});
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(t.evaluations(), 2);
  EXPECT_EQ(t.best().x, Point{0.25});
}

TEST(TuningBackends, BackendNamesAreChecked) {
  EXPECT_EQ(parse_backend("nlopt").stages, (std::vector<std::string>{"GN_CRS2_LM", "LN_SBPLX"}));
  EXPECT_EQ(parse_backend("nlopt:ln_sbplx").stages, (std::vector<std::string>{"LN_SBPLX"}));
  EXPECT_EQ(parse_backend("nlopt:NLOPT_GN_DIRECT_L+LN_BOBYQA").stages, (std::vector<std::string>{"GN_DIRECT_L", "LN_BOBYQA"}));
  EXPECT_EQ(parse_backend("ceres").kind, BackendSpec::Kind::Ceres);
  auto message = [](const std::string& b) {
    try {
      parse_backend(b);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message("nlopt:GN_CRS2").find("did you mean 'GN_CRS2_LM'"), std::string::npos) << message("nlopt:GN_CRS2");
  EXPECT_NE(message("nlopt:LD_LBFGS").find("needs gradients"), std::string::npos);
  EXPECT_NE(message("nlopt:GN_AGS").find("not in the C library"), std::string::npos);
  EXPECT_NE(message("nlopt:GD_STOGO").find("not in the C library"), std::string::npos);
  EXPECT_NE(message("cma-es").find("expected nlopt"), std::string::npos);
  const auto names = nlopt_algorithms();
  EXPECT_NE(std::find(names.begin(), names.end(), "GN_CRS2_LM"), names.end());
  EXPECT_EQ(std::find(names.begin(), names.end(), "GN_AGS"), names.end());
}
