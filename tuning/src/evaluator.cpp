#include "gibbsflock/tuning/evaluator.hpp"

#include <cstring>
#include <filesystem>

#include "gibbsflock/batch.hpp"
#include "gibbsflock/run.hpp"

namespace fs = std::filesystem;

namespace gibbsflock::tuning {

std::vector<uint64_t> point_key(const Point& u) {
  std::vector<uint64_t> b(u.size());
  for (size_t i = 0; i < u.size(); ++i) {
    const double v = u[i] == 0.0 ? 0.0 : u[i];
    std::memcpy(&b[i], &v, sizeof v);
  }
  return b;
}

SimulationProblem::SimulationProblem(const EvaluationSetup& setup, Registry& registry, std::vector<uint64_t> seeds,
                                     int threads)
    : setup_(setup), registry_(registry), seeds_(std::move(seeds)), threads_(std::max(1, threads)) {}

SceneOptions SimulationProblem::options_for(const std::vector<Override>& extra, uint64_t seed) const {
  SceneOptions o = setup_.base;
  for (const auto& e : extra) o.overrides.push_back(e);
  o.seed = seed;
  return o;
}

PointResult SimulationProblem::result_of(const PointDetail& d) const {
  PointResult r;
  if (!d.error.empty() || d.seeds.size() != seeds_.size()) {
    r.ok = false;
    r.value = kFailedValue;
    return r;
  }
  r.value = d.score.objective;
  for (const auto& m : d.seeds) r.residuals.push_back(residuals(setup_.objective, m));
  return r;
}

void SimulationProblem::preload(const std::vector<PointDetail>& recorded) {
  for (const auto& d : recorded) details_[point_key(d.u)] = d;
}

const PointDetail* SimulationProblem::detail(const Point& u) const {
  const auto it = details_.find(point_key(u));
  return it == details_.end() ? nullptr : &it->second;
}

std::vector<PointResult> SimulationProblem::evaluate(const std::vector<Point>& xs) {
  std::vector<PointResult> out(xs.size());
  std::vector<size_t> todo;
  for (size_t i = 0; i < xs.size(); ++i) {
    if (const PointDetail* d = detail(xs[i])) {
      out[i] = result_of(*d);
      ++recorded_hits_;
    } else {
      todo.push_back(i);
    }
  }
  if (todo.empty()) return out;
  const auto t0 = std::chrono::steady_clock::now();
  // Scenes first (serially: loading may touch the registry), then every run of every point in one batch,
  // with no sink: an evaluation needs the metrics only.
  std::vector<PointDetail> details(todo.size());
  std::vector<BatchJob> jobs;
  std::vector<std::pair<size_t, size_t>> owner;  // job -> (todo slot, seed slot)
  for (size_t k = 0; k < todo.size(); ++k) {
    details[k].u = xs[todo[k]];
    const auto overrides = setup_.space.overrides(xs[todo[k]]);
    std::vector<BatchJob> mine;
    try {
      for (size_t s = 0; s < seeds_.size(); ++s)
        mine.push_back(BatchJob{load_scene(setup_.scene_file, options_for(overrides, seeds_[s]), registry_), ""});
    } catch (const ConfigError& e) {
      details[k].error = e.what();
      continue;
    }
    for (size_t s = 0; s < mine.size(); ++s) {
      owner.emplace_back(k, s);
      jobs.push_back(std::move(mine[s]));
    }
  }
  auto collect = [&](const std::vector<BatchJob>& js, const std::vector<std::pair<size_t, size_t>>& own) {
    const auto results = run_batch(js, registry_, threads_, true, {});
    for (size_t j = 0; j < results.size(); ++j) {
      PointDetail& d = details[own[j].first];
      if (d.seeds.size() < seeds_.size()) d.seeds.resize(seeds_.size());
      d.seeds[own[j].second] = extract_metrics(results[j].metrics, setup_.facts);
    }
  };
  if (!jobs.empty()) {
    try {
      collect(jobs, owner);
    } catch (const RunErrorInBatch&) {
      // A run failed (a fault of the candidate, e.g. a plugin rejected the values): find which point, one at a time.
      for (size_t k = 0; k < details.size(); ++k) {
        if (!details[k].error.empty()) continue;
        std::vector<BatchJob> js;
        std::vector<std::pair<size_t, size_t>> own;
        for (size_t j = 0; j < jobs.size(); ++j)
          if (owner[j].first == k) {
            js.push_back(jobs[j]);
            own.push_back(owner[j]);
          }
        details[k].seeds.clear();
        try {
          collect(js, own);
        } catch (const RunErrorInBatch& e) {
          details[k].seeds.clear();
          details[k].error = e.what();
        }
      }
    }
  }
  for (size_t k = 0; k < todo.size(); ++k) {
    PointDetail& d = details[k];
    if (d.error.empty()) d.score = score(setup_.objective, d.seeds);
    else d.seeds.clear();
    details_[point_key(d.u)] = d;
    out[todo[k]] = result_of(d);
  }
  simulated_points_ += static_cast<int>(todo.size());
  simulated_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

std::vector<std::vector<MetricValues>> SimulationProblem::run_configs(const std::vector<std::vector<Override>>& extra,
                                                                    const std::vector<std::string>& labels,
                                                                    const std::vector<uint64_t>& seeds,
                                                                    const std::string& out_root) {
  std::vector<BatchJob> jobs;
  for (size_t c = 0; c < extra.size(); ++c)
    for (uint64_t seed : seeds) {
      BatchJob job{load_scene(setup_.scene_file, options_for(extra[c], seed), registry_), ""};
      job.out_dir = (fs::path(out_root) / labels[c] / ("seed" + std::to_string(seed))).string();
      jobs.push_back(std::move(job));
    }
  const auto results = run_batch(jobs, registry_, threads_, true, {});
  std::vector<std::vector<MetricValues>> out(extra.size());
  size_t j = 0;
  for (size_t c = 0; c < extra.size(); ++c)
    for (size_t s = 0; s < seeds.size(); ++s) out[c].push_back(extract_metrics(results[j++].metrics, setup_.facts));
  return out;
}

}  // namespace gibbsflock::tuning
