// The batches behind `run --sweep` and `compare` (experiments.hpp).
#include "experiments.hpp"

#include <filesystem>

#include "gibbsflock/config.hpp"
#include "gibbsflock/registry.hpp"

namespace fs = std::filesystem;

namespace gibbsflock::cli {

SweepPlan expand_sweep(const SceneArgs& base, const SweepSpec& spec, Registry& registry) {
  const std::string& sweep = spec.sweep;
  const auto eq = sweep.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError(SourceLoc{"--sweep " + sweep, 0, 0}, "", "expected PATH=V1,V2,...");
  const std::string path = sweep.substr(0, eq);
  const auto values = split_list(sweep.substr(eq + 1));
  // `scene=A.yaml,B.yaml` sweeps over scene files (e.g. the scalability family).
  const bool over_scenes = path == "scene";
  const auto labels = spec.labels.empty() ? values : split_list(spec.labels);
  if (labels.size() != values.size())
    throw ConfigError(SourceLoc{"--sweep-labels " + spec.labels, 0, 0}, "", "needs one label per sweep value");
  if (values.empty()) throw ConfigError(SourceLoc{"--sweep " + sweep, 0, 0}, "", "no values given");
  std::vector<uint64_t> seeds;
  if (!spec.seeds.empty()) seeds = parse_seeds(spec.seeds);
  SweepPlan plan;
  SweepInput& in = plan.input;
  in.parameter = spec.label_name.empty() ? path : spec.label_name;
  in.values = labels;
  const std::vector<uint64_t> ss = seeds.empty() ? std::vector<uint64_t>{0} : seeds;
  for (const auto& v : values)
    for (uint64_t seed : ss) {
      SceneArgs a = base;
      if (over_scenes) a.file = v;
      else a.sets.push_back(path + "=" + v);
      if (!seeds.empty()) a.seed = static_cast<int64_t>(seed);
      BatchJob job{load_scene(a.file, scene_options(a), registry), ""};
      in.scene_name = job.scene.params.get_string("name");
      if (in.seeds.size() < ss.size()) in.seeds.push_back(static_cast<uint64_t>(job.scene.params.get_int("seed")));
      plan.jobs.push_back(std::move(job));
    }
  return plan;
}

void assign_sweep_dirs(SweepPlan& plan, const std::string& out) {
  SweepInput& in = plan.input;
  in.dirs.assign(in.values.size(), {});
  size_t k = 0;
  for (size_t v = 0; v < in.values.size(); ++v)
    for (uint64_t seed : in.seeds) {
      const std::string rel = "value" + std::to_string(v) + "/seed" + std::to_string(seed);
      plan.jobs[k++].out_dir = (fs::path(out) / rel).string();
      in.dirs[v].push_back(rel);
    }
}

namespace {

// --controllers plus what --tuned adds, each once.
std::vector<std::string> compared_controllers(const ComparisonSpec& spec, const Context& ctx, TunedControllers& tuned) {
  auto controllers = split_list(spec.controllers);
  if (!spec.tuned.empty()) {
    if (!ctx.commands.compare_tuned()) throw ConfigError(SourceLoc{"--tuned", 0, 0}, "", kNoTuningBuild);
    tuned = ctx.commands.compare_tuned()(split_list(spec.tuned), controllers);
  }
  if (controllers.empty()) throw ConfigError(SourceLoc{"--controllers", 0, 0}, "", "no controller given");
  for (size_t a = 0; a < controllers.size(); ++a)
    for (size_t b = a + 1; b < controllers.size(); ++b)
      if (controllers[a] == controllers[b])
        throw ConfigError(SourceLoc{"--controllers", 0, 0}, "", "controller '" + controllers[a] + "' is listed twice");
  return controllers;
}

}  // namespace

ComparisonPlan expand_comparison(const SceneArgs& base, const ComparisonSpec& spec, const Context& ctx) {
  ComparisonPlan plan;
  const auto controllers = compared_controllers(spec, ctx, plan.tuned);
  const auto seeds = parse_seeds(spec.seeds);
  const TunedControllers& tuned = plan.tuned;
  std::string scene_name;
  for (const auto& c : controllers)
    for (uint64_t seed : seeds) {
      SceneArgs a = base;
      a.controller = c;
      a.seed = static_cast<int64_t>(seed);
      SceneOptions o = scene_options(a);
      o.preset_files = tuned.preset_files;
      if (const auto g = tuned.group_controllers.find(c); g != tuned.group_controllers.end()) o.group_controllers = g->second;
      BatchJob job{load_scene(a.file, o, ctx.registry), ""};
      scene_name = job.scene.params.get_string("name");
      plan.jobs.push_back(std::move(job));
    }
  plan.input.scene_name = scene_name;
  plan.input.seeds = seeds;
  plan.input.controllers = controllers;
  return plan;
}

void assign_comparison_dirs(ComparisonPlan& plan, const std::string& out) {
  ComparisonInput& in = plan.input;
  size_t k = 0;
  for (const auto& c : in.controllers) {
    in.dirs.emplace_back();
    for (uint64_t seed : in.seeds) {
      const std::string rel = c + "/seed" + std::to_string(seed);
      plan.jobs[k++].out_dir = (fs::path(out) / rel).string();
      in.dirs.back().push_back(rel);
    }
  }
}

std::vector<std::vector<RunResult>> by_row(const std::vector<RunResult>& results, size_t rows, size_t seeds) {
  std::vector<std::vector<RunResult>> out;
  size_t k = 0;
  for (size_t r = 0; r < rows; ++r) {
    out.emplace_back();
    for (size_t s = 0; s < seeds; ++s) out.back().push_back(results[k++]);
  }
  return out;
}

}  // namespace gibbsflock::cli
