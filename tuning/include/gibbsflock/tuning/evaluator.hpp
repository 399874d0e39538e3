// The simulation side of tuning: a point of the unit cube becomes `--set`
// overrides of the scene, one run per seed (the same seeds for every point:
// common random numbers), all runs of a batch in parallel through run_batch,
// with no result folder (an evaluation keeps the metrics only).
#pragma once
#include <chrono>
#include <map>
#include <string>
#include <vector>

#include "gibbsflock/registry.hpp"
#include "gibbsflock/scene.hpp"
#include "gibbsflock/tuning/objective.hpp"
#include "gibbsflock/tuning/optimizer.hpp"
#include "gibbsflock/tuning/space.hpp"

namespace gibbsflock::tuning {

// What one point cost: its per-seed metrics (empty on failure) and score.
struct PointDetail {
  Point u;
  std::vector<MetricValues> seeds;
  Score score;
  std::string error;  // why the point could not be evaluated
};

struct EvaluationSetup {
  std::string scene_file;
  SceneOptions base;  // --controller and the user's --set; the tuned overrides come after them
  SearchSpace space;
  Objective objective;
  SceneFacts facts;
};

class SimulationProblem : public Problem {
 public:
  SimulationProblem(const EvaluationSetup& setup, Registry& registry, std::vector<uint64_t> seeds, int threads);
  int dimension() const override { return static_cast<int>(setup_.space.size()); }
  int residual_blocks() const override { return static_cast<int>(seeds_.size()); }
  int residuals_per_block() const override { return static_cast<int>(residual_count(setup_.objective)); }
  std::vector<PointResult> evaluate(const std::vector<Point>& xs) override;

  // Points recorded by an earlier run (resume): evaluate() returns them without simulating.
  void preload(const std::vector<PointDetail>& recorded);
  const PointDetail* detail(const Point& u) const;
  PointResult result_of(const PointDetail& d) const;

  // Runs arbitrary configurations (no tuned overrides: `extra` only) on `seeds`,
  // writing full result folders under out_root/<label>/seed<N>. Returns [config][seed].
  std::vector<std::vector<MetricValues>> run_configs(const std::vector<std::vector<Override>>& extra,
                                                   const std::vector<std::string>& labels,
                                                   const std::vector<uint64_t>& seeds, const std::string& out_root);

  int simulated_points() const { return simulated_points_; }
  double simulated_seconds() const { return simulated_seconds_; }
  int recorded_hits() const { return recorded_hits_; }
  const std::vector<uint64_t>& seeds() const { return seeds_; }

 private:
  SceneOptions options_for(const std::vector<Override>& extra, uint64_t seed) const;

  EvaluationSetup setup_;
  Registry& registry_;
  std::vector<uint64_t> seeds_;
  int threads_;
  std::map<std::vector<uint64_t>, PointDetail> details_;
  int simulated_points_ = 0;
  int recorded_hits_ = 0;
  double simulated_seconds_ = 0.0;
};

// Exact bit pattern of a point (map key).
std::vector<uint64_t> point_key(const Point& u);

}  // namespace gibbsflock::tuning
