// Repeatable cost of one robot's control step, or of whole steps: run under
//   valgrind --tool=callgrind --instr-atstart=no build/bin/callgrind_step PRESET [REPEATS] [robot|step] [PATH=VALUE...]
// The door scene is flown to t = 28 s first, where the groups meet; only what
// follows is instrumented: REPEATS control steps of the robot with the largest
// clique, computed alone (robot, the default), or REPEATS whole steps of all
// eight robots on one thread (step: perception, controls with shared clique
// work as configured, integration). The instruction count divided by REPEATS
// is the cost of one step; unlike wall time it is the same on a busy machine.
// PATH=VALUE overrides like --set (e.g. groups.*.controller.share_cliques=false);
// scene=NAME flies scenarios/NAME.yaml instead of doors (e.g. scene=scale
// groups.flock.count=256; PRESET "" keeps the scene's controllers).
#include <valgrind/callgrind.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "gibbsflock/registry.hpp"
#include "gibbsflock/scene.hpp"
#include "gibbsflock/simulator.hpp"

using namespace gibbsflock;

int main(int argc, char** argv) {
  const std::string preset = argc > 1 ? argv[1] : "grf_heuristic";
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 100;
  const std::string mode = argc > 3 ? argv[3] : "robot";
  if (mode != "robot" && mode != "step") {
    std::fprintf(stderr, "callgrind_step: mode must be robot or step, got '%s'\n", mode.c_str());
    return 2;
  }
  Registry reg;
  reg.load_directories(Registry::default_search_path({}));
  SceneOptions o;
  if (!preset.empty()) o.controller = preset;
  std::string scene = "doors";
  for (int k = 4; k < argc; ++k) {
    const std::string a = argv[k];
    if (a.rfind("scene=", 0) == 0)
      scene = a.substr(6);
    else
      o.overrides.push_back(parse_override(a));
  }
  const LoadedScene s = load_scene(std::string(GIBBSFLOCK_SOURCE_DIR) + "/scenarios/" + scene + ".yaml", o, reg);
  Simulation sim(s, reg, 1);
  const double t0 = scene == "doors" ? 28.0 : 10.0;  // doors: the groups meet; others: after the start
  while (sim.time() < t0 - 1e-9) sim.step();
  sim.sense();
  int robot = 0;
  for (int i = 0; i < sim.robot_count(); ++i)
    if (sim.neighbours(i).size() > sim.neighbours(robot).size()) robot = i;
  ControlReport rep;
  double sink = 0;
  if (mode == "step") {
    CALLGRIND_START_INSTRUMENTATION;
    for (int k = 0; k < repeats; ++k) sim.step();
    CALLGRIND_STOP_INSTRUMENTATION;
    std::printf("%s %s: %d whole steps of %d robots from t = %g s (x %g)\n", scene.c_str(), preset.c_str(), repeats,
                sim.robot_count(), t0, sim.states()[0].p.x());
    return 0;
  }
  CALLGRIND_START_INSTRUMENTATION;
  for (int k = 0; k < repeats; ++k) sink += sim.compute_control(robot, rep).x();
  CALLGRIND_STOP_INSTRUMENTATION;
  std::printf("%s robot %d clique %zu candidates %lld iterations %lld energy_evaluations %lld (sink %g)\n",
              preset.c_str(), robot, sim.neighbours(robot).size() + 1, static_cast<long long>(rep.candidates),
              static_cast<long long>(rep.iterations), static_cast<long long>(rep.energy_evaluations), sink);
  return 0;
}
