// The tuning library's part of the command line: `gibbsflock tune` and
// `gibbsflock compare --tuned` (registered by register_cli_commands, which
// tuning/CMakeLists.txt declares to framework/cli).
#include <CLI/CLI.hpp>
#include <memory>

#include "gibbsflock/cli/command.hpp"
#include "gibbsflock/cli/common.hpp"
#include "gibbsflock/params.hpp"
#include "gibbsflock/tuning/tune.hpp"

namespace gibbsflock::tuning {

namespace {

void add_tune_options(CLI::App& tune, TuneOptions& o) {
  tune.add_option("scene", o.scene, "scene YAML file")->required();
  tune.add_option("--controller", o.controller, "controller preset (default: the space's `preset:`)");
  tune.add_option("--set", o.sets, "override PATH=VALUE before tuning; repeatable")->take_all();
  tune.add_option("--space", o.space, "search space YAML (or a shipped one: grf_heuristic, olfati_saber, vasarhelyi)")
      ->required();
  tune.add_option("--objective", o.objective, "objective YAML (default: tuning/objectives/default.yaml)");
  tune.add_option("--backend", o.backend, "nlopt (GN_CRS2_LM then LN_SBPLX), nlopt:ALGO, nlopt:ALGO+LOCAL or ceres");
  tune.add_option("--budget", o.budget, "evaluations (each = one run per training seed), default 200")
      ->check(CLI::PositiveNumber);
  tune.add_option("--seeds", o.seeds, "training seeds, the same for every evaluation (default 1-4)");
  tune.add_option("--holdout", o.holdout, "held-out seeds for the final report (default 11-20; none to skip)");
  tune.add_option("--threads", o.threads, "runs in parallel (default: all cores)")->check(CLI::PositiveNumber);
  tune.add_option("--out", o.out, "tuning folder: tuning.json, report.md, controllers/, fig_convergence.png")->required();
  tune.add_flag("--force", o.force, "start over in an existing tuning folder");
  tune.add_flag("--resume", o.resume, "continue from DIR/tuning.json (recorded evaluations are re-used)");
  // The backends' own settings, a section of their own in --help (check_backend_options refuses the other's).
  CLI::Option_group* backend = tune.add_option_group("Backend options");
  backend->add_option("--tuner-seed", o.tuner_seed, "seed of the optimiser's random numbers (nlopt_srand), default 1");
  backend->add_option("--polish-fraction", o.polish_fraction, "two-stage NLopt: budget share of the local stage (0.25)");
  backend->add_option("--initial-step", o.initial_step, "local NLopt: initial step in the unit cube (0.1)");
  backend->add_option("--ceres-step", o.ceres_step, "Ceres central differences: step as a fraction of each range (1e-2)");
  backend->add_option("--population", o.population, "NLopt population (0: the algorithm's default)")
      ->check(CLI::NonNegativeNumber);
  tune.add_flag("--quiet", o.quiet, "no progress line");
  tune.add_flag("!--no-figures", o.figures, "skip fig_convergence.png");
}

// Options of the other backend would be ignored (and yet block a resume): refuse them.
void check_backend_options(const CLI::App& tune, const TuneOptions& o) {
  const bool ceres = o.backend == "ceres";
  const char* nlopt_only[] = {"--tuner-seed", "--polish-fraction", "--initial-step", "--population"};
  for (const char* opt : nlopt_only)
    if (ceres && tune.count(opt))
      throw ConfigError(SourceLoc{opt, 0, 0}, "", std::string(opt) + " is an NLopt option; --backend ceres does not use it");
  if (!ceres && tune.count("--ceres-step"))
    throw ConfigError(SourceLoc{"--ceres-step", 0, 0}, "", "--ceres-step is a Ceres option; use it with --backend ceres");
  if (tune.count("--polish-fraction") && o.backend != "nlopt" && !o.backend.empty())
    throw ConfigError(SourceLoc{"--polish-fraction", 0, 0}, "",
                      "--polish-fraction splits the default two-stage NLopt backend; --backend " + o.backend +
                          " names its own stages");
}

cli::Command tune_command() {
  return cli::options_command<TuneOptions>(
      "tune", "tune a controller's gains on a scene (NLopt or Ceres); docs/tuning.md", cli::kOrderTune,
      [](CLI::App& cmd, TuneOptions& o) {
        o.threads = cli::default_threads();
        add_tune_options(cmd, o);
      },
      [](const CLI::App& cmd, TuneOptions& o, cli::Context& ctx) {
        check_backend_options(cmd, o);
        for (int a = 0; a < ctx.argc; ++a) o.command_line += (a ? " " : "") + std::string(a ? ctx.argv[a] : "gibbsflock");
        return run_tune(o, ctx.registry);
      });
}

cli::TunedControllers compare_tuned(const std::vector<std::string>& dirs, std::vector<std::string>& controllers) {
  TunedComparison t = add_tuned_controllers(dirs, controllers);
  return cli::TunedControllers{std::move(t.preset_files), std::move(t.group_controllers), std::move(t.sources)};
}

}  // namespace

void register_cli_commands(cli::CommandList& list) {
  list.add(tune_command());
  list.set_compare_tuned(compare_tuned);
}

}  // namespace gibbsflock::tuning
