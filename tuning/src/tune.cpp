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
#include <memory>
#include <optional>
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
#include "tune_internal.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace gibbsflock::tuning {

namespace {

// FNV-1a: a stable digest of the scene and preset files (resume refuses changed inputs).
std::string digest(const std::vector<std::string>& files) {
  uint64_t h = 1469598103934665603ull;
  for (const auto& f : files) {
    for (unsigned char c : read_file_text(f) + '\0') {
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

MetricValues metric_values_from_json(const json& j) {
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
  // work/: where earlier versions ran the evaluations (evaluations now write no folder).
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

namespace {

// One `gibbsflock tune`: its steps are the sections of the run, in order.
class TuneRun {
 public:
  TuneRun(const TuneOptions& opt, Registry& registry);
  int run() {
    read_inputs();
    load_scene_inputs();
    open_output();
    search();
    evaluate();
    write_presets();
    return emit();
  }

 private:
  void read_inputs();
  void load_scene_inputs();
  json settings_json() const;
  void open_output();
  void load_recorded(const json& old);
  void start_doc();
  json evaluations_json() const;
  void save(bool complete);
  void print_interrupted() const;
  void on_evaluation(const Tracker& t, const TrackedEvaluation& e);
  void search();
  void evaluate();
  void write_presets();
  void write_report(double wall);
  void print_summary() const;
  int emit();

  const TuneOptions& opt_;
  Registry& registry_;
  const std::chrono::steady_clock::time_point t_start_;
  std::string space_file_, objective_file_;
  BackendSpec backend_;
  SpaceFile space_spec_;
  Objective objective_;
  std::vector<uint64_t> seeds_, holdout_;
  std::string controller_, scene_name_, base_name_, tuned_name_;
  EvaluationSetup setup_;
  // Optional, not default-constructed: clang-14 with libstdc++ cannot default-construct the
  // recursive Params/Value types at this point of instantiation.
  std::optional<LoadedScene> scene_;
  json settings_, doc_;
  fs::path out_, json_path_;
  std::vector<PointDetail> recorded_;
  std::unique_ptr<SimulationProblem> problem_;
  std::unique_ptr<Tracker> tracker_;
  BackendResult result_;
  ReportInput rep_;
  Point best_u_;
  std::vector<Override> best_overrides_;
  // Progress: the time-left estimate and the periodic saves.
  bool tty_ = false;
  std::chrono::steady_clock::time_point last_save_, last_eval_;
  std::vector<double> recent_;  // wall seconds of the latest simulated evaluations (the time-left estimate)
  int last_sim_ = 0, last_hits_ = 0, saved_at_ = 0;
  double last_best_ = INFINITY;
};

TuneRun::TuneRun(const TuneOptions& opt, Registry& registry)
    : opt_(opt), registry_(registry), t_start_(std::chrono::steady_clock::now()) {}

// --- inputs ---------------------------------------------------------------------------
void TuneRun::read_inputs() {
  const TuneOptions& opt = opt_;
  if (opt.out.empty()) throw ConfigError(SourceLoc{"--out", 0, 0}, "", "--out DIR is required");
  if (opt.budget < 1) throw ConfigError(SourceLoc{"--budget", 0, 0}, "", "the budget must be at least 1 evaluation");
  if (!(opt.polish_fraction >= 0 && opt.polish_fraction < 1))
    throw ConfigError(SourceLoc{"--polish-fraction", 0, 0}, "", "must be in [0, 1)");
  if (!(opt.initial_step > 0 && opt.initial_step <= 1))
    throw ConfigError(SourceLoc{"--initial-step", 0, 0}, "", "must be in (0, 1]");
  if (!(opt.ceres_step > 0 && opt.ceres_step < 0.5))
    throw ConfigError(SourceLoc{"--ceres-step", 0, 0}, "", "must be in (0, 0.5)");
  space_file_ = find_tuning_file("spaces", opt.space);
  if (space_file_.empty())
    throw ConfigError(SourceLoc{"--space " + opt.space, 0, 0}, "", "no such search space file (nor a shipped space of that name)");
  objective_file_ = find_tuning_file("objectives", opt.objective);
  if (objective_file_.empty())
    throw ConfigError(SourceLoc{"--objective " + opt.objective, 0, 0}, "", "no such objective file (nor a shipped objective of that name)");
  backend_ = parse_backend(opt.backend);
  space_spec_ = parse_space_file(space_file_);
  objective_ = parse_objective_file(objective_file_);
  seeds_ = parse_seeds(opt.seeds);
  if (!opt.holdout.empty() && opt.holdout != "none") holdout_ = parse_seeds(opt.holdout);
  for (uint64_t h : holdout_)
    for (uint64_t s : seeds_)
      if (h == s)
        throw ConfigError(SourceLoc{"--holdout " + opt.holdout, 0, 0}, "",
                          "seed " + std::to_string(h) + " is both a training and a held-out seed");
}

void TuneRun::load_scene_inputs() {
  controller_ = !opt_.controller.empty() ? opt_.controller : space_spec_.preset;
  setup_.scene_file = opt_.scene;
  setup_.base.controller = controller_;
  for (const auto& s : opt_.sets) setup_.base.overrides.push_back(parse_override(s));
  scene_.emplace(load_scene(opt_.scene, setup_.base, registry_));
  setup_.space = resolve_space(space_spec_, *scene_, registry_);
  setup_.objective = objective_;
  setup_.facts = scene_facts(*scene_);
  scene_name_ = scene_->params.get_string("name");
  base_name_ = preset_base(opt_, controller_, *scene_);
  tuned_name_ = base_name_ + "_tuned";
  // The start point's overrides must give a valid scene (checks the paths the way --set applies them).
  {
    SceneOptions o = setup_.base;
    for (const auto& ov : setup_.space.overrides(setup_.space.start_unit())) o.overrides.push_back(ov);
    (void)load_scene(opt_.scene, o, registry_);
  }
  settings_ = settings_json();
}

json TuneRun::settings_json() const {
  std::vector<std::string> digest_files{opt_.scene};
  for (const auto& p : scene_->presets_used) digest_files.push_back(p);
  json settings;
  settings["scene"] = opt_.scene;
  settings["scene_digest"] = digest(digest_files);
  settings["controller"] = controller_;
  settings["sets"] = opt_.sets;
  json space_json = json::array();
  for (const auto& d : setup_.space.dims)
    space_json.push_back({{"path", d.path}, {"lower", d.lower}, {"upper", d.upper}, {"scale", d.log ? "log" : "linear"},
                          {"default", d.start}, {"unit", d.unit}, {"integer", d.integer}});
  settings["space"] = space_json;
  settings["objective"] = objective_json(objective_);
  settings["backend"] = backend_.text;
  settings["seeds"] = seeds_;
  settings["tuner_seed"] = opt_.tuner_seed;
  settings["polish_fraction"] = opt_.polish_fraction;
  settings["initial_step"] = opt_.initial_step;
  settings["ceres_step"] = opt_.ceres_step;
  settings["population"] = opt_.population;
  return settings;
}

// --- output folder and resume -----------------------------------------------------------
void TuneRun::open_output() {
  out_ = fs::path(opt_.out);
  json_path_ = out_ / "tuning.json";
  std::error_code ec;
  if (fs::exists(out_, ec) && !fs::is_directory(out_, ec)) throw OutputError(opt_.out + " exists and is not a folder");
  if (fs::exists(out_, ec) && !fs::is_empty(out_, ec)) {
    if (opt_.resume && fs::is_regular_file(json_path_, ec)) {
      json old;
      try {
        old = json::parse(read_file_text(json_path_.string()));
      } catch (const std::exception& e) {
        throw ConfigError(SourceLoc{json_path_.string(), 0, 0}, "", std::string("cannot read it to resume: ") + e.what());
      }
      load_recorded(old);
    } else if (opt_.force) {
      clear_outputs(out_);
    } else if (opt_.resume) {
      throw OutputError(opt_.out + " has no tuning.json to resume; pass --force to start over");
    } else {
      throw OutputError("tuning folder " + opt_.out + " already exists; pass --resume to continue it or --force to start over");
    }
  }
  fs::create_directories(out_, ec);
  if (ec) throw OutputError("cannot create " + opt_.out + ": " + ec.message());
  if (access(opt_.out.c_str(), W_OK) != 0) throw OutputError(opt_.out + " is not writable");
}

void TuneRun::load_recorded(const json& old) {
  const json& os = old.value("settings", json::object());
  for (const auto& [k, v] : settings_.items())
    if (!os.contains(k) || os[k] != v)
      throw ConfigError(SourceLoc{json_path_.string(), 0, 0}, "settings." + k,
                        "the recorded run used a different " + k + " (recorded " + (os.contains(k) ? os[k].dump() : "nothing") +
                            ", now " + v.dump() + "); resume needs the same inputs, or start over with --force");
  for (const auto& e : old.value("evaluations", json::array())) {
    PointDetail d;
    d.u = e.at("u").get<std::vector<double>>();
    d.error = e.value("error", "");
    if (d.error.empty())
      for (const auto& s : e.at("seeds")) d.seeds.push_back(metric_values_from_json(s.at("metrics")));
    if (d.error.empty()) d.score = score(objective_, d.seeds);
    recorded_.push_back(std::move(d));
  }
  if (!opt_.quiet) std::cerr << "tune: resuming " << json_path_.string() << " (" << recorded_.size() << " recorded evaluations)\n";
}

// --- the search ---------------------------------------------------------------------
void TuneRun::start_doc() {
  doc_["version"] = 1;
  doc_["settings"] = settings_;
  doc_["command"] = opt_.command_line;
  doc_["scene_name"] = scene_name_;
  doc_["preset"] = {{"base", base_name_}, {"name", tuned_name_}, {"file", "controllers/" + tuned_name_ + ".yaml"}};
  doc_["budget"] = opt_.budget;
  doc_["metrics"] = json::array();
  for (const auto& [name, meaning] : metric_catalogue()) doc_["metrics"].push_back({{"name", name}, {"meaning", meaning}});
}

json TuneRun::evaluations_json() const {
  json ev = json::array();
  for (const auto& e : tracker_->history()) {
    json j;
    j["index"] = e.index;
    j["stage"] = e.stage;
    j["u"] = e.x;
    json params = json::object();
    const auto x = setup_.space.to_physical(e.x);
    for (size_t i = 0; i < x.size(); ++i) params[setup_.space.dims[i].path] = x[i];
    j["params"] = params;
    j["objective"] = e.result.value;
    const PointDetail* d = problem_->detail(e.x);
    if (d && d->error.empty()) {
      j["score"] = d->score.score;
      j["collided"] = d->score.collided;
      j["severity"] = d->score.severity;
      json ss = json::array();
      for (size_t s = 0; s < d->seeds.size(); ++s)
        ss.push_back({{"seed", seeds_[s]}, {"score", d->score.per_seed[s]}, {"metrics", metrics_to_json(d->seeds[s])}});
      j["seeds"] = ss;
    } else {
      j["error"] = d ? d->error : "not evaluated";
    }
    ev.push_back(j);
  }
  return ev;
}

// SIGINT/SIGTERM (gibbsflock/interrupt.hpp): the evaluations so far are saved; --resume goes on.
void TuneRun::print_interrupted() const {
  std::cerr << "tune: interrupted after " << tracker_->evaluations() << " evaluations; " << json_path_.string()
            << " is saved: continue with the same command and --resume\n";
}

void TuneRun::save(bool complete) {
  doc_["evaluations"] = evaluations_json();
  doc_["evaluations_used"] = tracker_->evaluations();
  doc_["complete"] = complete;
  if (tracker_->has_best()) {
    const auto& b = tracker_->best();
    json params = json::object();
    const auto x = setup_.space.to_physical(b.x);
    for (size_t i = 0; i < x.size(); ++i) params[setup_.space.dims[i].path] = x[i];
    doc_["best"] = {{"index", b.index}, {"u", b.x}, {"params", params}, {"objective", b.result.value}};
  }
  write_file_atomic(json_path_.string(), doc_.dump(1) + "\n");
}

void TuneRun::on_evaluation(const Tracker& t, const TrackedEvaluation& e) {
  const auto now = std::chrono::steady_clock::now();
  const bool fresh = problem_->recorded_hits() == last_hits_;
  last_hits_ = problem_->recorded_hits();
  if (problem_->simulated_points() != last_sim_) {
    const double dt = std::chrono::duration<double>(now - last_eval_).count() /
                      std::max(1, problem_->simulated_points() - last_sim_);
    recent_.push_back(dt);
    if (recent_.size() > 20) recent_.erase(recent_.begin());
  }
  last_eval_ = now;
  last_sim_ = problem_->simulated_points();
  if (t.evaluations() - saved_at_ >= 25 || std::chrono::duration<double>(now - last_save_).count() > 60) {
    save(false);
    saved_at_ = t.evaluations();
    last_save_ = now;
  }
  if (opt_.quiet) return;
  const double elapsed = std::chrono::duration<double>(now - t_start_).count();
  double per = NAN;
  if (!recent_.empty()) {
    per = 0;
    for (double r : recent_) per += r;
    per /= static_cast<double>(recent_.size());
  }
  const double left = per * std::max(0, opt_.budget - t.evaluations());
  const bool improved = t.best().result.value < last_best_;
  last_best_ = t.best().result.value;
  char buf[256];
  std::snprintf(buf, sizeof buf, "tune: eval %d/%d [%s] objective %.4f%s best %.4f (#%d) elapsed %s left ~%s",
                t.evaluations(), opt_.budget, e.stage.c_str(), e.result.value, fresh ? "" : " (recorded)",
                t.best().result.value, t.best().index, duration_text(elapsed).c_str(), duration_text(left).c_str());
  if (tty_) std::cerr << "\r" << buf << "   " << std::flush;
  else if (improved || t.evaluations() % 10 == 0 || t.evaluations() == opt_.budget) std::cerr << buf << "\n";
}

void TuneRun::search() {
  problem_ = std::make_unique<SimulationProblem>(setup_, registry_, seeds_, opt_.threads);
  problem_->preload(recorded_);
  tracker_ = std::make_unique<Tracker>(*problem_);
  tracker_->set_interruptible(true);
  const BackendOptions bo{.budget = opt_.budget, .seed = opt_.tuner_seed, .polish_fraction = opt_.polish_fraction,
                          .initial_step = opt_.initial_step, .ceres_step = opt_.ceres_step,
                          .population = opt_.population};
  start_doc();
  tty_ = isatty(STDERR_FILENO);
  last_save_ = std::chrono::steady_clock::now();
  last_eval_ = last_save_;
  tracker_->on_evaluation = [this](const Tracker& t, const TrackedEvaluation& e) { on_evaluation(t, e); };

  try {
    result_ = run_backend(*tracker_, setup_.space.start_unit(), backend_, bo, objective_.loss, objective_.loss_scale);
  } catch (const RunInterrupted&) {
    // A run of the batch was stopped by the signal: its evaluation is not counted.
    if (tracker_->evaluations() > 0) save(false);
    print_interrupted();
    throw;
  } catch (...) {
    if (tracker_->evaluations() > 0) save(false);
    throw;
  }
  if (!opt_.quiet && tty_) std::cerr << "\n";
  const bool interrupted = interrupt_requested();
  doc_["stages"] = result_.notes;
  save(false);
  if (!tracker_->has_best()) throw RunError("no evaluation was made");
  if (interrupted) {
    print_interrupted();
    throw RunInterrupted("tune: interrupted after " + std::to_string(tracker_->evaluations()) + " evaluations");
  }
}

// --- default and tuned, on the training and held-out seeds -----------------------------
void TuneRun::evaluate() {
  best_u_ = tracker_->best().x;
  best_overrides_ = setup_.space.overrides(best_u_);
  const Point start_u = setup_.space.start_unit();
  const PointDetail* start_detail = problem_->detail(start_u);
  if (setup_.space.start_is_scene() && start_detail && start_detail->error.empty()) {
    rep_.default_train = {start_detail->seeds, start_detail->score};
  } else {
    if (!opt_.quiet) std::cerr << "tune: the scene's own values lie outside the space (or differ between matches): running the default on the training seeds\n";
    const auto runs = problem_->run_configs({{}}, {"default"}, seeds_, (out_ / "train").string());
    rep_.default_train = {runs[0], score(objective_, runs[0])};
  }
  const PointDetail* best_detail = problem_->detail(best_u_);
  if (best_detail && best_detail->error.empty()) rep_.tuned_train = {best_detail->seeds, best_detail->score};
  if (!holdout_.empty()) {
    if (!opt_.quiet) std::cerr << "tune: default and tuned on the held-out seeds " << seeds_compact(holdout_) << "\n";
    const auto runs = problem_->run_configs({{}, best_overrides_}, {"default", "tuned"}, holdout_, (out_ / "holdout").string());
    rep_.default_hold = {runs[0], score(objective_, runs[0])};
    rep_.tuned_hold = {runs[1], score(objective_, runs[1])};
    doc_["holdout"] = {{"seeds", holdout_},
                       {"default", side_json(holdout_, runs[0], rep_.default_hold.score)},
                       {"tuned", side_json(holdout_, runs[1], rep_.tuned_hold.score)}};
  }
  doc_["default_train"] = side_json(seeds_, rep_.default_train.runs, rep_.default_train.score);
}

// --- the tuned preset (tuned_preset.cpp) ---------------------------------------------------
void TuneRun::write_presets() {
  TunedPresetInput in{opt_, registry_, setup_, *scene_, controller_, base_name_, tuned_name_, scene_name_, seeds_, best_u_};
  write_tuned_presets(in, doc_["preset"]);
}

// --- tuning.json, report.md, figure ----------------------------------------------------
void TuneRun::write_report(double wall) {
  rep_.scene_file = opt_.scene;
  rep_.scene_name = scene_name_;
  rep_.controller = base_name_;
  rep_.command = opt_.command_line;
  rep_.backend = backend_.text;
  rep_.objective_file = objective_file_;
  rep_.space_file = space_file_;
  rep_.out_dir = opt_.out;
  rep_.preset_name = tuned_name_;
  rep_.notes = result_.notes;
  rep_.budget = opt_.budget;
  rep_.evaluations = tracker_->evaluations();
  rep_.simulated = problem_->simulated_points();
  rep_.recorded = tracker_->evaluations() - problem_->simulated_points();
  rep_.best_index = tracker_->best().index;
  rep_.wall_seconds = wall;
  rep_.objective = objective_;
  rep_.space = setup_.space;
  rep_.tuned = setup_.space.to_physical(best_u_);
  rep_.seeds = seeds_;
  rep_.holdout = holdout_;
  write_file_atomic((out_ / "report.md").string(), report_markdown(rep_));
}

void TuneRun::print_summary() const {
  auto objective_text = [](const ReportSide& s) { return s.runs.empty() ? std::string("-") : format_double(s.score.objective); };
  auto events = [](const ReportSide& s) {
    double v = 0;
    for (const auto& m : s.runs) v += m.count("collision_events") ? m.at("collision_events") : 0.0;
    return s.runs.empty() ? std::string("-") : std::to_string(static_cast<long long>(v));
  };
  std::cout << "tuned " << base_name_ << " on " << scene_name_ << ": " << tracker_->evaluations() << " evaluations, best #"
            << tracker_->best().index << "\n";
  for (const auto& n : result_.notes) std::cout << "  " << n << "\n";
  std::cout << "objective (lower is better)  training: default " << objective_text(rep_.default_train) << " -> tuned "
            << objective_text(rep_.tuned_train) << "   held-out: default " << objective_text(rep_.default_hold) << " -> tuned "
            << objective_text(rep_.tuned_hold) << "\n";
  std::cout << "safety violation events  training: default " << events(rep_.default_train) << ", tuned "
            << events(rep_.tuned_train) << "   held-out: default " << events(rep_.default_hold) << ", tuned "
            << events(rep_.tuned_hold) << "\n";
  std::cout << "preset: " << (out_ / "controllers" / (tuned_name_ + ".yaml")).string() << "\n";
  std::cout << "use: GIBBSFLOCK_PRESET_PATH=" << (out_ / "controllers").string() << " gibbsflock run " << opt_.scene
            << " --controller " << tuned_name_ << "\n";
  std::cout << "report: " << (out_ / "report.md").string() << ", " << json_path_.string() << "\n";
}

int TuneRun::emit() {
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start_).count();
  doc_["wall_seconds"] = wall;
  save(true);
  write_report(wall);
  print_summary();
  if (!opt_.figures) return 0;
  const std::string script = find_tuning_file("", "plot_convergence.py");
  if (script.empty()) {
    std::cerr << "error: tuning/plot_convergence.py not found; no figure written\n";
    return 6;
  }
  const std::string cmd = "/usr/bin/python3 '" + script + "' '" + opt_.out + "'";
  if (std::system(cmd.c_str()) != 0) {
    std::cerr << "error: the figure script failed (" << cmd << "); tuning.json and report.md are complete\n";
    return 6;
  }
  std::cout << "figure: " << (out_ / "fig_convergence.png").string() << "\n";
  return 0;
}

}  // namespace

int run_tune(const TuneOptions& opt, Registry& registry) {
  TuneRun run(opt, registry);
  return run.run();
}

}  // namespace gibbsflock::tuning
