// exact: every robot perceives the others as they are (the paper's setting).
//
// exact() is true, so the host never asks for a view: controllers get the
// simulator's perception directly, with no copy, and Observation::snapshot
// stays non-zero so that the robots of a group may share work. view() is the
// truth all the same (what a host that asked would get), the smallest example
// of the interface (docs/plugins.md, "sensing").
#include <vector>

#include "gibbsflock/sensing_model.hpp"

namespace gibbsflock {

class ExactSensing final : public SensingModel {
 public:
  // No parameters: without parameters() or bindings() the manifest declares none.
  void configure(const Params&, const BuildContext&) override {}
  bool exact() const override { return true; }
  void start(const SensingStart&) override {}
  void record(const SensingInput&) override {}
  void view(const SensingInput& in, const SensingTruth& truth, std::vector<Agent>& neighbours,
            std::vector<BetaPoint>& obstacles, SensingStats& stats) override {
    for (int j : truth.neighbours) {
      Agent a;
      a.id = j;
      a.state = in.states[static_cast<size_t>(j)];
      a.u_prev = in.u_prev[static_cast<size_t>(j)];
      neighbours.push_back(a);
    }
    obstacles.insert(obstacles.end(), truth.obstacles.begin(), truth.obstacles.end());
    stats.heard += static_cast<int64_t>(truth.neighbours.size() + truth.others.size());
  }
};

}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::ExactSensing, "exact", "every robot perceives the others exactly (the paper's setting)")
