// The tuning objective: terms over the run metrics, scored per seed either as a
// product of [0,1] transfer functions (Vasarhelyi style) or as a weighted sum,
// then aggregated over the seeds. Lower `objective` is better. Any violation of
// a safety rule makes a candidate worse than every collision-free one.
#pragma once
#include <map>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "gibbsflock/metrics.hpp"
#include "gibbsflock/params.hpp"
#include "gibbsflock/scene.hpp"

namespace gibbsflock::tuning {

// What a metric value is scored against: the scene's own numbers.
struct SceneFacts {
  double duration = 0.0;        // s
  double straight_length = 1.0; // mean over groups of |goal - start| (m)
  double sensing_radius = 0.0;  // m
  int robots = 0;
  int64_t steps = 0;
};
SceneFacts scene_facts(const LoadedScene& scene);

// The metrics of one run (per seed), by name; NaN where not measured.
using MetricValues = std::map<std::string, double>;
// Every metric name extract_metrics writes, with a one-line meaning.
const std::vector<std::pair<std::string, std::string>>& metric_catalogue();
MetricValues extract_metrics(const RunMetrics& run, const SceneFacts& facts);

enum class Sense { Minimize, Maximize, Target };

struct Term {
  std::string metric;
  Sense sense = Sense::Minimize;
  double good = 0.0, bad = 1.0;       // minimize / maximize: badness 0 at good, 1 at bad (linear)
  double target = 0.0, tolerance = 1.0;  // target: badness |m - target| / tolerance
  double weight = 1.0;  // product: exponent of the factor; sum and ceres: weight
  SourceLoc loc;
  // Linear badness (0 at good, 1 at bad; not clamped). NaN metric -> 1.
  double badness(double m) const;
};

struct Objective {
  enum class Mode { Product, Sum };
  enum class Aggregate { Mean, Worst };
  std::string file;
  Mode mode = Mode::Product;
  Aggregate aggregate = Aggregate::Mean;
  double floor = 0.0;  // product: each factor is floor + (1 - floor) * (1 - clamp(badness))
  std::vector<Term> terms;
  // Safety (every mode): the rules are the scene's (inter-robot > 2 r_c, static > r_c, dynamic > r_c + r_beta, arena).
  double severity_weight = 10.0;  // collided objective = 2 + severity_weight * severity + (within [0,1])
  double safety_margin = 0.05;    // ceres: clearance (m) beyond each rule's threshold that the residual asks for
  double safety_weight = 10.0;    // ceres: weight of the safety residuals
  // Ceres
  std::string loss = "huber";  // huber | cauchy | none
  double loss_scale = 1.0;
  Params values;  // the file's validated values, which objective_json records
};

Objective parse_objective_file(const std::string& file);
Objective parse_objective_text(const std::string& text, const std::string& origin);

struct Score {
  double objective = 0.0;  // lower is better; in [0,1] without collision, >= 2 with
  double score = 0.0;      // product: aggregated F in [0,1] (higher better); sum: aggregated weighted sum (lower better)
  bool collided = false;   // a safety rule was violated on some seed
  double severity = 0.0;   // mean over seeds of violation fraction + depth
  std::vector<double> per_seed;  // F_s (product) or S_s (sum)
};
Score score(const Objective& obj, const std::vector<MetricValues>& seeds);

// The least-squares view of one seed (Ceres): one residual per term and four safety residuals.
size_t residual_count(const Objective& obj);
std::vector<double> residuals(const Objective& obj, const MetricValues& m);

// The objective as recorded in tuning.json (a resume must match it): its file's values,
// defaults filled in, a term's good/bad or target/tolerance only for its sense (an
// Objective not read from a file records {}).
nlohmann::json objective_json(const Objective& obj);

}  // namespace gibbsflock::tuning
