// What the subcommands of the gibbsflock command line share: exit codes, the
// scene options, the run summary, progress output and the figure script.
#pragma once
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "gibbsflock/cli/fwd.hpp"
#include "gibbsflock/metrics.hpp"
#include "gibbsflock/scene.hpp"
#include "gibbsflock/step.hpp"

namespace gibbsflock::cli {

// 0 done; 2 invalid input (scene, preset, option); 3 a plugin library could not be loaded;
// 4 a fault during the run (the result folder is marked failed); 5 the output folder cannot
// be used; 6 the figures could not be made (the metrics are complete).
enum Exit { kOk = 0, kBadInput = 2, kPluginLoad = 3, kRunFault = 4, kOutput = 5, kFigures = 6, kInterrupted = 130 };

// SCENE [--controller PRESET] [--set PATH=VALUE]... [--seed N]
struct SceneArgs {
  std::string file;
  std::string controller;
  std::vector<std::string> sets;
  int64_t seed = -1;
};
void add_scene_args(CLI::App* cmd, SceneArgs& a, bool required = true);
SceneOptions scene_options(const SceneArgs& a);

// The plugins of the --plugin-path folders and the default search path.
Registry make_registry(const std::vector<std::string>& plugin_paths);

int default_threads();  // every core

// A metric for the terminal: "-" for null, yes/no, integers as such, numbers with `prec` decimals.
std::string fmt(const nlohmann::json& v, int prec = 4);

// The lines `run` prints about a finished run.
// A number with `prec` decimals, or "-" when it is not finite (a distance never observed).
std::string fixed(double v, int prec = 4);
void print_summary(const RunMetrics& metrics, const std::string& out);

// Progress of one run on stderr, a step observer (a bar on a terminal, a line every 10 %
// otherwise; add it last to RunOptions::observers), nullptr when quiet; and of a batch.
std::unique_ptr<StepObserver> progress_printer(bool quiet);
std::function<void(size_t, size_t)> batch_progress(bool quiet);

// "a,,b" -> {a, b}
std::vector<std::string> split_list(const std::string& s);

// results/<scene>[-<controller>]-seed<N><suffix>
std::string default_out(const SceneArgs& a, const LoadedScene& scene, const std::string& suffix);

// Runs scripts/figures.py on a result folder; kOk or kFigures.
int make_figures(const std::string& dir);

// "error: WHAT" on stderr; returns `code`.
int report(const std::exception& e, int code);
// Runs `body` and maps its exceptions to the exit codes.
int run_guarded(const std::function<int()>& body);

}  // namespace gibbsflock::cli
