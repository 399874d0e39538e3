// Control-step benchmarks on the door scene: one robot's control step and one
// whole step (perception + every robot's control + integration), per
// controller preset, with candidates / iterations / energy evaluations as
// counters. Run: build/bin/bench_control --benchmark_min_time=0.5
#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>

#include "gibbsflock/registry.hpp"
#include "gibbsflock/scene.hpp"
#include "gibbsflock/simulator.hpp"

using namespace gibbsflock;

namespace {

// Per-step totals over all robots, for the counters beside the times.
struct StepCounts {
  double candidates = 0, iterations = 0, evaluations = 0, reused = 0;
  int64_t steps = 0;
  void add(const Simulation& sim) {
    for (const ControlReport& r : sim.reports()) {
      candidates += static_cast<double>(r.candidates);
      iterations += static_cast<double>(r.iterations);
      evaluations += static_cast<double>(r.energy_evaluations);
      reused += static_cast<double>(r.reused_evaluations);
    }
    ++steps;
  }
  // The counters, and the simulated seconds per wall-clock second of steps `dt` long.
  void report(benchmark::State& state, double dt) const {
    const double n = std::max<int64_t>(1, steps);
    state.counters["candidates_per_step"] = candidates / n;
    state.counters["iterations_per_step"] = iterations / n;
    state.counters["energy_evals_per_step"] = evaluations / n;
    state.counters["reused_share"] = evaluations > 0 ? reused / evaluations : 0.0;
    state.counters["real_time_factor"] = benchmark::Counter(static_cast<double>(steps) * dt, benchmark::Counter::kIsRate);
  }
};

Registry& registry() {
  static Registry* r = [] {
    auto* reg = new Registry();
    reg->load_directories(Registry::default_search_path({}));
    return reg;
  }();
  return *r;
}

std::unique_ptr<Simulation> doors_at(const std::string& preset, double t, const std::string& scene = "doors",
                                     bool share = true) {
  SceneOptions o;
  o.controller = preset;
  if (!share) o.overrides = {parse_override("groups.*.controller.share_cliques=false")};
  const LoadedScene s = load_scene(std::string(GIBBSFLOCK_SOURCE_DIR) + "/scenarios/" + scene + ".yaml", o, registry());
  auto sim = std::make_unique<Simulation>(s, registry(), 1);
  while (sim->time() < t - 1e-9) sim->step();
  sim->sense();
  return sim;
}

const char* kPresets[] = {"grf_heuristic", "grf_uniform", "apf_heuristic", "olfati_saber", "vasarhelyi"};

// The preset of the benchmark's argument; "" (and the benchmark skipped) when it is not installed.
std::string preset_of(benchmark::State& state) {
  const std::string preset = kPresets[state.range(0)];
  if (!find_preset(preset, "").empty()) return preset;
  state.SkipWithError(("preset not found: " + preset).c_str());
  return "";
}

// One robot's control step at t = 28 s: the two groups meet between the walls.
void BM_RobotControl(benchmark::State& state) {
  const std::string preset = preset_of(state);
  if (preset.empty()) return;
  auto sim = doors_at(preset, 28.0);
  ControlReport rep;
  int robot = 0;
  for (int i = 0; i < sim->robot_count(); ++i)
    if (sim->neighbours(i).size() > sim->neighbours(robot).size()) robot = i;  // the busiest clique
  for (auto _ : state) benchmark::DoNotOptimize(sim->compute_control(robot, rep));
  state.SetLabel(preset);
  state.counters["clique"] = static_cast<double>(sim->neighbours(robot).size() + 1);
  state.counters["candidates"] = static_cast<double>(rep.candidates);
  state.counters["iterations"] = static_cast<double>(rep.iterations);
  state.counters["energy_evals"] = static_cast<double>(rep.energy_evaluations);
}
BENCHMARK(BM_RobotControl)->DenseRange(0, 4)->Unit(benchmark::kMicrosecond);

// Whole steps of doors (8 robots) over its first 40 s, again from the start when the benchmark
// wants more steps; `share`: the preset's share_cliques as it is, or false.
void doors_steps(benchmark::State& state, const std::string& preset, bool share) {
  auto sim = doors_at(preset, 0.0, "doors", share);
  StepCounts counts;
  for (auto _ : state) {
    if (sim->time() >= 40.0) {
      state.PauseTiming();
      sim = doors_at(preset, 0.0, "doors", share);
      state.ResumeTiming();
    }
    sim->step();
    counts.add(*sim);
  }
  counts.report(state, sim->dt());
  state.SetLabel(share ? preset : preset + " unshared");
}

// A whole step of doors averaged over the first 40 s: exactly 800 steps, so
// that every controller is measured over the same flight (a free iteration
// count would stop the slow ones early, before the groups meet).
void BM_DoorsStep(benchmark::State& state) {
  const std::string preset = preset_of(state);
  if (!preset.empty()) doors_steps(state, preset, true);
}
BENCHMARK(BM_DoorsStep)->DenseRange(0, 4)->Iterations(800)->Unit(benchmark::kMicrosecond);

// The same for the two GRF presets with share_cliques: false (every robot
// computes its whole clique alone): the ratio to BM_DoorsStep is what the
// shared clique work saves.
void BM_DoorsStepUnshared(benchmark::State& state) { doors_steps(state, kPresets[state.range(0)], false); }
BENCHMARK(BM_DoorsStepUnshared)->DenseRange(0, 1)->Iterations(800)->Unit(benchmark::kMicrosecond);

// A whole step of the scaling scene with N robots (grf_heuristic): the 100
// steps from t = 10 s to 15 s, the same stretch of flight for every N (a
// free iteration count would fly the small flocks much further, past the
// pillars); time per robot-step is the figure to compare across N.
void BM_ScaleStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  SceneOptions o;
  o.overrides = {parse_override("groups.flock.count=" + std::to_string(n))};
  const LoadedScene s = load_scene(std::string(GIBBSFLOCK_SOURCE_DIR) + "/scenarios/scale.yaml", o, registry());
  auto sim = std::make_unique<Simulation>(s, registry(), threads);
  while (sim->time() < 10.0 - 1e-9) sim->step();
  StepCounts counts;
  for (auto _ : state) {
    sim->step();
    counts.add(*sim);
  }
  counts.report(state, sim->dt());
  state.counters["robots"] = n;
  state.counters["threads"] = threads;
  state.counters["s_per_robot_step"] = benchmark::Counter(static_cast<double>(counts.steps) * n,
                                                          benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_ScaleStep)
    ->ArgsProduct({{8, 64, 256, 1000}, {1, 2}})
    ->Iterations(100)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
