// Test support: the registry over the build tree's plugins, temporary folders
// and the CLI runner. Building plugins from inline YAML (make<I>, make_plugin),
// the input builders (agents, beta-points, observations, LineReference,
// default_scene) and the allocation counter come from the installed test kit,
// gibbsflock::testing (testing/), whose registry this support points at the
// build tree's plugin folder.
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
#include "gibbsflock/testing/make.hpp"      // make<I>(yaml), make_plugin(kind, yaml)

namespace gibbsflock::testing {

// The registry over the build tree's plugin folder: the kit's plugin_registry(), which
// make<I> and make_plugin build from.
Registry& registry();

// A fresh temporary directory, removed at process exit.
std::string temp_dir(const std::string& tag);
// A whole file as bytes (empty if it cannot be read), for comparing result files.
std::string read_file(const std::string& path);
// Runs the gibbsflock CLI with arguments; returns the exit code, stdout+stderr in *output.
int run_cli(const std::string& args, std::string* output);

}  // namespace gibbsflock::testing
