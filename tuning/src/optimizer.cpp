#include "gibbsflock/tuning/optimizer.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>

#include "gibbsflock/config.hpp"
#include "gibbsflock/params.hpp"

namespace gibbsflock::tuning {

std::vector<PointResult> FunctionProblem::evaluate(const std::vector<Point>& xs) {
  std::vector<PointResult> out;
  for (const auto& x : xs) {
    PointResult r;
    if (r_) {
      r.residuals = r_(x);
      if (f_) {
        r.value = f_(x);
      } else {
        double s = 0;
        for (const auto& b : r.residuals)
          for (double v : b) s += v * v;
        r.value = 0.5 * s;
      }
    } else {
      r.value = f_(x);
    }
    if (!std::isfinite(r.value)) {
      r.ok = false;
      r.value = kFailedValue;
    }
    out.push_back(std::move(r));
  }
  return out;
}

namespace {
std::vector<uint64_t> bits(const Point& x) {
  std::vector<uint64_t> b(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    const double v = x[i] == 0.0 ? 0.0 : x[i];  // -0 and +0 are the same point
    std::memcpy(&b[i], &v, sizeof v);
  }
  return b;
}
}  // namespace

std::vector<PointResult> Tracker::evaluate(const std::vector<Point>& xs_in) {
  std::vector<Point> xs = xs_in;
  for (auto& x : xs)
    for (auto& v : x) v = std::clamp(v, 0.0, 1.0);
  std::vector<PointResult> out(xs.size());
  std::vector<int> slot(xs.size(), -1);  // index into `fresh`, or -1 when known
  std::vector<Point> fresh;
  std::map<std::vector<uint64_t>, int> fresh_index;
  for (size_t i = 0; i < xs.size(); ++i) {
    const auto key = bits(xs[i]);
    if (const auto it = index_.find(key); it != index_.end()) {
      out[i] = history_[static_cast<size_t>(it->second)].result;
      continue;
    }
    const auto f = fresh_index.find(key);
    if (f != fresh_index.end()) {
      slot[i] = f->second;
    } else {
      slot[i] = static_cast<int>(fresh.size());
      fresh_index[key] = slot[i];
      fresh.push_back(xs[i]);
    }
  }
  if (fresh.empty()) return out;
  if (evaluations() + static_cast<int>(fresh.size()) > limit_ || (interruptible_ && interrupt_requested())) {
    refused_ = true;
    for (size_t i = 0; i < xs.size(); ++i)
      if (slot[i] >= 0) out[i] = PointResult{false, kFailedValue, {}};
    return out;
  }
  const auto results = inner_.evaluate(fresh);
  for (size_t k = 0; k < fresh.size(); ++k) {
    TrackedEvaluation e;
    e.index = evaluations();
    e.stage = stage_;
    e.x = fresh[k];
    e.result = results.at(k);
    if (!e.result.ok || !std::isfinite(e.result.value)) {
      e.result.ok = false;
      e.result.value = kFailedValue;
    }
    index_[bits(e.x)] = e.index;
    history_.push_back(e);
    if (best_ < 0 || e.result.value < history_[static_cast<size_t>(best_)].result.value) best_ = e.index;
    if (on_evaluation) on_evaluation(*this, history_.back());
  }
  for (size_t i = 0; i < xs.size(); ++i)
    if (slot[i] >= 0) out[i] = history_[static_cast<size_t>(index_.at(bits(xs[i])))].result;
  return out;
}

namespace {

std::string upper(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (s.rfind("NLOPT_", 0) == 0) s = s.substr(6);
  return s;
}

// Why an algorithm cannot be used here ("" if it can).
std::string unusable(nlopt_algorithm a) {
  const std::string n = nlopt_algorithm_to_string(a);
  if (a == NLOPT_GN_AGS || a == NLOPT_GD_STOGO || a == NLOPT_GD_STOGO_RAND)
    return n + " is implemented in C++ and is not in the C library libnlopt.so this build links";
  if (n.rfind("LD_", 0) == 0 || n.rfind("GD_", 0) == 0)
    return n + " needs gradients, which a simulation does not give; use a derivative-free (LN_ or GN_) algorithm";
  return "";
}

}  // namespace

std::vector<std::string> nlopt_algorithms() {
  std::vector<std::string> out;
  for (int a = 0; a < NLOPT_NUM_ALGORITHMS; ++a)
    if (unusable(static_cast<nlopt_algorithm>(a)).empty()) out.emplace_back(nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(a)));
  return out;
}

BackendSpec parse_backend(const std::string& text) {
  const SourceLoc where{"--backend " + text, 0, 0};
  BackendSpec b;
  b.text = text;
  if (text == "ceres") {
    b.kind = BackendSpec::Kind::Ceres;
    return b;
  }
  if (text == "nlopt") {
    b.stages = {"GN_CRS2_LM", "LN_SBPLX"};
    return b;
  }
  if (text.rfind("nlopt:", 0) != 0)
    throw ConfigError(where, "", "expected nlopt, nlopt:ALGORITHM, nlopt:GLOBAL+LOCAL or ceres");
  std::string rest = text.substr(6);
  size_t start = 0;
  while (true) {
    const size_t plus = rest.find('+', start);
    const std::string name = upper(rest.substr(start, plus == std::string::npos ? std::string::npos : plus - start));
    const int a = name.empty() ? -1 : static_cast<int>(nlopt_algorithm_from_string(name.c_str()));
    if (a < 0 || a >= NLOPT_NUM_ALGORITHMS) {
      const auto names = nlopt_algorithms();
      std::string msg = "unknown NLopt algorithm '" + name + "'";
      std::string hint;
      for (const auto& n : names)
        if (!name.empty() && n.rfind(name, 0) == 0 && hint.empty()) hint = n;  // a prefix: GN_CRS2 -> GN_CRS2_LM
      if (hint.empty()) hint = nearest_name(name, names);
      if (!hint.empty()) msg += "; did you mean '" + hint + "'?";
      msg += " Usable here:";
      for (const auto& n : names) msg += " " + n;
      throw ConfigError(where, "", msg);
    }
    const std::string why = unusable(static_cast<nlopt_algorithm>(a));
    if (!why.empty()) throw ConfigError(where, "", why);
    b.stages.push_back(nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(a)));
    if (plus == std::string::npos) break;
    start = plus + 1;
  }
  if (b.stages.size() > 2) throw ConfigError(where, "", "at most two stages (GLOBAL+LOCAL)");
  return b;
}

void take_best(const Tracker& t, BackendResult& out) {
  out.evaluations = t.evaluations();
  if (t.has_best()) {
    out.best = t.best().x;
    out.best_value = t.best().result.value;
  }
}

BackendResult run_backend(Tracker& t, const Point& start, const BackendSpec& spec, const BackendOptions& o,
                          const std::string& loss, double loss_scale) {
  if (spec.kind == BackendSpec::Kind::Ceres) return run_ceres(t, start, o, loss, loss_scale);
  return run_nlopt(t, start, spec.stages, o);
}

}  // namespace gibbsflock::tuning
