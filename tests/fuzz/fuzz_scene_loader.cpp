// libFuzzer target: scene text -> a validated scene (and its simulation built)
// or a clean ConfigError. Anything else (a crash, a sanitizer report, another
// exception type) is a bug.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>

#include "gibbsflock/registry.hpp"
#include "gibbsflock/scene.hpp"
#include "gibbsflock/simulator.hpp"

using namespace gibbsflock;

namespace {
// Bounds a valid scene's work before it is simulated, so that slowness does
// not pass for a bug (a libFuzzer timeout or out-of-memory): every
// controller's inference.memory_mib at most 2 MiB (which bounds the pair
// matrices of one call to 0.25 M entries, and refuses larger candidate sets
// at configuration) and inference.max_iterations at most 10 (64 robots x 3
// steps x 10 sweeps x 0.25 M entries at most). The scene as written has
// been validated already.
void bound_work(LoadedScene& s) {
  // Params::find is const; these Params are the harness's own copy.
  auto find = [](Params& p, const std::string& name) { return const_cast<Value*>(p.find(name)); };
  Value* groups = find(s.params, "groups");
  if (groups == nullptr) return;
  for (Params& g : groups->records) {
    Value* controller = find(g, "controller");
    if (controller == nullptr || controller->plugins.empty()) continue;
    Value* inference = find(controller->plugins.front().params, "inference");
    if (inference == nullptr || inference->records.empty()) continue;
    if (Value* m = find(inference->records.front(), "memory_mib")) m->d = std::min(m->d, 2.0);
    if (Value* k = find(inference->records.front(), "max_iterations")) k->i = std::min<int64_t>(k->i, 10);
  }
}

// Nodes of the expanded scene (aliases count once per use).
size_t nodes(const ConfigNode& n) {
  size_t k = 1;
  for (const ConfigNode& i : n.items) k += nodes(i);
  for (const ConfigEntry& e : n.entries) k += nodes(e.second);
  return k;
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
    bool planned = false;
    for (const auto& g : s.params.get_records("groups")) planned = planned || g.get_plugin("reference").type == "ompl";
    // A scene expanded by aliases to tens of thousands of nodes (72 000
    // cylinders from 7 KB) is validated, not simulated: seconds under ASan.
    if (!planned && robots <= 64 && nodes(s.tree) <= 20000 && t.get_double("duration") / t.get_double("dt") < 1e6) {
      LoadedScene bounded = s;
      bound_work(bounded);
      Simulation sim(bounded, registry(), 1);  // builds obstacles, references, controllers; start checks
      for (int k = 0; k < 3 && sim.step_index() < sim.total_steps(); ++k) sim.step();
    }
  } catch (const ConfigError&) {
  } catch (const RunError&) {
  } catch (const PluginLoadError&) {
  }
  return 0;
}
