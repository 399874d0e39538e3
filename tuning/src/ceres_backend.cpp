// Ceres: bounded Levenberg-Marquardt on the residuals of metric targets, one
// residual block per seed with a robust loss. Derivatives are central
// differences taken here (not ceres::NumericDiffCostFunction) so that
//  - the step is a fraction of each parameter's range (the unit cube), never
//    |x| * 1e-6, which is pure noise on a simulation and collapses near 0;
//  - all 2d+1 points of a Jacobian go to the problem in one batch (they run in
//    parallel) and every seed's block reuses them (common random numbers);
//  - steps are clamped into the bounds (one-sided differences at a bound).
#include <ceres/ceres.h>
#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "gibbsflock/tuning/optimizer.hpp"

namespace gibbsflock::tuning {

namespace {

class SeedCost : public ceres::CostFunction {
 public:
  SeedCost(Tracker& t, int block, int residuals, int d, double h) : t_(t), block_(block), d_(d), h_(h) {
    set_num_residuals(residuals);
    mutable_parameter_block_sizes()->push_back(d);
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* p = parameters[0];
    Point x(p, p + d_);
    for (auto& v : x) v = std::clamp(v, 0.0, 1.0);
    const bool jac = jacobians != nullptr && jacobians[0] != nullptr;
    std::vector<Point> pts{x};
    if (jac)
      for (int j = 0; j < d_; ++j) {
        Point a = x, b = x;
        a[static_cast<size_t>(j)] = std::min(1.0, x[static_cast<size_t>(j)] + h_);
        b[static_cast<size_t>(j)] = std::max(0.0, x[static_cast<size_t>(j)] - h_);
        pts.push_back(a);
        pts.push_back(b);
      }
    const auto res = t_.evaluate(pts);
    const size_t m = static_cast<size_t>(num_residuals());
    for (const auto& r : res)
      if (!r.ok || r.residuals.size() <= static_cast<size_t>(block_) || r.residuals[static_cast<size_t>(block_)].size() != m)
        return false;
    const auto& r0 = res[0].residuals[static_cast<size_t>(block_)];
    for (size_t k = 0; k < m; ++k) residuals[k] = r0[k];
    if (jac) {
      for (int j = 0; j < d_; ++j) {
        const auto& rp = res[static_cast<size_t>(1 + 2 * j)].residuals[static_cast<size_t>(block_)];
        const auto& rm = res[static_cast<size_t>(2 + 2 * j)].residuals[static_cast<size_t>(block_)];
        const double dx = pts[static_cast<size_t>(1 + 2 * j)][static_cast<size_t>(j)] -
                          pts[static_cast<size_t>(2 + 2 * j)][static_cast<size_t>(j)];
        for (size_t k = 0; k < m; ++k)
          jacobians[0][k * static_cast<size_t>(d_) + static_cast<size_t>(j)] = dx > 0 ? (rp[k] - rm[k]) / dx : 0.0;
      }
    }
    return true;
  }

 private:
  Tracker& t_;
  int block_, d_;
  double h_;
};

class BudgetCallback : public ceres::IterationCallback {
 public:
  explicit BudgetCallback(const Tracker& t) : t_(t) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    return t_.exhausted() ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  const Tracker& t_;
};

}  // namespace

BackendResult run_ceres(Tracker& t, const Point& start, const BackendOptions& o, const std::string& loss,
                        double loss_scale) {
  const int d = t.dimension();
  const int blocks = t.inner().residual_blocks(), m = t.inner().residuals_per_block();
  if (blocks <= 0 || m <= 0) throw std::invalid_argument("the ceres backend needs a problem with residual blocks");
  if (!(o.ceres_step > 0 && o.ceres_step < 0.5)) throw std::invalid_argument("the Ceres step must be in (0, 0.5)");
  // Ceres logs through glog; its termination message goes into the notes instead.
  if (!google::IsGoogleLoggingInitialized()) {
    FLAGS_logtostderr = true;
    FLAGS_minloglevel = google::GLOG_FATAL;
    google::InitGoogleLogging("gibbsflock-tune");
  }
  BackendResult out;
  std::vector<double> x(start);
  for (auto& v : x) v = std::clamp(v, 0.0, 1.0);
  t.set_limit(o.budget);
  t.set_stage("start");
  if (o.budget >= 1) t.evaluate_one(x);
  t.set_stage("ceres");

  ceres::Problem problem;
  for (int b = 0; b < blocks; ++b) {
    ceres::LossFunction* lf = nullptr;
    if (loss == "huber") lf = new ceres::HuberLoss(loss_scale);
    else if (loss == "cauchy") lf = new ceres::CauchyLoss(loss_scale);
    else if (loss != "none") throw std::invalid_argument("unknown loss '" + loss + "'");
    problem.AddResidualBlock(new SeedCost(t, b, m, d, o.ceres_step), lf, x.data());
  }
  for (int j = 0; j < d; ++j) {
    problem.SetParameterLowerBound(x.data(), j, 0.0);
    problem.SetParameterUpperBound(x.data(), j, 1.0);
  }
  ceres::Solver::Options opts;
  opts.linear_solver_type = ceres::DENSE_QR;
  opts.minimizer_type = ceres::TRUST_REGION;
  opts.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  opts.logging_type = ceres::SILENT;
  opts.minimizer_progress_to_stdout = false;
  opts.num_threads = 1;  // the parallelism is inside each batch of points
  opts.max_num_iterations = 100000;
  opts.max_solver_time_in_seconds = 1e9;
  BudgetCallback cb(t);
  opts.callbacks.push_back(&cb);
  ceres::Solver::Summary summary;
  if (!t.exhausted()) ceres::Solve(opts, &problem, &summary);
  std::string why = ceres::TerminationTypeToString(summary.termination_type);
  if (t.exhausted()) why += " (budget reached)";
  out.notes.push_back("ceres: " + std::to_string(t.evaluations() - 1) + " evaluations, " +
                      std::to_string(summary.iterations.size()) + " iterations, " + why + ": " + summary.message);
  take_best(t, out);
  return out;
}

}  // namespace gibbsflock::tuning
