// A sensing model that breaks the contract kit's sensing contracts on purpose (tests/contract/).
//   fault: hears_strangers - also reports a robot out of reach as a neighbour (sensing.within_truth)
//          order_dependent - noise from a counter of view() calls: the views depend on the
//                            order the observers are asked in (sensing.order_independent)
//          allocates       - a heap buffer in every view() (sensing.no_allocation)
// Otherwise it passes the truth through, one step late, with exact() false.
#include <memory>
#include <vector>

#include "gibbsflock/sensing_model.hpp"

namespace {
using namespace gibbsflock;
struct BrokenSensing : SensingModel {
  enum class Fault { kHearsStrangers, kOrderDependent, kAllocates };
  static std::vector<ParamSpec> parameters() {
    return {ParamSpec::choice("fault", "hears_strangers", {"hears_strangers", "order_dependent", "allocates"},
                              "which contract to break")};
  }
  void configure(const Params& p, const BuildContext&) override {
    const std::string f = p.get_string("fault");
    fault = f == "hears_strangers" ? Fault::kHearsStrangers : f == "order_dependent" ? Fault::kOrderDependent : Fault::kAllocates;
  }
  bool exact() const override { return false; }
  void start(const SensingStart&) override {}
  void record(const SensingInput&) override {}
  void view(const SensingInput& in, const SensingTruth& truth, std::vector<Agent>& neighbours,
            std::vector<BetaPoint>& obstacles, SensingStats& stats) override {
    for (int j : truth.neighbours) {
      Agent a;
      a.id = j;
      a.state = in.states[static_cast<size_t>(j)];
      if (fault == Fault::kOrderDependent) a.state.p.x() += 1e-3 * static_cast<double>(calls++ % 7);
      neighbours.push_back(a);
      ++stats.heard;
    }
    if (fault == Fault::kHearsStrangers && !in.states.empty()) {
      Agent a;
      a.id = static_cast<int>(in.states.size()) + 5;  // no such robot in reach
      neighbours.push_back(a);
      ++stats.heard;
    }
    if (fault == Fault::kAllocates) scratch = std::make_unique<std::vector<double>>(16, 0.0);
    for (const BetaPoint& b : truth.obstacles) obstacles.push_back(b);
    stats.heard += static_cast<int64_t>(truth.others.size());
  }
  Fault fault = Fault::kHearsStrangers;
  long calls = 0;  // the order_dependent bug: state shared by all observers
  std::unique_ptr<std::vector<double>> scratch;
};
}  // namespace

GIBBSFLOCK_PLUGIN(BrokenSensing, "broken_sensing", "test sensing model that breaks the sensing contracts on purpose")
