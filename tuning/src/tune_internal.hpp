// Shared by the files of `gibbsflock tune` (tune.cpp, tuned_preset.cpp, tuned_compare.cpp); not installed.
#pragma once
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gibbsflock/registry.hpp"
#include "gibbsflock/scene.hpp"
#include "gibbsflock/tuning/evaluator.hpp"
#include "gibbsflock/tuning/tune.hpp"

namespace gibbsflock::tuning {

// What the tuned preset files are made from.
struct TunedPresetInput {
  const TuneOptions& opt;
  Registry& registry;
  const EvaluationSetup& setup;
  const LoadedScene& scene;   // the scene as tuned (default values)
  const std::string& controller;  // --controller or the space's preset ("" for the scene's own)
  const std::string& base_name;
  const std::string& tuned_name;
  const std::string& scene_name;
  const std::vector<uint64_t>& seeds;
  const Point& best_u;
};
// Writes OUT/controllers/TUNED.yaml (and one per group whose controller differs) and records in
// `preset` (tuning.json's "preset") which group runs which and whether they share one default.
void write_tuned_presets(const TunedPresetInput& in, nlohmann::json& preset);

}  // namespace gibbsflock::tuning
