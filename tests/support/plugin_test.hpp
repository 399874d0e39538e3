// Test support: build plugins from inline YAML through the real registry
// (dlopen of the build tree's plugins), so tests exercise the same path as a run.
// Builders for inputs (agents, beta-points, observations, LineReference,
// default_scene) and the allocation counter come from the contract kit,
// gibbsflock::testing (testing/).
#pragma once
#include <gtest/gtest.h>

#include <string>

#include "gibbsflock/controller.hpp"
#include "gibbsflock/energy.hpp"
#include "gibbsflock/obstacle.hpp"
#include "gibbsflock/reference.hpp"
#include "gibbsflock/registry.hpp"
#include "gibbsflock/sampler.hpp"
#include "gibbsflock/testing/builders.hpp"  // default_scene(), paper_limits(), agents, observations

namespace gibbsflock::testing {

// The registry over the build tree's plugin folder (and the test plugins' folder when asked).
Registry& registry();

// Builds a plugin entry of `kind` from inline YAML, e.g. "{type: inter_robot, k_a: 12}",
// validated against the plugin's declaration, and configures it.
Owned<Plugin> make_plugin(const std::string& kind, const std::string& yaml,
                          const SceneInfo& scene = default_scene());

template <class I>
Owned<I> make(const std::string& yaml, const SceneInfo& scene = default_scene()) {
  Owned<Plugin> p = make_plugin(I::kKind, yaml, scene);
  PluginDeleter d = p.get_deleter();
  return Owned<I>(static_cast<I*>(p.release()), std::move(d));
}

// A fresh temporary directory, removed at process exit.
std::string temp_dir(const std::string& tag);
// A whole file as bytes (empty if it cannot be read), for comparing result files.
std::string read_file(const std::string& path);
// Runs the gibbsflock CLI with arguments; returns the exit code, stdout+stderr in *output.
int run_cli(const std::string& args, std::string* output);

}  // namespace gibbsflock::testing
