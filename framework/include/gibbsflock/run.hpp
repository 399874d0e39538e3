// One run of a scene into a result folder: config.yaml (effective), scene.json
// (geometry), reference_<group>.csv, trajectory.csv, metrics.json and
// status.json. A failed run leaves status.json = failed and no metrics.json.
#pragma once
#include <functional>
#include <string>

#include "gibbsflock/metrics.hpp"
#include "gibbsflock/registry.hpp"
#include "gibbsflock/scene.hpp"
#include "gibbsflock/transport.hpp"

namespace gibbsflock {

// A problem with the output folder (exists, not writable).
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RunOptions {
  std::string out_dir;
  bool force = false;     // replace an existing result folder
  int threads = 1;
  // Where the commands come from (not owned); nullptr: in-process controllers (`run`).
  CommandTransport* transport = nullptr;
  // Called every step with (step, total); for progress display.
  std::function<void(int64_t, int64_t)> progress;
};

struct RunResult {
  bool success = false;  // the scene's success rule
  RunMetrics metrics;
  std::string metrics_json;  // metrics.json as written
  std::string out_dir;
};

// Prepares the folder: refuses an existing non-empty folder without `force`
// and checks that it can be written. Throws OutputError.
void prepare_output_dir(const std::string& dir, bool force);
// The same refusals without touching anything (called before a run is built).
void check_output_dir(const std::string& dir, bool force);

// Runs the scene. Throws ConfigError (bad scene), RunError (fault during the
// run; the folder is marked failed) or OutputError.
RunResult run_scene(const LoadedScene& scene, const Registry& registry, const RunOptions& options);

// Writes text atomically (temporary file, then rename).
void write_file_atomic(const std::string& path, const std::string& text);

}  // namespace gibbsflock
