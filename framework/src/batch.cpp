#include "gibbsflock/batch.hpp"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "gibbsflock/interrupt.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace gibbsflock {

std::vector<uint64_t> parse_seeds(const std::string& text) {
  std::vector<uint64_t> seeds;
  const SourceLoc where{"--seeds " + text, 0, 0};
  std::stringstream ss(text);
  std::string part;
  auto number = [&](const std::string& s) -> uint64_t {
    if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos)
      throw ConfigError(where, "", "expected seeds like 1-10 or 1,3,5; '" + s + "' is not a number");
    uint64_t v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    // Seeds are the scene's `seed`, an int64.
    if (ec != std::errc() || end != s.data() + s.size() || v > static_cast<uint64_t>(INT64_MAX))
      throw ConfigError(where, "", "seed '" + s + "' is too large (at most " + std::to_string(INT64_MAX) + ")");
    return v;
  };
  while (std::getline(ss, part, ',')) {
    const auto dash = part.find('-');
    if (dash == std::string::npos) {
      seeds.push_back(number(part));
    } else {
      const uint64_t a = number(part.substr(0, dash)), b = number(part.substr(dash + 1));
      if (b < a || b - a > 100000) throw ConfigError(where, "", "bad seed range '" + part + "'");
      for (uint64_t s = a; s <= b; ++s) seeds.push_back(s);
    }
  }
  if (seeds.empty()) throw ConfigError(where, "", "no seeds given");
  // A seed twice would run the same run twice into the same folder.
  std::vector<uint64_t> sorted = seeds;
  std::sort(sorted.begin(), sorted.end());
  for (size_t k = 1; k < sorted.size(); ++k)
    if (sorted[k] == sorted[k - 1]) throw ConfigError(where, "", "seed " + std::to_string(sorted[k]) + " is listed twice");
  return seeds;
}

namespace {
// How a failed job is named: its folder, or without one its scene and seed.
std::string job_name(const BatchJob& job) {
  if (!job.out_dir.empty()) return job.out_dir;
  return "scene " + job.scene.params.get_string("name") + ", seed " + std::to_string(job.scene.params.get_int("seed"));
}
}  // namespace

std::vector<RunResult> run_batch(const std::vector<BatchJob>& jobs, const Registry& registry, int parallel, bool force,
                                 const std::function<void(size_t, size_t)>& progress) {
  std::vector<RunResult> results(jobs.size());
  std::vector<std::string> errors(jobs.size());
  std::atomic<size_t> next{0}, done{0};
  std::atomic<bool> stopped{false};
  std::mutex mu;
  auto worker = [&] {
    while (true) {
      const size_t k = next++;
      if (k >= jobs.size() || interrupt_requested()) return;
      RunOptions o;
      o.out_dir = jobs[k].out_dir;
      o.force = force;
      o.threads = 1;
      try {
        results[k] = run_scene(jobs[k].scene, registry, o);
      } catch (const RunInterrupted&) {
        stopped = true;  // the folder is marked interrupted; the batch ends below
        return;
      } catch (const std::exception& e) {
        errors[k] = job_name(jobs[k]) + ": " + e.what();
      }
      const size_t d = ++done;
      if (progress) {
        std::lock_guard<std::mutex> lock(mu);
        progress(d, jobs.size());
      }
    }
  };
  const int n = std::max(1, std::min<int>(parallel, static_cast<int>(jobs.size())));
  std::vector<std::thread> pool;
  for (int t = 0; t < n; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (stopped || (interrupt_requested() && done.load() < jobs.size()))
    throw RunInterrupted("interrupted after " + std::to_string(done.load()) + " of " + std::to_string(jobs.size()) +
                         " runs");
  for (const auto& e : errors)
    if (!e.empty()) throw RunErrorInBatch(e);
  return results;
}

const std::vector<std::string>& summary_metrics() {
  static const std::vector<std::string> m = {"r_dev",         "u_avg",         "u_avg_applied", "L_avg",
                                             "r_static_min",  "r_dynamic_min", "r_inter_min",   "t_cal_avg",
                                             "steady_nn_distance", "candidates_per_robot_step",
                                             "iterations_per_robot_step", "collision_events"};
  return m;
}

std::vector<std::pair<std::string, double>> summary_of(const RunMetrics& m) {
  auto num = [](double v) { return std::isfinite(v) ? v : NAN; };
  const OverallResult& o = m.overall;
  std::vector<std::pair<std::string, double>> out = {
      {"r_dev", o.r_dev},       {"u_avg", o.u_avg},
      {"u_avg_applied", o.u_avg_applied}, {"L_avg", o.L_avg},
      {"r_static_min", num(o.r_static_min)}, {"r_dynamic_min", num(o.r_dynamic_min)},
      {"r_inter_min", num(o.r_inter_min)},   {"t_cal_avg", m.timing.t_cal_avg}};
  // Groups in name order, whatever order they came in, so the mean is summed alike everywhere.
  std::vector<const GroupResult*> groups;
  for (const GroupResult& g : m.groups) groups.push_back(&g);
  std::sort(groups.begin(), groups.end(), [](const GroupResult* a, const GroupResult* b) { return a->name < b->name; });
  double nn = 0;
  int count = 0;
  for (const GroupResult* g : groups)
    if (g->steady_nn_distance) {
      nn += *g->steady_nn_distance;
      ++count;
    }
  out.emplace_back("steady_nn_distance", count ? nn / count : NAN);
  out.emplace_back("candidates_per_robot_step", m.controller_stats.candidates_per_robot_step);
  out.emplace_back("iterations_per_robot_step", m.controller_stats.iterations_per_robot_step);
  out.emplace_back("collision_events", static_cast<double>(m.collision_events));
  return out;
}

namespace {

struct Stats {
  json mean = json::object(), std = json::object();
  json collisions = json::object();
  double success_rate = 0;
};

Stats aggregate(const std::vector<RunResult>& runs) {
  Stats s;
  std::vector<std::vector<double>> values(summary_metrics().size());
  int successes = 0;
  for (const auto& r : runs) {
    const auto sm = summary_of(r.metrics);
    for (size_t k = 0; k < sm.size(); ++k)
      if (std::isfinite(sm[k].second)) values[k].push_back(sm[k].second);
    for (const RuleResult& c : r.metrics.collisions) s.collisions[c.name] = s.collisions.value(c.name, 0) + c.events;
    successes += r.success ? 1 : 0;
  }
  for (size_t k = 0; k < values.size(); ++k) {
    const auto& v = values[k];
    const std::string& name = summary_metrics()[k];
    if (v.empty()) {
      s.mean[name] = nullptr;
      s.std[name] = nullptr;
      continue;
    }
    double m = 0;
    for (double x : v) m += x;
    m /= static_cast<double>(v.size());
    double var = 0;
    for (double x : v) var += (x - m) * (x - m);
    const double sd = v.size() > 1 ? std::sqrt(var / static_cast<double>(v.size() - 1)) : 0.0;
    s.mean[name] = m;
    s.std[name] = sd;
  }
  s.success_rate = runs.empty() ? 0.0 : static_cast<double>(successes) / static_cast<double>(runs.size());
  return s;
}

std::string cell(const json& mean, const json& sd, int prec) {
  if (mean.is_null()) return "-";
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.*f ± %.*f", prec, mean.get<double>(), prec, sd.get<double>());
  return buf;
}

void write_text(const fs::path& p, const std::string& text) { write_file_atomic(p.string(), text); }

const char* kUnits[][2] = {{"r_dev", "m"},          {"u_avg", "m/s²"},         {"u_avg_applied", "m/s²"},
                           {"L_avg", "m"},          {"r_static_min", "m"},     {"r_dynamic_min", "m"},
                           {"r_inter_min", "m"},    {"t_cal_avg", "s"},        {"steady_nn_distance", "m"},
                           {"candidates_per_robot_step", ""}, {"iterations_per_robot_step", ""}, {"collision_events", ""}};
std::string unit_of(const std::string& m) {
  for (const auto& u : kUnits)
    if (m == u[0]) return u[1];
  return "";
}

}  // namespace

void write_comparison(const std::string& out, const ComparisonInput& in) {
  json j;
  j["scene"] = in.scene_name;
  j["seeds"] = in.seeds;
  j["controllers"] = in.controllers;
  j["metrics"] = summary_metrics();
  json results = json::object();
  std::ostringstream md;
  md << "# Comparison on `" << in.scene_name << "`\n\nSeeds:";
  for (auto s : in.seeds) md << " " << s;
  md << " (mean ± sample std over seeds; collision events summed over seeds, per safety rule)\n\n";
  md << "| metric |";
  for (const auto& c : in.controllers) md << " " << c << " |";
  md << "\n|---|";
  for (size_t k = 0; k < in.controllers.size(); ++k) md << "---|";
  md << "\n";
  std::vector<Stats> stats;
  for (size_t c = 0; c < in.controllers.size(); ++c) {
    Stats s = aggregate(in.results[c]);
    json r;
    r["runs"] = json::array();
    for (size_t k = 0; k < in.seeds.size(); ++k) {
      json run;
      run["seed"] = in.seeds[k];
      run["dir"] = in.dirs[c][k];
      run["success"] = in.results[c][k].success;
      for (const auto& [name, v] : summary_of(in.results[c][k].metrics))
        run[name] = std::isfinite(v) ? json(v) : json(nullptr);
      r["runs"].push_back(run);
    }
    r["mean"] = s.mean;
    r["std"] = s.std;
    r["collision_events"] = s.collisions;
    r["success_rate"] = s.success_rate;
    results[in.controllers[c]] = r;
    stats.push_back(std::move(s));
  }
  j["results"] = results;
  md << "| success rate |";
  for (const auto& s : stats) md << " " << static_cast<int>(std::lround(100 * s.success_rate)) << " % |";
  md << "\n";
  for (const char* rule : {"inter_robot", "static", "dynamic", "arena"}) {
    md << "| collisions: " << rule << " |";
    for (const auto& s : stats) md << " " << s.collisions.value(rule, 0) << " |";
    md << "\n";
  }
  for (const auto& m : summary_metrics()) {
    if (m == "collision_events") continue;
    const std::string u = unit_of(m);
    md << "| " << m << (u.empty() ? "" : " [" + u + "]") << " |";
    for (const auto& s : stats) md << " " << cell(s.mean[m], s.std[m], m == "t_cal_avg" ? 6 : 4) << " |";
    md << "\n";
  }
  md << "\nSafety rules: inter-robot ‖p_ij‖ > 2r_c, static ‖p_iβ‖ > r_c, dynamic ‖p_iβ‖ > r_c + r_β. "
        "t_cal_avg is wall time on this machine (all robots' control computation per step).\n";
  write_text(fs::path(out) / "comparison.json", j.dump(2) + "\n");
  write_text(fs::path(out) / "comparison.md", md.str());
}

void write_sweep(const std::string& out, const SweepInput& in) {
  json j;
  j["kind"] = "sweep";
  j["scene"] = in.scene_name;
  j["parameter"] = in.parameter;
  j["seeds"] = in.seeds;
  json values = json::array();
  for (const auto& v : in.values) {
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    values.push_back(end && *end == '\0' ? json(x) : json(v));
  }
  j["values"] = values;
  std::ostringstream md;
  md << "# Sweep of `" << in.parameter << "` on `" << in.scene_name << "`\n\n| " << in.parameter
     << " | success | collisions |";
  for (const auto& m : summary_metrics())
    if (m != "collision_events") md << " " << m << " |";
  md << "\n|---|---|---|";
  for (size_t k = 1; k < summary_metrics().size(); ++k) md << "---|";
  md << "\n";
  json results = json::array();
  for (size_t v = 0; v < in.values.size(); ++v) {
    Stats s = aggregate(in.results[v]);
    json r;
    r["value"] = values[v];
    r["mean"] = s.mean;
    r["std"] = s.std;
    r["collision_events"] = s.collisions;
    r["success_rate"] = s.success_rate;
    r["candidates_per_robot_step"] = s.mean["candidates_per_robot_step"];
    r["iterations_per_robot_step"] = s.mean["iterations_per_robot_step"];
    r["dirs"] = in.dirs[v];
    results.push_back(r);
    int64_t col = 0;
    for (const auto& [rule, c] : s.collisions.items()) col += c.get<int64_t>();
    md << "| " << in.values[v] << " | " << static_cast<int>(std::lround(100 * s.success_rate)) << " % | " << col << " |";
    for (const auto& m : summary_metrics())
      if (m != "collision_events") md << " " << cell(s.mean[m], s.std[m], m == "t_cal_avg" ? 6 : 4) << " |";
    md << "\n";
  }
  j["results"] = results;
  write_text(fs::path(out) / "sweep.json", j.dump(2) + "\n");
  write_text(fs::path(out) / "sweep.md", md.str());
}

}  // namespace gibbsflock
