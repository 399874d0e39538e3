// Run-time checks of the plugin contracts that are cheap to check in a run
// (`gibbsflock run --check-plugins`, SimulationOptions::check_plugins; the
// contract kit runs the same wrappers): a sampler or an energy must be a pure
// function of its inputs and its configuration (docs/plugins.md, "Contracts").
// Wrapped, every call is made twice with the same inputs and the two results are
// compared bit for bit; a difference is a PluginContractFault naming the plugin.
#pragma once
#include <string>

#include "gibbsflock/errors.hpp"
#include "gibbsflock/plugin.hpp"

namespace gibbsflock {

// A plugin broke its kind's contract during a run: exit code 4, like any fault of a run.
class PluginContractFault : public RunError {
 public:
  using RunError::RunError;
};

// A configured sampler or energy (`kind`, as its entry says) wrapped so that each call runs
// twice and is compared; a plugin of any other kind is returned as it is. The wrapper has the plugin's identity
// (type and instance name) and keeps the plugin (and its library) alive.
Owned<Plugin> checked_plugin(const std::string& kind, Owned<Plugin> plugin);

}  // namespace gibbsflock
