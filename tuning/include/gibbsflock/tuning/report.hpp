// report.md (default vs tuned, training and held-out seeds, every metric) and
// the tuned controller preset's YAML.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "gibbsflock/config.hpp"
#include "gibbsflock/tuning/objective.hpp"
#include "gibbsflock/tuning/space.hpp"

namespace gibbsflock::tuning {

struct ReportSide {
  std::vector<MetricValues> runs;
  Score score;
};

struct ReportInput {
  std::string scene_file, scene_name, controller, command, backend, objective_file, space_file, out_dir;
  std::string preset_name;  // e.g. grf_heuristic_tuned
  std::vector<std::string> notes;
  int budget = 0, evaluations = 0, simulated = 0, recorded = 0, best_index = -1;
  double wall_seconds = 0.0;
  bool interrupted = false;
  Objective objective;
  SearchSpace space;
  std::vector<double> tuned;  // physical values
  std::vector<uint64_t> seeds, holdout;
  ReportSide default_train, tuned_train, default_hold, tuned_hold;
};

std::string report_markdown(const ReportInput& in);

// Seeds as text: 1-4,7,9-10.
std::string seeds_compact(const std::vector<uint64_t>& seeds);

// Mean and sample standard deviation of one metric over runs (NaNs skipped; count of finite values).
struct MeanStd {
  double mean = 0, std = 0;
  int n = 0;
};
MeanStd mean_std(const std::vector<MetricValues>& runs, const std::string& metric);

}  // namespace gibbsflock::tuning
