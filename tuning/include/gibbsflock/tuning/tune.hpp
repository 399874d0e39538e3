// `gibbsflock tune` and `gibbsflock compare --tuned`: the command-line entry
// points of the tuning library (the CLI only parses options and calls these).
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "gibbsflock/registry.hpp"

namespace gibbsflock::tuning {

struct TuneOptions {
  std::string scene;
  std::string controller;          // --controller (default: the space's `preset:`, else the scene's)
  std::vector<std::string> sets;   // --set PATH=VALUE, applied before the tuned values
  std::string space;               // file, or the name of a shipped space (tuning/spaces/NAME.yaml)
  std::string objective = "default";  // file, or the name of a shipped objective
  std::string backend = "nlopt";
  int budget = 200;                // distinct evaluations (each = one run per training seed)
  std::string seeds = "1-4";
  std::string holdout = "11-20";
  int threads = 1;
  std::string out;
  bool force = false;
  bool resume = false;
  bool quiet = false;
  bool figures = true;
  uint64_t tuner_seed = 1;         // nlopt_srand
  double polish_fraction = 0.25;
  double initial_step = 0.1;
  double ceres_step = 1e-2;
  int population = 0;
  std::string command_line;        // recorded in the report
};

// Runs a tuning job; returns the exit code (0, or 6 when only the figure failed).
// Throws ConfigError (bad input), OutputError (folder) or run errors.
int run_tune(const TuneOptions& options, Registry& registry);

// `compare --tuned DIR,...`: adds, for each DIR, its default controller (when missing) and a
// label for its tuned preset to `controllers`, right after the default. The label is the preset's
// name (e.g. grf_heuristic_tuned); when two folders tune the same controller it is the name plus
// the folder's name (vasarhelyi_tuned_tune-va). Throws ConfigError for a folder that is not a
// finished tune, or whose groups started from different controllers.
struct TunedComparison {
  std::map<std::string, std::string> preset_files;        // label (and label@group) -> preset file: SceneOptions::preset_files
  // label -> (group -> preset key): SceneOptions::group_controllers, for a tune that wrote one preset per group
  std::map<std::string, std::map<std::string, std::string>> group_controllers;
  std::map<std::string, std::string> sources;             // label -> its preset file, for the user
};
TunedComparison add_tuned_controllers(const std::vector<std::string>& dirs, std::vector<std::string>& controllers);

// Where the shipped spaces, objectives and the figure script live ("" if not found).
std::string find_tuning_file(const std::string& sub, const std::string& name_or_path);

}  // namespace gibbsflock::tuning
