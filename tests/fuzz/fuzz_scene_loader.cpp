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
// The shipped samplers' largest candidate set from their grid: (k_theta x
// k_phi + 2) x n_u + 2 (the cone's exact direction, include_zero, the safety
// filter's spare), or 0 without a sampler.
int64_t grid_candidates(const PluginEntry& controller) {
  const Value* sampler = controller.params.find("sampler");
  if (sampler == nullptr || sampler->plugins.empty()) return 0;
  const Params& p = sampler->plugins.front().params;
  auto get = [&](const char* k) -> int64_t {
    const Value* v = p.find(k);
    return v != nullptr ? v->i : 1;
  };
  return (get("k_theta") * get("k_phi") + 2) * get("n_u") + 2;
}

// The controller's inference.memory_mib, or 0 without one.
double memory_mib(const PluginEntry& controller) {
  const Value* inference = controller.params.find("inference");
  if (inference == nullptr || inference->records.empty()) return 0.0;
  const Value* m = inference->records.front().find("memory_mib");
  return m != nullptr ? m->d : 0.0;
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
    // Bounded work and memory, or a slow but valid input is a libFuzzer
    // timeout or out-of-memory, not a bug: a controller allowed more than the
    // default inference.memory_mib is not built (the limit bounds what
    // building reserves), and a group whose fully connected pair work (count^2 / 2 x
    // candidates^2 entries) exceeds 2 x 10^8 is built (so its configuration
    // limits are checked) but not stepped.
    bool planned = false, unbounded = false, heavy = false;
    for (const auto& g : s.params.get_records("groups")) {
      const PluginEntry& c = g.get_plugin("controller");
      planned = planned || g.get_plugin("reference").type == "ompl";
      unbounded = unbounded || memory_mib(c) > 1024.0;
      const double n = static_cast<double>(g.get_int("count")), m = static_cast<double>(grid_candidates(c));
      heavy = heavy || n * n / 2.0 * m * m > 2e8;
    }
    if (!planned && !unbounded && robots <= 64 && t.get_double("duration") / t.get_double("dt") < 1e6) {
      Simulation sim(s, registry(), 1);  // builds obstacles, references, controllers; start checks
      for (int k = 0; k < 3 && !heavy && sim.step_index() < sim.total_steps(); ++k) sim.step();
    }
  } catch (const ConfigError&) {
  } catch (const RunError&) {
  } catch (const PluginLoadError&) {
  }
  return 0;
}
