#include "gibbsflock/tuning/tune.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "gibbsflock/batch.hpp"
#include "gibbsflock/config.hpp"
#include "gibbsflock/run.hpp"
#include "gibbsflock/scene.hpp"
#include "gibbsflock/simulator.hpp"
#include "gibbsflock/tuning/evaluator.hpp"
#include "gibbsflock/tuning/objective.hpp"
#include "gibbsflock/tuning/optimizer.hpp"
#include "gibbsflock/tuning/report.hpp"
#include "gibbsflock/tuning/space.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace gibbsflock::tuning {

namespace {

std::atomic<bool> g_interrupt{false};
// First Ctrl-C: stop after the running evaluation and save; a second one quits at once.
extern "C" void on_sigint(int) {
  if (g_interrupt.exchange(true)) _exit(130);
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// FNV-1a: a stable digest of the scene and preset files (resume refuses changed inputs).
std::string digest(const std::vector<std::string>& files) {
  uint64_t h = 1469598103934665603ull;
  for (const auto& f : files) {
    for (unsigned char c : read_text(f) + '\0') {
      h ^= c;
      h *= 1099511628211ull;
    }
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

json metrics_to_json(const MetricValues& m) {
  json j = json::object();
  for (const auto& [k, v] : m) j[k] = std::isfinite(v) ? json(v) : json(nullptr);
  return j;
}

MetricValues metrics_from_json(const json& j) {
  MetricValues m;
  for (const auto& [k, v] : j.items()) m[k] = v.is_number() ? v.get<double>() : NAN;
  return m;
}

json side_json(const std::vector<uint64_t>& seeds, const std::vector<MetricValues>& runs, const Score& s) {
  json j;
  j["objective"] = s.objective;
  j["score"] = s.score;
  j["collided"] = s.collided;
  j["severity"] = s.severity;
  json r = json::array();
  for (size_t i = 0; i < runs.size(); ++i) r.push_back({{"seed", seeds.at(i)}, {"metrics", metrics_to_json(runs[i])}});
  j["runs"] = r;
  return j;
}

std::string duration_text(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = static_cast<long>(s + 0.5);
  char buf[32];
  if (t >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  return buf;
}

std::string preset_base(const TuneOptions& o, const std::string& controller, const LoadedScene& scene) {
  if (!controller.empty()) return controller;
  if (!scene.presets_used.empty()) return fs::path(scene.presets_used.front()).stem().string();
  (void)o;
  return "controller";
}

// Removes what a tune writes (and nothing else) for --force.
void clear_outputs(const fs::path& dir) {
  std::error_code ec;
  for (const char* f : {"tuning.json", "report.md", "fig_convergence.png"}) fs::remove(dir / f, ec);
  for (const char* d : {"holdout", "train", "work"}) fs::remove_all(dir / d, ec);
  if (fs::is_directory(dir / "controllers", ec)) {
    for (const auto& e : fs::directory_iterator(dir / "controllers", ec))
      if (e.path().stem().string().find("_tuned") != std::string::npos) fs::remove(e.path(), ec);
    fs::remove(dir / "controllers", ec);  // only when empty
  }
}

}  // namespace

std::string find_tuning_file(const std::string& sub, const std::string& name) {
  std::error_code ec;
  if (name.find('/') != std::string::npos || fs::is_regular_file(name, ec)) return fs::is_regular_file(name, ec) ? name : "";
  for (const std::string& root : {std::string(GIBBSFLOCK_TUNING_SOURCE_DIR), std::string(GIBBSFLOCK_TUNING_SHARE_DIR)}) {
    for (const std::string& n : {name, name + ".yaml"}) {
      const fs::path p = sub.empty() ? fs::path(root) / n : fs::path(root) / sub / n;
      if (fs::is_regular_file(p, ec)) return p.string();
    }
  }
  return "";
}

int run_tune(const TuneOptions& opt, Registry& registry) {
  const auto t_start = std::chrono::steady_clock::now();
  // --- inputs ---------------------------------------------------------------------------
  if (opt.out.empty()) throw ConfigError(SourceLoc{"--out", 0, 0}, "", "--out DIR is required");
  if (opt.budget < 1) throw ConfigError(SourceLoc{"--budget", 0, 0}, "", "the budget must be at least 1 evaluation");
  if (!(opt.polish_fraction >= 0 && opt.polish_fraction < 1))
    throw ConfigError(SourceLoc{"--polish-fraction", 0, 0}, "", "must be in [0, 1)");
  if (!(opt.initial_step > 0 && opt.initial_step <= 1))
    throw ConfigError(SourceLoc{"--initial-step", 0, 0}, "", "must be in (0, 1]");
  if (!(opt.ceres_step > 0 && opt.ceres_step < 0.5))
    throw ConfigError(SourceLoc{"--ceres-step", 0, 0}, "", "must be in (0, 0.5)");
  const std::string space_file = find_tuning_file("spaces", opt.space);
  if (space_file.empty())
    throw ConfigError(SourceLoc{"--space " + opt.space, 0, 0}, "", "no such search space file (nor a shipped space of that name)");
  const std::string objective_file = find_tuning_file("objectives", opt.objective);
  if (objective_file.empty())
    throw ConfigError(SourceLoc{"--objective " + opt.objective, 0, 0}, "", "no such objective file (nor a shipped objective of that name)");
  const BackendSpec backend = parse_backend(opt.backend);
  const SpaceFile space_spec = parse_space_file(space_file);
  const Objective objective = parse_objective_file(objective_file);
  const std::vector<uint64_t> seeds = parse_seeds(opt.seeds);
  std::vector<uint64_t> holdout;
  if (!opt.holdout.empty() && opt.holdout != "none") holdout = parse_seeds(opt.holdout);
  for (uint64_t h : holdout)
    for (uint64_t s : seeds)
      if (h == s)
        throw ConfigError(SourceLoc{"--holdout " + opt.holdout, 0, 0}, "",
                          "seed " + std::to_string(h) + " is both a training and a held-out seed");

  const std::string controller = !opt.controller.empty() ? opt.controller : space_spec.preset;
  EvaluationSetup setup;
  setup.scene_file = opt.scene;
  setup.base.controller = controller;
  for (const auto& s : opt.sets) setup.base.overrides.push_back(parse_override(s));
  const LoadedScene scene = load_scene(opt.scene, setup.base, registry);
  setup.space = resolve_space(space_spec, scene, registry);
  setup.objective = objective;
  setup.facts = scene_facts(scene);
  const std::string scene_name = scene.params.get_string("name");
  const std::string base_name = preset_base(opt, controller, scene);
  const std::string tuned_name = base_name + "_tuned";
  // The start point's overrides must give a valid scene (checks the paths the way --set applies them).
  {
    SceneOptions o = setup.base;
    for (const auto& ov : setup.space.overrides(setup.space.start_unit())) o.overrides.push_back(ov);
    (void)load_scene(opt.scene, o, registry);
  }

  std::vector<std::string> digest_files{opt.scene};
  for (const auto& p : scene.presets_used) digest_files.push_back(p);
  json settings;
  settings["scene"] = opt.scene;
  settings["scene_digest"] = digest(digest_files);
  settings["controller"] = controller;
  settings["sets"] = opt.sets;
  json space_json = json::array();
  for (const auto& d : setup.space.dims)
    space_json.push_back({{"path", d.path}, {"lower", d.lower}, {"upper", d.upper}, {"scale", d.log ? "log" : "linear"},
                          {"default", d.start}, {"unit", d.unit}, {"integer", d.integer}});
  settings["space"] = space_json;
  settings["objective"] = json::parse(objective_json(objective));
  settings["backend"] = backend.text;
  settings["seeds"] = seeds;
  settings["tuner_seed"] = opt.tuner_seed;
  settings["polish_fraction"] = opt.polish_fraction;
  settings["initial_step"] = opt.initial_step;
  settings["ceres_step"] = opt.ceres_step;
  settings["population"] = opt.population;

  // --- output folder and resume -----------------------------------------------------------
  const fs::path out(opt.out);
  const fs::path json_path = out / "tuning.json";
  std::error_code ec;
  std::vector<PointDetail> recorded;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec)) throw OutputError(opt.out + " exists and is not a folder");
  if (fs::exists(out, ec) && !fs::is_empty(out, ec)) {
    if (opt.resume && fs::is_regular_file(json_path, ec)) {
      json old;
      try {
        old = json::parse(read_text(json_path.string()));
      } catch (const std::exception& e) {
        throw ConfigError(SourceLoc{json_path.string(), 0, 0}, "", std::string("cannot read it to resume: ") + e.what());
      }
      const json& os = old.value("settings", json::object());
      for (const auto& [k, v] : settings.items())
        if (!os.contains(k) || os[k] != v)
          throw ConfigError(SourceLoc{json_path.string(), 0, 0}, "settings." + k,
                            "the recorded run used a different " + k + " (recorded " + (os.contains(k) ? os[k].dump() : "nothing") +
                                ", now " + v.dump() + "); resume needs the same inputs, or start over with --force");
      for (const auto& e : old.value("evaluations", json::array())) {
        PointDetail d;
        d.u = e.at("u").get<std::vector<double>>();
        d.error = e.value("error", "");
        if (d.error.empty())
          for (const auto& s : e.at("seeds")) d.seeds.push_back(metrics_from_json(s.at("metrics")));
        if (d.error.empty()) d.score = score(objective, d.seeds);
        recorded.push_back(std::move(d));
      }
      if (!opt.quiet) std::cerr << "tune: resuming " << json_path.string() << " (" << recorded.size() << " recorded evaluations)\n";
    } else if (opt.force) {
      clear_outputs(out);
    } else if (opt.resume) {
      throw OutputError(opt.out + " has no tuning.json to resume; pass --force to start over");
    } else {
      throw OutputError("tuning folder " + opt.out + " already exists; pass --resume to continue it or --force to start over");
    }
  }
  fs::create_directories(out, ec);
  if (ec) throw OutputError("cannot create " + opt.out + ": " + ec.message());
  if (access(opt.out.c_str(), W_OK) != 0) throw OutputError(opt.out + " is not writable");

  // --- the search ---------------------------------------------------------------------
  SimulationProblem problem(setup, registry, seeds, opt.threads, (out / "work").string());
  problem.preload(recorded);
  Tracker tracker(problem);
  tracker.set_interrupt(&g_interrupt);
  BackendOptions bo;
  bo.budget = opt.budget;
  bo.seed = opt.tuner_seed;
  bo.polish_fraction = opt.polish_fraction;
  bo.initial_step = opt.initial_step;
  bo.ceres_step = opt.ceres_step;
  bo.population = opt.population;

  json doc;
  doc["version"] = 1;
  doc["settings"] = settings;
  doc["command"] = opt.command_line;
  doc["scene_name"] = scene_name;
  doc["preset"] = {{"base", base_name}, {"name", tuned_name}, {"file", "controllers/" + tuned_name + ".yaml"}};
  doc["budget"] = opt.budget;
  doc["metrics"] = json::array();
  for (const auto& [name, meaning] : metric_catalogue()) doc["metrics"].push_back({{"name", name}, {"meaning", meaning}});

  auto evaluations_json = [&]() {
    json ev = json::array();
    for (const auto& e : tracker.history()) {
      json j;
      j["index"] = e.index;
      j["stage"] = e.stage;
      j["u"] = e.x;
      json params = json::object();
      const auto x = setup.space.to_physical(e.x);
      for (size_t i = 0; i < x.size(); ++i) params[setup.space.dims[i].path] = x[i];
      j["params"] = params;
      j["objective"] = e.result.value;
      const PointDetail* d = problem.detail(e.x);
      if (d && d->error.empty()) {
        j["score"] = d->score.score;
        j["collided"] = d->score.collided;
        j["severity"] = d->score.severity;
        json ss = json::array();
        for (size_t s = 0; s < d->seeds.size(); ++s)
          ss.push_back({{"seed", seeds[s]}, {"score", d->score.per_seed[s]}, {"metrics", metrics_to_json(d->seeds[s])}});
        j["seeds"] = ss;
      } else {
        j["error"] = d ? d->error : "not evaluated";
      }
      ev.push_back(j);
    }
    return ev;
  };
  auto save = [&](bool complete) {
    doc["evaluations"] = evaluations_json();
    doc["evaluations_used"] = tracker.evaluations();
    doc["complete"] = complete;
    if (tracker.has_best()) {
      const auto& b = tracker.best();
      json params = json::object();
      const auto x = setup.space.to_physical(b.x);
      for (size_t i = 0; i < x.size(); ++i) params[setup.space.dims[i].path] = x[i];
      doc["best"] = {{"index", b.index}, {"u", b.x}, {"params", params}, {"objective", b.result.value}};
    }
    write_file_atomic(json_path.string(), doc.dump(1) + "\n");
  };

  const bool tty = isatty(STDERR_FILENO);
  auto last_save = std::chrono::steady_clock::now();
  auto last_eval = last_save;
  std::vector<double> recent;  // wall seconds of the latest simulated evaluations (the time-left estimate)
  int last_sim = 0, last_hits = 0, saved_at = 0;
  double last_best = INFINITY;
  tracker.on_evaluation = [&](const Tracker& t, const TrackedEvaluation& e) {
    const auto now = std::chrono::steady_clock::now();
    const bool fresh = problem.recorded_hits() == last_hits;
    last_hits = problem.recorded_hits();
    if (problem.simulated_points() != last_sim) {
      const double dt = std::chrono::duration<double>(now - last_eval).count() /
                        std::max(1, problem.simulated_points() - last_sim);
      recent.push_back(dt);
      if (recent.size() > 20) recent.erase(recent.begin());
    }
    last_eval = now;
    last_sim = problem.simulated_points();
    if (t.evaluations() - saved_at >= 25 || std::chrono::duration<double>(now - last_save).count() > 60) {
      save(false);
      saved_at = t.evaluations();
      last_save = now;
    }
    if (opt.quiet) return;
    const double elapsed = std::chrono::duration<double>(now - t_start).count();
    double per = NAN;
    if (!recent.empty()) {
      per = 0;
      for (double r : recent) per += r;
      per /= static_cast<double>(recent.size());
    }
    const double left = per * std::max(0, opt.budget - t.evaluations());
    const bool improved = t.best().result.value < last_best;
    last_best = t.best().result.value;
    char buf[256];
    std::snprintf(buf, sizeof buf, "tune: eval %d/%d [%s] objective %.4f%s best %.4f (#%d) elapsed %s left ~%s",
                  t.evaluations(), opt.budget, e.stage.c_str(), e.result.value, fresh ? "" : " (recorded)",
                  t.best().result.value, t.best().index, duration_text(elapsed).c_str(), duration_text(left).c_str());
    if (tty) std::cerr << "\r" << buf << "   " << std::flush;
    else if (improved || t.evaluations() % 10 == 0 || t.evaluations() == opt.budget) std::cerr << buf << "\n";
  };

  g_interrupt.store(false);
  auto previous = std::signal(SIGINT, on_sigint);
  BackendResult result;
  try {
    result = run_backend(tracker, setup.space.start_unit(), backend, bo, objective.loss, objective.loss_scale);
  } catch (...) {
    std::signal(SIGINT, previous);
    if (tracker.evaluations() > 0) save(false);
    throw;
  }
  std::signal(SIGINT, previous);
  if (!opt.quiet && tty) std::cerr << "\n";
  const bool interrupted = g_interrupt.load();
  doc["stages"] = result.notes;
  save(false);
  if (!tracker.has_best()) throw RunError("no evaluation was made");
  if (interrupted) {
    std::cerr << "tune: interrupted after " << tracker.evaluations() << " evaluations; " << json_path.string()
              << " is saved: continue with the same command and --resume\n";
    throw RunError("interrupted");
  }

  // --- default and tuned, on the training and held-out seeds -----------------------------
  const Point best_u = tracker.best().x;
  const auto best_overrides = setup.space.overrides(best_u);
  ReportInput rep;
  const Point start_u = setup.space.start_unit();
  const PointDetail* start_detail = problem.detail(start_u);
  if (setup.space.start_is_scene() && start_detail && start_detail->error.empty()) {
    rep.default_train = {start_detail->seeds, start_detail->score};
  } else {
    if (!opt.quiet) std::cerr << "tune: the scene's own values lie outside the space (or differ between matches): running the default on the training seeds\n";
    const auto runs = problem.run_configs({{}}, {"default"}, seeds, (out / "train").string());
    rep.default_train = {runs[0], score(objective, runs[0])};
  }
  const PointDetail* best_detail = problem.detail(best_u);
  if (best_detail && best_detail->error.empty()) rep.tuned_train = {best_detail->seeds, best_detail->score};
  if (!holdout.empty()) {
    if (!opt.quiet) std::cerr << "tune: default and tuned on the held-out seeds " << seeds_compact(holdout) << "\n";
    const auto runs = problem.run_configs({{}, best_overrides}, {"default", "tuned"}, holdout, (out / "holdout").string());
    rep.default_hold = {runs[0], score(objective, runs[0])};
    rep.tuned_hold = {runs[1], score(objective, runs[1])};
    doc["holdout"] = {{"seeds", holdout},
                      {"default", side_json(holdout, runs[0], rep.default_hold.score)},
                      {"tuned", side_json(holdout, runs[1], rep.tuned_hold.score)}};
  }
  doc["default_train"] = side_json(seeds, rep.default_train.runs, rep.default_train.score);

  // --- the tuned preset -------------------------------------------------------------------
  SceneOptions tuned_opts = setup.base;
  for (const auto& ov : best_overrides) tuned_opts.overrides.push_back(ov);
  const LoadedScene tuned_scene = load_scene(opt.scene, tuned_opts, registry);
  const ConfigNode* groups = tuned_scene.tree.get("groups");
  std::vector<std::pair<std::string, std::string>> presets;  // (file name, yaml)
  std::string header = "# " + base_name + " tuned by `gibbsflock tune` on " + scene_name + " (training seeds " +
                       seeds_compact(seeds) + "; " + opt.out + "/tuning.json, report.md).\n";
  header += "# Use: GIBBSFLOCK_PRESET_PATH=" + (out / "controllers").string() + " gibbsflock run " + opt.scene +
            " --controller " + tuned_name + "\n";
  for (size_t i = 0; i < setup.space.size(); ++i)
    header += "# " + setup.space.dims[i].path + ": " + format_double(setup.space.dims[i].start) + " -> " +
              setup.space.dims[i].format(setup.space.to_physical(best_u)[i]) + "\n";
  json group_presets = json::array();  // which tuned preset each group runs (compare --tuned reads it)
  if (groups && groups->is_seq() && !groups->items.empty()) {
    std::string first;
    for (size_t gi = 0; gi < groups->items.size(); ++gi) {
      const ConfigNode* c = groups->items[gi].get("controller");
      if (!c) continue;
      validate_plugin(*c, "controller", registry, "controller");
      const std::string yaml = emit_config_yaml(*c);
      const ConfigNode* n = groups->items[gi].get("name");
      const std::string g = n && n->is_scalar() ? n->scalar : std::to_string(gi);
      if (gi == 0) {
        first = yaml;
        presets.emplace_back(tuned_name + ".yaml", header + yaml);
        group_presets.push_back({{"group", g}, {"preset", tuned_name}});
      } else if (yaml != first) {
        presets.emplace_back(tuned_name + "_" + g + ".yaml", header + "# (group " + g + ": differs from the first group)\n" + yaml);
        group_presets.push_back({{"group", g}, {"preset", tuned_name + "_" + g}});
      } else {
        group_presets.push_back({{"group", g}, {"preset", tuned_name}});
      }
    }
  }
  fs::create_directories(out / "controllers", ec);
  for (const auto& [file, yaml] : presets) write_file_atomic((out / "controllers" / file).string(), yaml);
  if (presets.size() > 1) doc["preset"]["per_group"] = true;
  doc["preset"]["groups"] = group_presets;
  // Did every group start from the preset `base_name`? Not when the tune ran the scene's own
  // controllers (no --controller, no `preset:` in the space) and the groups' controllers differ, nor
  // when a --set gave a group another controller: then no single default exists to set beside the
  // tuned preset, and compare --tuned refuses.
  bool default_uniform = !controller.empty();
  bool set_replaces_controller = false;  // e.g. --set groups.orange.controller=olfati_saber
  for (const auto& ov : setup.base.overrides) {
    const std::string& p = ov.path;
    const auto a = p.find('.'), b = a == std::string::npos ? a : p.find('.', a + 1);
    if (p.compare(0, a, "groups") == 0 && b != std::string::npos && p.substr(b + 1) == "controller") set_replaces_controller = true;
  }
  if (set_replaces_controller) {
    default_uniform = false;
  } else if (!default_uniform) {
    try {
      SceneOptions ob = setup.base;
      ob.controller = base_name;
      const LoadedScene plain = load_scene(opt.scene, ob, registry);
      const ConfigNode* pg = plain.tree.get("groups");
      const ConfigNode* sg = scene.tree.get("groups");
      default_uniform = pg && sg && pg->is_seq() && sg->is_seq() && pg->items.size() == sg->items.size();
      for (size_t gi = 0; default_uniform && gi < sg->items.size(); ++gi) {
        const ConfigNode* a = sg->items[gi].get("controller");
        const ConfigNode* b = pg->items[gi].get("controller");
        default_uniform = a && b && emit_config_yaml(*a) == emit_config_yaml(*b);
      }
    } catch (const ConfigError&) {
      default_uniform = false;  // base_name is no preset (inline controllers)
    }
  }
  doc["preset"]["default_uniform"] = default_uniform;

  // --- tuning.json, report.md, figure ----------------------------------------------------
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  doc["wall_seconds"] = wall;
  save(true);
  rep.scene_file = opt.scene;
  rep.scene_name = scene_name;
  rep.controller = base_name;
  rep.command = opt.command_line;
  rep.backend = backend.text;
  rep.objective_file = objective_file;
  rep.space_file = space_file;
  rep.out_dir = opt.out;
  rep.preset_name = tuned_name;
  rep.notes = result.notes;
  rep.budget = opt.budget;
  rep.evaluations = tracker.evaluations();
  rep.simulated = problem.simulated_points();
  rep.recorded = tracker.evaluations() - problem.simulated_points();
  rep.best_index = tracker.best().index;
  rep.wall_seconds = wall;
  rep.objective = objective;
  rep.space = setup.space;
  rep.tuned = setup.space.to_physical(best_u);
  rep.seeds = seeds;
  rep.holdout = holdout;
  write_file_atomic((out / "report.md").string(), report_markdown(rep));
  fs::remove_all(out / "work", ec);

  auto objective_text = [](const ReportSide& s) { return s.runs.empty() ? std::string("-") : format_double(s.score.objective); };
  auto events = [](const ReportSide& s) {
    double v = 0;
    for (const auto& m : s.runs) v += m.count("collision_events") ? m.at("collision_events") : 0.0;
    return s.runs.empty() ? std::string("-") : std::to_string(static_cast<long long>(v));
  };
  std::cout << "tuned " << base_name << " on " << scene_name << ": " << tracker.evaluations() << " evaluations, best #"
            << tracker.best().index << "\n";
  for (const auto& n : result.notes) std::cout << "  " << n << "\n";
  std::cout << "objective (lower is better)  training: default " << objective_text(rep.default_train) << " -> tuned "
            << objective_text(rep.tuned_train) << "   held-out: default " << objective_text(rep.default_hold) << " -> tuned "
            << objective_text(rep.tuned_hold) << "\n";
  std::cout << "safety violation events  training: default " << events(rep.default_train) << ", tuned "
            << events(rep.tuned_train) << "   held-out: default " << events(rep.default_hold) << ", tuned "
            << events(rep.tuned_hold) << "\n";
  std::cout << "preset: " << (out / "controllers" / (tuned_name + ".yaml")).string() << "\n";
  std::cout << "use: GIBBSFLOCK_PRESET_PATH=" << (out / "controllers").string() << " gibbsflock run " << opt.scene
            << " --controller " << tuned_name << "\n";
  std::cout << "report: " << (out / "report.md").string() << ", " << json_path.string() << "\n";
  if (!opt.figures) return 0;
  const std::string script = find_tuning_file("", "plot_convergence.py");
  if (script.empty()) {
    std::cerr << "error: tuning/plot_convergence.py not found; no figure written\n";
    return 6;
  }
  const std::string cmd = "/usr/bin/python3 '" + script + "' '" + opt.out + "'";
  if (std::system(cmd.c_str()) != 0) {
    std::cerr << "error: the figure script failed (" << cmd << "); tuning.json and report.md are complete\n";
    return 6;
  }
  std::cout << "figure: " << (out / "fig_convergence.png").string() << "\n";
  return 0;
}

namespace {

// A folder name made fit for a label (labels name result folders and table columns).
std::string plain_label(const std::string& s) {
  std::string r;
  for (char c : s) r += (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.') ? c : '_';
  while (!r.empty() && (r[0] == '.' || r[0] == '-')) r.erase(0, 1);
  return r.empty() ? std::string("tune") : r;
}

}  // namespace

TunedComparison add_tuned_controllers(const std::vector<std::string>& dirs, std::vector<std::string>& controllers) {
  struct Tuned {
    std::string dir, base, name, label;
    std::vector<std::pair<std::string, std::string>> groups;  // (group, preset) where it is not `name`
  };
  std::vector<Tuned> tuned;
  for (const auto& d : dirs) {
    const SourceLoc where{"--tuned " + d, 0, 0};
    const fs::path j = fs::path(d) / "tuning.json";
    std::error_code ec;
    if (!fs::is_regular_file(j, ec))
      throw ConfigError(where, "", "no tuning.json in " + d + " (a folder written by `gibbsflock tune`)");
    json doc;
    try {
      doc = json::parse(read_text(j.string()));
    } catch (const std::exception& e) {
      throw ConfigError(SourceLoc{j.string(), 0, 0}, "", std::string("cannot read: ") + e.what());
    }
    Tuned t;
    t.dir = fs::absolute(fs::path(d) / "controllers").lexically_normal().string();
    try {
      const json& p = doc.at("preset");
      t.base = p.at("base").get<std::string>();
      t.name = p.at("name").get<std::string>();
      if (!p.value("default_uniform", true))
        throw ConfigError(where, "", "the tune's groups did not all start from one controller (the scene's own "
                                     "controllers differ between groups, or a --set replaced a group's controller), so there "
                                     "is no single default to compare the tuned presets with; tune with --controller PRESET "
                                     "(or a space with `preset:`), or run the presets by hand with --set "
                                     "groups.NAME.controller=PRESET");
      if (p.contains("groups")) {
        for (const auto& g : p.at("groups")) {
          const std::string preset = g.at("preset").get<std::string>();
          if (preset != t.name) t.groups.emplace_back(g.at("group").get<std::string>(), preset);
        }
      } else if (p.value("per_group", false)) {
        throw ConfigError(where, "", "the tune wrote one preset per group, but its tuning.json (from an older gibbsflock) "
                                     "does not say which group runs which; re-run the tune");
      }
    } catch (const json::exception& e) {
      throw ConfigError(SourceLoc{j.string(), 0, 0}, "preset", std::string("not a tuning.json of `gibbsflock tune`: ") + e.what());
    }
    for (const std::string& preset : [&] {
           std::vector<std::string> all{t.name};
           for (const auto& g : t.groups) all.push_back(g.second);
           return all;
         }())
      if (!fs::is_regular_file(fs::path(t.dir) / (preset + ".yaml"), ec))
        throw ConfigError(where, "", "the tuned preset " + (fs::path(t.dir) / (preset + ".yaml")).string() +
                                         " is missing (did the tune finish?)");
    tuned.push_back(std::move(t));
  }
  // Labels: the tuned preset's name, unless two folders tune the same controller (or the name is
  // already listed); then the name plus the folder's name, plus a number if that still clashes.
  std::set<std::string> taken(controllers.begin(), controllers.end());
  for (const auto& t : tuned) taken.insert(t.base);
  for (auto& t : tuned) {
    const size_t same = std::count_if(tuned.begin(), tuned.end(), [&](const Tuned& o) { return o.name == t.name; });
    std::string label = t.name;
    if (same > 1 || taken.count(label)) label = t.name + "_" + plain_label(fs::path(t.dir).parent_path().filename().string());
    const std::string stem = label;
    for (int k = 2; taken.count(label); ++k) label = stem + "_" + std::to_string(k);
    taken.insert(label);
    t.label = label;
  }
  TunedComparison out;
  for (const auto& t : tuned) {
    out.preset_files[t.label] = (fs::path(t.dir) / (t.name + ".yaml")).string();
    for (const auto& [group, preset] : t.groups) {
      const std::string key = t.label + "@" + group;  // not a name a preset file or a label can have
      out.preset_files[key] = (fs::path(t.dir) / (preset + ".yaml")).string();
      out.group_controllers[t.label][group] = key;
    }
    out.sources[t.label] = out.preset_files[t.label];
    // Side by side: the tuned preset right after its default (added when missing) and its other tunes.
    auto it = std::find(controllers.begin(), controllers.end(), t.base);
    if (it == controllers.end()) {
      controllers.push_back(t.base);
      it = controllers.end() - 1;
    }
    ++it;
    while (it != controllers.end() && it->rfind(t.base + "_tuned", 0) == 0) ++it;
    controllers.insert(it, t.label);
  }
  return out;
}

}  // namespace gibbsflock::tuning
