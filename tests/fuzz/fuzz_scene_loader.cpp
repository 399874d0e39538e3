// libFuzzer target: scene text -> a validated scene (and its simulation built)
// or a clean ConfigError. Anything else (a crash, a sanitizer report, another
// exception type) is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "gibbsflock/registry.hpp"
#include "gibbsflock/scene.hpp"
#include "gibbsflock/simulator.hpp"

using namespace gibbsflock;

namespace {
// An upper bound on a controller's candidates per robot from its sampler's
// grid (the shipped samplers' k_theta x k_phi x n_u), or 0 without one.
int64_t grid_candidates(const PluginEntry& controller) {
  const Value* sampler = controller.params.find("sampler");
  if (sampler == nullptr || sampler->plugins.empty()) return 0;
  const Params& p = sampler->plugins.front().params;
  int64_t n = 1;
  for (const char* k : {"k_theta", "k_phi", "n_u"})
    if (const Value* v = p.find(k)) n *= v->i;
  return n;
}

Registry& registry() {
  static Registry* r = [] {
    auto* reg = new Registry();
    reg->load_directories({GIBBSFLOCK_FUZZ_PLUGIN_DIR});
    return reg;
  }();
  return *r;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  SceneOptions o;
  o.allow_libraries = false;  // fuzz input must not name code to load
  try {
    const LoadedScene s = load_scene_text(text, "fuzz.yaml", GIBBSFLOCK_FUZZ_SCENE_DIR, o, registry());
    int64_t robots = 0;
    for (const auto& g : s.params.get_records("groups")) robots += g.get_int("count");
    const auto& t = s.params.get_section("time");
    // Planned references (OMPL) are left out of the simulation build: planning
    // takes seconds in an instrumented build (a libFuzzer timeout, not a bug),
    // and the planner has its own tests for bad inputs.
    // Large candidate grids are left out too: a pair matrix grows with the
    // square of the grid (10^4 candidates: 10^8 entries per pair, seconds
    // instrumented); their configuration-time limit (inference.memory_mb)
    // is still checked, by building the simulation.
    bool planned = false, large_grid = false;
    for (const auto& g : s.params.get_records("groups")) {
      planned = planned || g.get_plugin("reference").type == "ompl";
      large_grid = large_grid || grid_candidates(g.get_plugin("controller")) > 1024;
    }
    if (!planned && robots <= 64 && t.get_double("duration") / t.get_double("dt") < 1e6) {
      Simulation sim(s, registry(), 1);  // builds obstacles, references, controllers; start checks
      for (int k = 0; k < 3 && !large_grid && sim.step_index() < sim.total_steps(); ++k) sim.step();
    }
  } catch (const ConfigError&) {
  } catch (const RunError&) {
  } catch (const PluginLoadError&) {
  }
  return 0;
}
