// One run of a scene, in memory, with sinks: a result folder (config.yaml
// (effective), scene.json (geometry), reference_<group>.csv, trajectory.csv,
// distances.csv, metrics.json, status.json), the trajectory in memory, both or
// neither. The command line, compare, sweep and tune all call run_scene.
#pragma once
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "gibbsflock/errors.hpp"
#include "gibbsflock/metrics.hpp"
#include "gibbsflock/recorder.hpp"
#include "gibbsflock/registry.hpp"
#include "gibbsflock/scene.hpp"
#include "gibbsflock/step.hpp"
#include "gibbsflock/transport.hpp"

namespace gibbsflock {

class SceneRuntime;

struct RunOptions {
  // Sink: a result folder (empty: none). An existing non-empty folder is refused unless `force`.
  std::string out_dir;
  bool force = false;
  // Sink: the trajectory in memory (RunResult::trajectory), every output.record_every steps.
  bool keep_trajectory = false;
  int threads = 1;
  // Where the commands come from (not owned); nullptr: from this process, as `commands` says.
  CommandTransport* transport = nullptr;
  // Without a transport: the in-process controllers (`run`) or one RobotNode per robot (`run --commands nodes`).
  CommandSourceKind commands = CommandSourceKind::kInProcess;
  // `run --check-plugins`: SimulationOptions::check_plugins (in-process controllers only).
  bool check_plugins = false;
  // More step observers (not owned; e.g. a progress display), called after the built-in ones, in this order.
  std::vector<StepObserver*> observers;
};

struct RunResult {
  bool success = false;  // the scene's success rule
  RunMetrics metrics;
  std::string metrics_json;  // metrics.json as written
  std::string out_dir;       // empty without a folder sink
  Trajectory trajectory;     // empty unless keep_trajectory
};

// Prepares the folder: refuses an existing non-empty folder without `force`
// and checks that it can be written. Throws OutputError.
void prepare_output_dir(const std::string& dir, bool force);
// The same refusals without touching anything (called before a run is built).
void check_output_dir(const std::string& dir, bool force);
// Bytes a run's folder will need at least (trajectory.csv and distances.csv at the scene's
// record_every); used to refuse, before it starts, a run whose recording cannot fit.
uint64_t projected_recording_bytes(const LoadedScene& scene);

// Runs the scene. Throws ConfigError (bad scene), RunError (fault during the run; the folder is
// marked failed), OutputError (the folder, a write, free space) or RunInterrupted (SIGINT/SIGTERM;
// the folder is marked interrupted with the last step and keeps the partial recordings).
RunResult run_scene(const LoadedScene& scene, const Registry& registry, const RunOptions& options);

// reference_<group>.csv: t, p, v every dt up to t_end (a run's folder and `plan`); `length`, when
// given, gets the path's length from the reference's point at t = 0.
std::string reference_csv(const Reference& reference, double dt, double t_end, double* length = nullptr);

// scene.json: the arena, obstacles, openings and groups of a built scene, for figures and the replay.
std::string scene_geometry_json(const SceneRuntime& scene);

// Writes text atomically (temporary file, then rename). Throws OutputError.
void write_file_atomic(const std::string& path, const std::string& text);
// A whole file's bytes; empty when it cannot be read.
std::string read_file_text(const std::string& path);

}  // namespace gibbsflock
