// Many runs at once: comparisons of controllers over seeds, and parameter
// sweeps. Runs go in parallel across a pool of threads (each run single-
// threaded, so the results are those of `run` with --threads 1).
#pragma once
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "gibbsflock/run.hpp"

namespace gibbsflock {

// A run of a batch failed; the message names its folder.
class RunErrorInBatch : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// "1-10", "1,3,5", "1-3,7" -> seeds. Throws ConfigError on bad text.
std::vector<uint64_t> parse_seeds(const std::string& text);

struct BatchJob {
  LoadedScene scene;
  std::string out_dir;  // the run's result folder; empty: none (the metrics only, e.g. tuning)
};

// Runs every job; results in job order. A job that fails is reported with its
// folder (without one: its scene and seed) and the first failure is rethrown
// after all jobs have finished. On
// SIGINT/SIGTERM no further job starts, running ones end interrupted, and
// RunInterrupted is thrown (its step: the number of jobs finished).
std::vector<RunResult> run_batch(const std::vector<BatchJob>& jobs, const Registry& registry, int parallel, bool force,
                                 const std::function<void(size_t done, size_t total)>& progress);

// The metrics the comparison and sweep tables aggregate (mean, std over seeds).
const std::vector<std::string>& summary_metrics();
// The summary metrics of one run (NaN where not measured).
std::vector<std::pair<std::string, double>> summary_of(const RunMetrics& metrics);

struct ComparisonInput {
  std::string scene_name;
  std::vector<uint64_t> seeds;
  std::vector<std::string> controllers;  // labels, in order
  // results[c][s] for controller c and seed s, with the run's folder relative to the comparison folder.
  std::vector<std::vector<RunResult>> results;
  std::vector<std::vector<std::string>> dirs;
};
// Writes comparison.json and comparison.md into `out`.
void write_comparison(const std::string& out, const ComparisonInput& in);

struct SweepInput {
  std::string scene_name;
  std::string parameter;
  std::vector<std::string> values;
  std::vector<uint64_t> seeds;
  std::vector<std::vector<RunResult>> results;  // [value][seed]
  std::vector<std::vector<std::string>> dirs;
};
void write_sweep(const std::string& out, const SweepInput& in);

}  // namespace gibbsflock
