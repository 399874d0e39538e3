// gibbsflock compare SCENE --controllers A,B,... [--tuned DIRS] [--seeds S]: controllers side by side.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "experiments.hpp"
#include "gibbsflock/registry.hpp"
#include "gibbsflock/run.hpp"

namespace fs = std::filesystem;

namespace gibbsflock::cli {

namespace {

struct CompareArgs {
  SceneArgs scene;
  ComparisonSpec spec{"", "", "1"};
  std::string out;
  bool force = false, quiet = false, no_figures = false;
  int parallel = default_threads();
};

void add_compare_options(CLI::App& compare, CompareArgs& a) {
  add_scene_args(&compare, a.scene);
  compare.add_option("--controllers", a.spec.controllers, "comma-separated presets, e.g. grf_heuristic,olfati_saber");
  compare.add_option("--tuned", a.spec.tuned, "comma-separated `gibbsflock tune` folders: adds each tuned preset "
                                              "(e.g. grf_heuristic_tuned; two tunes of one controller are told apart "
                                              "by their folder's name) beside its default");
  compare.add_option("--seeds", a.spec.seeds, "seeds, e.g. 1-10 or 1,3,5 (default 1)");
  compare.add_option("--out", a.out, "comparison folder (default results/compare-<scene>)");
  compare.add_option("--threads", a.parallel, "runs in parallel (each run single-threaded)")->check(CLI::PositiveNumber);
  compare.add_flag("--force", a.force, "replace existing result folders");
  compare.add_flag("--quiet", a.quiet, "no progress output");
  compare.add_flag("--no-figures", a.no_figures, "skip the figures");
}

int run_compare(const CompareArgs& a, const Context& ctx) {
  ComparisonPlan plan = expand_comparison(a.scene, a.spec, ctx);
  ComparisonInput& in = plan.input;
  const std::string out = a.out.empty() ? "results/compare-" + in.scene_name : a.out;
  prepare_output_dir(out, a.force);
  assign_comparison_dirs(plan, out);
  if (!a.quiet)
    for (const auto& [label, file] : plan.tuned.sources) std::cerr << "compare: " << label << " = " << file << "\n";
  const auto results = run_batch(plan.jobs, ctx.registry, a.parallel, a.force, batch_progress(a.quiet));
  in.results = by_row(results, in.controllers.size(), in.seeds.size());
  write_comparison(out, in);
  std::ifstream md(fs::path(out) / "comparison.md");
  std::cout << md.rdbuf() << "\ncomparison: " << out << "/comparison.json, comparison.md\n";
  return a.no_figures ? kOk : make_figures(out);
}

}  // namespace

Command compare_command() {
  return options_command<CompareArgs>("compare", "run several controllers on the same scene and seeds, side by side",
                                      kOrderCompare, add_compare_options, run_compare);
}

}  // namespace gibbsflock::cli
