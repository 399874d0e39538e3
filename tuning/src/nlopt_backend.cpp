// NLopt: any derivative-free algorithm by name over the unit cube, with the
// budget enforced by the tracker (nlopt_force_stop) and NLopt's seed set.
#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <stdexcept>
#include <string>

#include "gibbsflock/tuning/optimizer.hpp"

namespace gibbsflock::tuning {

namespace {

struct Context {
  Tracker* tracker = nullptr;
  nlopt_opt opt = nullptr;
  std::exception_ptr error;
};

double objective(unsigned n, const double* x, double* grad, void* data) {
  auto* c = static_cast<Context*>(data);
  if (grad)
    for (unsigned i = 0; i < n; ++i) grad[i] = 0.0;  // never asked: only derivative-free algorithms are allowed
  try {
    if (c->tracker->exhausted()) {
      nlopt_force_stop(c->opt);
      return kFailedValue;
    }
    const PointResult r = c->tracker->evaluate_one(Point(x, x + n));
    if (c->tracker->exhausted()) nlopt_force_stop(c->opt);
    return r.value;
  } catch (...) {
    c->error = std::current_exception();
    nlopt_force_stop(c->opt);
    return kFailedValue;
  }
}

bool is_local(const std::string& name) { return name.rfind("LN_", 0) == 0; }
bool needs_local(const std::string& name) {
  return name.find("MLSL") != std::string::npos || name.find("AUGLAG") != std::string::npos;
}

std::string result_name(nlopt_result r) {
  const char* s = nlopt_result_to_string(r);
  return s ? s : std::to_string(static_cast<int>(r));
}

}  // namespace

BackendResult run_nlopt(Tracker& t, const Point& start, const std::vector<std::string>& stages, const BackendOptions& o) {
  if (stages.empty()) throw std::invalid_argument("run_nlopt: no algorithm");
  const unsigned d = static_cast<unsigned>(t.dimension());
  BackendResult out;
  Point x0 = start;
  for (auto& v : x0) v = std::clamp(v, 0.0, 1.0);
  t.set_limit(o.budget);
  t.set_stage("start");
  if (o.budget >= 1) t.evaluate_one(x0);

  const int polish = stages.size() > 1 ? static_cast<int>(std::lround(o.budget * o.polish_fraction)) : 0;
  for (size_t s = 0; s < stages.size(); ++s) {
    const std::string& name = stages[s];
    const int limit = s + 1 < stages.size() ? o.budget - polish : o.budget;
    t.set_limit(limit);
    t.clear_refused();
    t.set_stage(name);
    const int before = t.evaluations();
    if (t.exhausted()) {
      out.notes.push_back(name + ": no budget left");
      continue;
    }
    const nlopt_algorithm alg = nlopt_algorithm_from_string(name.c_str());
    nlopt_opt opt = nlopt_create(alg, d);
    if (!opt) throw std::runtime_error("nlopt_create failed for " + name);
    Context ctx{&t, opt, nullptr};
    std::vector<double> lo(d, 0.0), hi(d, 1.0);
    nlopt_set_lower_bounds(opt, lo.data());
    nlopt_set_upper_bounds(opt, hi.data());
    nlopt_set_min_objective(opt, objective, &ctx);
    // A safety net only: the tracker's limit is what stops a stage.
    nlopt_set_maxeval(opt, std::max(100, 20 * (limit - before)));
    if (o.population > 0) nlopt_set_population(opt, static_cast<unsigned>(o.population));
    const double step = s == 0 ? o.initial_step : 0.5 * o.initial_step;
    if (is_local(name)) {
      std::vector<double> dx(d, step);
      nlopt_set_initial_step(opt, dx.data());
      nlopt_set_xtol_abs1(opt, 1e-6);
    }
    if (needs_local(name)) {
      // Loose local tolerances (MLSL would otherwise force ftol_rel 1e-15, far too tight for a simulation).
      nlopt_opt local = nlopt_create(NLOPT_LN_SBPLX, d);
      nlopt_set_ftol_rel(local, 1e-3);
      nlopt_set_xtol_abs1(local, 1e-4);
      nlopt_set_maxeval(local, std::max(20, (limit - before) / 5));
      std::vector<double> dx(d, step);
      nlopt_set_initial_step(local, dx.data());
      nlopt_set_local_optimizer(opt, local);
      nlopt_destroy(local);
    }
    Point x = s == 0 ? x0 : t.best().x;
    double f = 0;
    nlopt_srand(static_cast<unsigned long>(o.seed));  // NLopt's RNG is thread-local: seed in this (the calling) thread
    const nlopt_result r = nlopt_optimize(opt, x.data(), &f);
    nlopt_destroy(opt);
    if (ctx.error) std::rethrow_exception(ctx.error);
    std::string why = result_name(r);
    if (r == NLOPT_FORCED_STOP) why += t.exhausted() ? " (budget of the stage reached)" : "";
    out.notes.push_back(name + ": " + std::to_string(t.evaluations() - before) + " evaluations, " + why);
    if (r < 0 && r != NLOPT_FORCED_STOP && r != NLOPT_ROUNDOFF_LIMITED)
      out.notes.back() += " (NLopt reported a failure; the best point so far is kept)";
  }
  take_best(t, out);
  return out;
}

}  // namespace gibbsflock::tuning
