// The batches behind `run --sweep` and `compare`: one job per value (or controller)
// and seed, their folders inside the experiment's folder, and the results in the
// [value][seed] order the tables read.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "gibbsflock/batch.hpp"
#include "gibbsflock/cli/command.hpp"
#include "gibbsflock/cli/common.hpp"

namespace gibbsflock::cli {

// --sweep PATH=V1,V2,... (PATH `scene`: V are scene files), its labels and seeds.
struct SweepSpec {
  std::string sweep;       // the --sweep text
  std::string labels;      // --sweep-labels
  std::string label_name;  // --sweep-name
  std::string seeds;       // --seeds ("": the scene's)
};
struct SweepPlan {
  std::vector<BatchJob> jobs;  // [value][seed], folders not set yet
  SweepInput input;            // without results and folders
};
// One loaded scene per value and seed; throws ConfigError.
SweepPlan expand_sweep(const SceneArgs& base, const SweepSpec& spec, Registry& registry);
// Each job's folder: OUT/value<V>/seed<N>.
void assign_sweep_dirs(SweepPlan& plan, const std::string& out);

// compare --controllers A,B --tuned DIRS --seeds S
struct ComparisonSpec {
  std::string controllers;  // --controllers
  std::string tuned;        // --tuned
  std::string seeds;        // --seeds
};
struct ComparisonPlan {
  std::vector<BatchJob> jobs;  // [controller][seed], folders not set yet
  ComparisonInput input;       // without results and folders
  TunedControllers tuned;      // what --tuned added
};
// One loaded scene per controller and seed; throws ConfigError.
ComparisonPlan expand_comparison(const SceneArgs& base, const ComparisonSpec& spec, const Context& ctx);
// Each job's folder: OUT/<controller>/seed<N>.
void assign_comparison_dirs(ComparisonPlan& plan, const std::string& out);

// Results in job order -> [row][seed] with `seeds` results per row.
std::vector<std::vector<RunResult>> by_row(const std::vector<RunResult>& results, size_t rows, size_t seeds);

}  // namespace gibbsflock::cli
