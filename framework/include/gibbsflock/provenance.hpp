// Which library supplied each plugin type a run used: config.yaml names them in
// comments and metrics.json in its `provenance` block (docs/results.md), so that
// two builds of one plugin can be told apart in their results.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace gibbsflock {

struct Params;
class Registry;

struct PluginProvenance {
  std::string kind;
  std::string type;
  std::string library;      // the path it was loaded from
  std::string sha256;       // of that file when it was loaded
  int64_t abi = 0;          // its GIBBSFLOCK_PLUGIN_ABI_VERSION
  std::string fingerprint;  // its build fingerprint (compiler, Eigen, SIMD flags)
};

// Every plugin type a validated scene names (nested entries too; an energy with
// `enabled: false` is not built and not named), once each, in (kind, type) order.
std::vector<PluginProvenance> plugin_provenance(const Params& scene, const Registry& registry);

// The comment lines config.yaml carries for them ("# plugin KIND TYPE: ...").
std::string provenance_comments(const std::vector<PluginProvenance>& plugins);

}  // namespace gibbsflock
