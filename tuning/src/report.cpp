#include "gibbsflock/tuning/report.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace gibbsflock::tuning {

MeanStd mean_std(const std::vector<MetricValues>& runs, const std::string& metric) {
  MeanStd r;
  std::vector<double> v;
  for (const auto& m : runs) {
    const auto it = m.find(metric);
    if (it != m.end() && std::isfinite(it->second)) v.push_back(it->second);
  }
  r.n = static_cast<int>(v.size());
  if (v.empty()) return r;
  for (double x : v) r.mean += x;
  r.mean /= static_cast<double>(v.size());
  double var = 0;
  for (double x : v) var += (x - r.mean) * (x - r.mean);
  r.std = v.size() > 1 ? std::sqrt(var / static_cast<double>(v.size() - 1)) : 0.0;
  return r;
}

// 1-4,7,9-10
std::string seeds_compact(const std::vector<uint64_t>& s) {
  std::string out;
  for (size_t i = 0; i < s.size();) {
    size_t j = i;
    while (j + 1 < s.size() && s[j + 1] == s[j] + 1) ++j;
    if (!out.empty()) out += ',';
    out += std::to_string(s[i]);
    if (j > i) {
      out += '-';
      out += std::to_string(s[j]);
    }
    i = j + 1;
  }
  return out;
}

namespace {

std::string f(double x, int prec = 4) {
  if (!std::isfinite(x)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", prec, x);
  return buf;
}

std::string g(double x) {
  if (!std::isfinite(x)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

std::string cell(const std::vector<MetricValues>& runs, const std::string& metric, bool sum) {
  if (runs.empty()) return "-";
  const MeanStd s = mean_std(runs, metric);
  if (s.n == 0) return "-";
  if (sum) return g(s.mean * s.n);
  return f(s.mean) + " ± " + f(s.std);
}

std::string seeds_text(const std::vector<uint64_t>& s) {
  std::string out;
  for (uint64_t x : s) {
    if (!out.empty()) out += ' ';
    out += std::to_string(x);
  }
  return out;
}

double violations(const std::vector<MetricValues>& runs) {
  double v = 0;
  for (const auto& m : runs) {
    const auto it = m.find("collision_events");
    if (it != m.end() && std::isfinite(it->second)) v += it->second;
  }
  return v;
}

std::string verdict(const ReportSide& d, const ReportSide& t) {
  if (d.runs.empty() || t.runs.empty()) return "-";
  if (t.score.objective < d.score.objective) return "tuned is better";
  if (t.score.objective > d.score.objective) return "default is better";
  return "equal";
}

}  // namespace

std::string report_markdown(const ReportInput& in) {
  std::ostringstream o;
  o << "# Tuning `" << in.controller << "` on `" << in.scene_name << "`\n\n";
  o << "Command: `" << in.command << "`\n\n";
  o << "- scene: `" << in.scene_file << "`; search space: `" << in.space_file << "` (" << in.space.size()
    << " parameters); objective: `" << in.objective_file << "` ("
    << (in.objective.mode == Objective::Mode::Product ? "product of [0,1] transfer functions" : "weighted sum") << ", "
    << (in.objective.aggregate == Objective::Aggregate::Mean ? "mean" : "worst") << " over seeds)\n";
  o << "- backend: `" << in.backend << "`; budget " << in.budget << " evaluations; used " << in.evaluations << " ("
    << in.simulated << " simulated now, " << in.recorded << " re-used from tuning.json), each = one run per training seed\n";
  for (const auto& n : in.notes) o << "  - " << n << "\n";
  if (in.interrupted) o << "- **interrupted**: the result is the best point evaluated before the stop\n";
  o << "- training seeds: " << seeds_text(in.seeds) << "; held-out seeds: " << (in.holdout.empty() ? "none" : seeds_text(in.holdout))
    << "\n";
  o << "- best evaluation: #" << in.best_index << "; wall time " << f(in.wall_seconds, 1) << " s\n\n";
  o << "Objective: lower is better; without any safety violation it lies in [0, 1] (product: 1 - F with F the "
       "seed-mean of the per-seed product of transfer functions); any violation of a safety rule puts a candidate at "
       ">= 2, behind every collision-free one.\n\n";

  o << "## Result\n\n";
  o << "| | default (train) | tuned (train) | default (held-out) | tuned (held-out) |\n|---|---|---|---|---|\n";
  auto obj = [](const ReportSide& s) { return s.runs.empty() ? std::string("-") : f(s.score.objective); };
  auto sc = [](const ReportSide& s) { return s.runs.empty() ? std::string("-") : f(s.score.score); };
  o << "| objective | " << obj(in.default_train) << " | " << obj(in.tuned_train) << " | " << obj(in.default_hold) << " | "
    << obj(in.tuned_hold) << " |\n";
  o << "| " << (in.objective.mode == Objective::Mode::Product ? "F (higher is better)" : "weighted sum (lower is better)")
    << " | " << sc(in.default_train) << " | " << sc(in.tuned_train) << " | " << sc(in.default_hold) << " | "
    << sc(in.tuned_hold) << " |\n";
  auto viol = [](const ReportSide& s) { return s.runs.empty() ? std::string("-") : g(violations(s.runs)); };
  o << "| safety violation events (sum) | " << viol(in.default_train) << " | " << viol(in.tuned_train) << " | "
    << viol(in.default_hold) << " | " << viol(in.tuned_hold) << " |\n\n";
  o << "Training: " << verdict(in.default_train, in.tuned_train) << ". Held-out: " << verdict(in.default_hold, in.tuned_hold)
    << ".\n\n";

  o << "## Parameters\n\n| path | default | tuned | bounds | scale | declared |\n|---|---|---|---|---|---|\n";
  for (size_t i = 0; i < in.space.size(); ++i) {
    const auto& d = in.space.dims[i];
    o << "| `" << d.path << "` | " << g(d.start) << (d.start_clamped ? " (clamped)" : "") << " | "
      << (i < in.tuned.size() ? g(in.tuned[i]) : "-") << " | [" << g(d.lower) << ", " << g(d.upper) << "]"
      << (d.unit.empty() ? "" : " " + d.unit) << " | " << (d.log ? "log" : "linear") << " | " << d.declared << " |\n";
  }
  o << "\n## Metrics\n\nMean ± sample std over seeds (event counts: sum over seeds).\n\n";
  o << "| metric | default (train) | tuned (train) | default (held-out) | tuned (held-out) |\n|---|---|---|---|---|\n";
  for (const auto& [name, doc] : metric_catalogue()) {
    const bool sum = name.rfind("events_", 0) == 0 || name == "collision_events" || name == "violation_steps";
    o << "| " << name << " | " << cell(in.default_train.runs, name, sum) << " | " << cell(in.tuned_train.runs, name, sum)
      << " | " << cell(in.default_hold.runs, name, sum) << " | " << cell(in.tuned_hold.runs, name, sum) << " |\n";
  }
  o << "\n## Objective terms\n\n| metric | sense | good / target | bad / tolerance | weight |\n|---|---|---|---|---|\n";
  for (const auto& t : in.objective.terms) {
    const bool tg = t.sense == Sense::Target;
    o << "| " << t.metric << " | " << (t.sense == Sense::Minimize ? "minimize" : t.sense == Sense::Maximize ? "maximize" : "target")
      << " | " << g(tg ? t.target : t.good) << " | " << g(tg ? t.tolerance : t.bad) << " | " << g(t.weight) << " |\n";
  }
  o << "\n## Use the tuned preset\n\n```\nGIBBSFLOCK_PRESET_PATH=" << in.out_dir << "/controllers gibbsflock run "
    << in.scene_file << " --controller " << in.preset_name << "\ngibbsflock compare " << in.scene_file
    << " --controllers " << in.controller << " --tuned " << in.out_dir << " --seeds "
    << (in.holdout.empty() ? std::string("1") : seeds_compact(in.holdout)) << "\n```\n";
  return o.str();
}

}  // namespace gibbsflock::tuning
