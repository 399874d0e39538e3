// The optimiser side: an abstract objective over the unit cube [0,1]^d and the
// backends (NLopt, Ceres) that minimise it. Nothing here knows about
// simulations, so the backends are tested on synthetic functions.
#pragma once
#include <atomic>

#include "gibbsflock/interrupt.hpp"
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace gibbsflock::tuning {

using Point = std::vector<double>;  // in [0,1]^d

struct PointResult {
  bool ok = true;      // false: the point could not be evaluated (the value is then kFailedValue)
  double value = 0.0;  // scalar objective, lower is better
  // Least-squares view (Ceres): residuals[block][k], one block per seed. May be empty for scalar-only problems.
  std::vector<std::vector<double>> residuals;
};
inline constexpr double kFailedValue = 1e3;

// The objective. evaluate() gets every point an optimiser step needs at once, so
// an implementation may run them (and their seeds) in parallel.
class Problem {
 public:
  virtual ~Problem() = default;
  virtual int dimension() const = 0;
  virtual std::vector<PointResult> evaluate(const std::vector<Point>& xs) = 0;
  // Residual layout for least squares (0 blocks: no least-squares view).
  virtual int residual_blocks() const { return 0; }
  virtual int residuals_per_block() const { return 0; }
};

// A Problem with a functional scalar objective (tests, simple uses).
class FunctionProblem : public Problem {
 public:
  using Scalar = std::function<double(const Point&)>;
  using Residuals = std::function<std::vector<std::vector<double>>(const Point&)>;
  FunctionProblem(int d, Scalar f) : d_(d), f_(std::move(f)) {}
  // Least squares: value = 0.5 * sum of squares unless `f` is also given.
  FunctionProblem(int d, int blocks, int per_block, Residuals r, Scalar f = {})
      : d_(d), blocks_(blocks), per_block_(per_block), f_(std::move(f)), r_(std::move(r)) {}
  int dimension() const override { return d_; }
  int residual_blocks() const override { return blocks_; }
  int residuals_per_block() const override { return per_block_; }
  std::vector<PointResult> evaluate(const std::vector<Point>& xs) override;

 private:
  int d_ = 0, blocks_ = 0, per_block_ = 0;
  Scalar f_;
  Residuals r_;
};

// One evaluation as the tracker saw it.
struct TrackedEvaluation {
  int index = 0;       // 0-based order of first evaluation
  std::string stage;   // e.g. "start", "GN_CRS2_LM", "LN_SBPLX", "ceres"
  Point x;
  PointResult result;
};

// Wraps a problem: evaluates each distinct point once (exact match), counts
// distinct evaluations against a limit, keeps the best so far, and reports
// progress. Backends stop when exhausted() turns true.
class Tracker {
 public:
  explicit Tracker(Problem& inner) : inner_(inner) {}
  int dimension() const { return inner_.dimension(); }
  const Problem& inner() const { return inner_; }

  // The evaluations allowed in total (distinct points, including those of earlier stages).
  void set_limit(int limit) { limit_ = limit; }
  int limit() const { return limit_; }
  void set_stage(std::string s) { stage_ = std::move(s); }
  const std::string& stage() const { return stage_; }
  // Evaluates; points beyond the limit are not evaluated (result ok = false, value kFailedValue).
  // A batch is evaluated only if every new point of it fits in the limit.
  std::vector<PointResult> evaluate(const std::vector<Point>& xs);
  PointResult evaluate_one(const Point& x) { return evaluate({x}).front(); }

  int evaluations() const { return static_cast<int>(history_.size()); }
  bool exhausted() const { return evaluations() >= limit_ || refused_ || (interruptible_ && interrupt_requested()); }
  // A batch was refused for lack of budget.
  bool refused() const { return refused_; }
  void clear_refused() { refused_ = false; }
  // Stop at the next evaluation once SIGINT/SIGTERM was received (gibbsflock/interrupt.hpp).
  void set_interruptible(bool on) { interruptible_ = on; }

  bool has_best() const { return best_ >= 0; }
  const TrackedEvaluation& best() const { return history_.at(static_cast<size_t>(best_)); }
  const std::vector<TrackedEvaluation>& history() const { return history_; }
  // Called after each new evaluation.
  std::function<void(const Tracker&, const TrackedEvaluation&)> on_evaluation;

 private:
  Problem& inner_;
  int limit_ = 1 << 30;
  bool refused_ = false;
  bool interruptible_ = false;
  std::string stage_ = "start";
  std::vector<TrackedEvaluation> history_;
  std::map<std::vector<uint64_t>, int> index_;  // exact bit pattern of x -> history index
  int best_ = -1;
};

// Which optimiser, parsed from --backend: "nlopt" (GN_CRS2_LM then LN_SBPLX),
// "nlopt:ALGO", "nlopt:ALGO+LOCAL" (the second stage polishes the best point), or "ceres".
struct BackendSpec {
  enum class Kind { Nlopt, Ceres };
  Kind kind = Kind::Nlopt;
  std::vector<std::string> stages;  // NLopt algorithm names without the NLOPT_ prefix
  std::string text;
};
BackendSpec parse_backend(const std::string& text);  // throws ConfigError
// The NLopt algorithm names this build can run (derivative-free, in the C library).
std::vector<std::string> nlopt_algorithms();

struct BackendOptions {
  int budget = 200;             // distinct evaluations in total, the start point included
  uint64_t seed = 1;            // nlopt_srand before every stage
  double polish_fraction = 0.25;  // two-stage NLopt: share of the budget for the second stage
  double initial_step = 0.1;    // local NLopt methods, in the unit cube (polish stage: half of it)
  double ceres_step = 1e-2;     // Ceres central differences: step as a fraction of each parameter's range
  int population = 0;           // NLopt population (0: the algorithm's default)
};

struct BackendResult {
  Point best;
  double best_value = 0.0;
  int evaluations = 0;
  std::vector<std::string> notes;  // per stage: algorithm, evaluations, result code
};
// What every backend returns at its end: the tracker's evaluation count and best point so far.
void take_best(const Tracker& t, BackendResult& out);

// Minimises over [0,1]^d from `start`. The start point is evaluated first.
BackendResult run_nlopt(Tracker& t, const Point& start, const std::vector<std::string>& stages, const BackendOptions& o);
BackendResult run_ceres(Tracker& t, const Point& start, const BackendOptions& o, const std::string& loss = "huber",
                        double loss_scale = 1.0);
BackendResult run_backend(Tracker& t, const Point& start, const BackendSpec& spec, const BackendOptions& o,
                          const std::string& loss = "huber", double loss_scale = 1.0);

}  // namespace gibbsflock::tuning
