// What the subcommands share (gibbsflock/cli/common.hpp).
#include "gibbsflock/cli/common.hpp"

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "gibbsflock/batch.hpp"
#include "gibbsflock/config.hpp"
#include "gibbsflock/registry.hpp"
#include "gibbsflock/run.hpp"
#include "gibbsflock/simulator.hpp"

extern char** environ;

namespace fs = std::filesystem;

namespace gibbsflock::cli {

void add_scene_args(CLI::App* cmd, SceneArgs& a, bool required) {
  auto* opt = cmd->add_option("scene", a.file, "scene YAML file");
  if (required) opt->required();
  cmd->add_option("--controller", a.controller, "controller preset for every group (e.g. grf_heuristic)");
  cmd->add_option("--set", a.sets, "override PATH=VALUE (e.g. groups.*.controller.sampler.k_u=0.3); repeatable")
      ->take_all();
  // Read as text: CLI11 would clamp a number above int64's range instead of refusing it.
  cmd->add_option_function<std::string>(
         "--seed",
         [&a](const std::string& text) {
           std::vector<uint64_t> one;
           try {
             one = parse_seeds(text);
           } catch (const ConfigError& e) {
             throw CLI::ValidationError("--seed", e.bare_message());
           }
           if (one.size() != 1 || text.find_first_not_of("0123456789") != std::string::npos)
             throw CLI::ValidationError("--seed", "expected one seed, a whole number from 0 to " +
                                                      std::to_string(std::numeric_limits<int64_t>::max()));
           a.seed = static_cast<int64_t>(one[0]);
         },
         "seed (overrides the scene's)")
      ->type_name("SEED");
}

SceneOptions scene_options(const SceneArgs& a) {
  SceneOptions o;
  o.controller = a.controller;
  for (const auto& s : a.sets) o.overrides.push_back(parse_override(s));
  if (a.seed >= 0) o.seed = static_cast<uint64_t>(a.seed);
  return o;
}

Registry make_registry(const std::vector<std::string>& plugin_paths) {
  for (const auto& d : plugin_paths)
    if (!fs::is_directory(d)) throw ConfigError(SourceLoc{"--plugin-path " + d, 0, 0}, "", "no such folder");
  Registry r;
  r.load_directories(Registry::default_search_path(plugin_paths));
  return r;
}

int default_threads() { return static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

std::string fmt(const nlohmann::json& v, int prec) {
  if (v.is_null()) return "-";
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (v.is_number_integer()) return std::to_string(v.get<int64_t>());
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", prec, v.get<double>());
  return buf;
}

std::string fixed(double v, int prec) {
  if (!std::isfinite(v)) return "-";  // a distance never observed
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", prec, v);
  return buf;
}

void print_summary(const RunMetrics& m, const std::string& out) {
  const auto events = [&](SafetyRule r) { return std::to_string(m.collisions[static_cast<size_t>(r)].events); };
  std::cout << "result: " << out << "\n";
  std::cout << "success: " << (m.success ? "yes" : "no") << "   collision events: inter-robot " << events(kInterRobot)
            << ", static " << events(kStatic) << ", dynamic " << events(kDynamic) << ", arena " << events(kArena) << "\n";
  const OverallResult& o = m.overall;
  std::cout << "r_dev " << fixed(o.r_dev) << " m   u_avg " << fixed(o.u_avg) << " m/s^2   L_avg " << fixed(o.L_avg, 2)
            << " m   r_static_min " << fixed(o.r_static_min) << " m   r_dynamic_min " << fixed(o.r_dynamic_min)
            << " m   r_inter_min " << fixed(o.r_inter_min) << " m\n";
  std::cout << "t_cal_avg " << fixed(m.timing.t_cal_avg, 6) << " s/step   real-time factor "
            << fixed(m.timing.real_time_factor, 1) << "   candidates/robot-step "
            << fixed(m.controller_stats.candidates_per_robot_step, 1) << "   iterations/robot-step "
            << fixed(m.controller_stats.iterations_per_robot_step, 2) << "\n";
}

namespace {
// The progress of one run after each step: k of n steps done.
class ProgressPrinter : public StepObserver {
 public:
  ProgressPrinter() : tty_(isatty(STDERR_FILENO)) {}
  void on_step(const Simulation& sim, const StepView& step) override { print(step.step + 1, sim.total_steps()); }

 private:
  void print(int64_t k, int64_t n) {
    const int pct = static_cast<int>(100 * k / std::max<int64_t>(1, n));
    if (tty_) {
      if (pct == last_ && k != n) return;
      last_ = pct;
      const int width = 40, fill = pct * width / 100;
      std::cerr << "\r[" << std::string(static_cast<size_t>(fill), '#') << std::string(static_cast<size_t>(width - fill), ' ')
                << "] " << pct << "% step " << k << "/" << n << (k == n ? "\n" : "") << std::flush;
    } else if (pct / 10 != last_ / 10 || k == n) {
      last_ = pct;
      std::cerr << "progress: " << pct << "% (step " << k << "/" << n << ")\n";
    }
  }
  bool tty_;
  int last_ = -1;
};
}  // namespace

std::unique_ptr<StepObserver> progress_printer(bool quiet) {
  if (quiet) return nullptr;
  return std::make_unique<ProgressPrinter>();
}

std::function<void(size_t, size_t)> batch_progress(bool quiet) {
  if (quiet) return {};
  return [](size_t d, size_t n) { std::cerr << "runs: " << d << "/" << n << " done\n"; };
}

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string part;
  while (std::getline(ss, part, ','))
    if (!part.empty()) out.push_back(part);
  return out;
}

std::string default_out(const SceneArgs& a, const LoadedScene& scene, const std::string& suffix) {
  return "results/" + scene.params.get_string("name") + (a.controller.empty() ? "" : "-" + a.controller) + "-seed" +
         std::to_string(scene.params.get_int("seed")) + suffix;
}

namespace {

// The figure script: beside the sources, or in the installed share folder.
std::string figure_script() {
  for (const std::string& p : {std::string(GIBBSFLOCK_SOURCE_DIR) + "/scripts/figures.py",
                               std::string(GIBBSFLOCK_SHARE_DIR) + "/scripts/figures.py"})
    if (fs::exists(p)) return p;
  return "";
}

// Runs argv[0] with these arguments and waits, as std::system would (SIGINT and SIGQUIT go to the
// child only); true when it ran and exited with 0.
bool run_program(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  struct sigaction ignore = {}, old_int = {}, old_quit = {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  sigaction(SIGINT, &ignore, &old_int);
  sigaction(SIGQUIT, &ignore, &old_quit);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t defaults;
  sigemptyset(&defaults);
  if (old_int.sa_handler != SIG_IGN) sigaddset(&defaults, SIGINT);
  if (old_quit.sa_handler != SIG_IGN) sigaddset(&defaults, SIGQUIT);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF);
  pid_t pid = -1;
  int status = -1;
  const bool started = posix_spawn(&pid, argv[0], nullptr, &attr, argv.data(), environ) == 0;
  posix_spawnattr_destroy(&attr);
  if (started)
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGQUIT, &old_quit, nullptr);
  return started && WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

template <class E>
bool is(const std::exception& e) {
  return dynamic_cast<const E*>(&e) != nullptr;
}

// The exit code of an error (common.hpp's Exit).
int exit_code(const std::exception& e) {
  if (is<ConfigError>(e)) return kBadInput;
  if (is<RunInterrupted>(e)) return kInterrupted;
  if (is<PluginLoadError>(e)) return kPluginLoad;
  if (is<OutputError>(e)) return kOutput;
  return kRunFault;  // RunError, RunErrorInBatch and any other failure
}

}  // namespace

int make_figures(const std::string& dir) {
  const std::string script = figure_script();
  if (script.empty()) {
    std::cerr << "error: scripts/figures.py not found; no figures written (use --no-figures to skip)\n";
    return kFigures;
  }
  const std::string python = "/usr/bin/python3";
  if (!run_program({python, script, dir})) {
    std::cerr << "error: the figure script failed (" << python << " '" << script << "' '" << dir
              << "'); the metrics are complete, the figures are not\n";
    return kFigures;
  }
  std::cout << "figures: " << dir << "/fig_*.png\n";
  return kOk;
}

int report(const std::exception& e, int code) {
  std::cerr << "error: " << e.what() << "\n";
  return code;
}

int run_guarded(const std::function<int()>& body) {
  try {
    return body();
  } catch (const std::exception& e) {
    return report(e, exit_code(e));
  }
}

}  // namespace gibbsflock::cli
