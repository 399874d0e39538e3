// libFuzzer target: `--set` texts applied to the door scene -> validated or a
// clean ConfigError. Each input line is one override.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "gibbsflock/registry.hpp"
#include "gibbsflock/scene.hpp"

using namespace gibbsflock;

namespace {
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
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  SceneOptions o;
  o.allow_libraries = false;
  std::string line;
  try {
    while (std::getline(in, line) && o.overrides.size() < 8) o.overrides.push_back(parse_override(line));
    load_scene(std::string(GIBBSFLOCK_FUZZ_SCENE_DIR) + "/doors.yaml", o, registry());
  } catch (const ConfigError&) {
  } catch (const PluginLoadError&) {
  }
  return 0;
}
