// A plugin built "differently" (its fingerprint differs): the host must refuse it.
#include "gibbsflock/energy.hpp"

namespace {
struct Dummy : gibbsflock::Energy {
  static std::vector<gibbsflock::ParamSpec> parameters() { return {}; }
  void configure(const gibbsflock::Params&, const gibbsflock::BuildContext&) override {}
  void add_heuristic(const gibbsflock::HeuristicInput&, gibbsflock::HeuristicSum&) const override {}
};
}  // namespace

GIBBSFLOCK_EXPORT const gibbsflock::Manifest* gibbsflock_plugin_manifest(uint32_t) {
  static const gibbsflock::FactoryEntry entries[] = {GIBBSFLOCK_ENTRY(Dummy, "wrong_fingerprint_energy", "test")};
  static const gibbsflock::Manifest m{GIBBSFLOCK_PLUGIN_ABI_VERSION, sizeof(gibbsflock::Manifest),
                                      sizeof(gibbsflock::FactoryEntry), "gcc12;simd=avx512;other", "wrong_fp", 1,
                                      entries};
  return &m;
}
