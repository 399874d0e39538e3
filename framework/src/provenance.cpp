// The plugin types a scene names and the libraries that supplied them (provenance.hpp).
#include "gibbsflock/provenance.hpp"

#include <set>
#include <stdexcept>

#include "gibbsflock/energy.hpp"
#include "gibbsflock/registry.hpp"

namespace gibbsflock {

namespace {
using TypeKey = std::pair<std::string, std::string>;  // (kind, type)

bool built(const PluginEntry& e) {
  if (e.kind != Energy::kKind) return true;
  const Value* enabled = e.params.find(Energy::kEnabled);
  return !enabled || enabled->b;
}

void collect(const Params& params, std::set<TypeKey>& types) {
  for (const auto& [name, value] : params.items) {
    for (const PluginEntry& e : value.plugins) {
      if (!built(e)) continue;
      types.insert({e.kind, e.type});
      collect(e.params, types);
    }
    for (const Params& record : value.records) collect(record, types);
  }
}
}  // namespace

std::vector<PluginProvenance> plugin_provenance(const Params& scene, const Registry& registry) {
  std::set<TypeKey> types;
  collect(scene, types);
  std::vector<PluginProvenance> out;
  for (const TypeKey& key : types) {
    const PluginInfo* info = registry.find(key.first, key.second);
    // Validation found every named type; a miss here is a bug of the host.
    if (!info) throw std::logic_error("provenance: no loaded " + key.first + " plugin '" + key.second + "'");
    out.push_back(PluginProvenance{info->kind, info->type, info->library_path, info->sha256,
                                   static_cast<int64_t>(info->abi_version), info->fingerprint});
  }
  return out;
}

std::string provenance_comments(const std::vector<PluginProvenance>& plugins) {
  std::string out;
  for (const PluginProvenance& p : plugins)
    out += "# plugin " + p.kind + " " + p.type + ": " + p.library + " sha256 " + p.sha256 + " abi " +
           std::to_string(p.abi) + " fingerprint " + p.fingerprint + "\n";
  return out;
}

}  // namespace gibbsflock
