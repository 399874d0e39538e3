// The paper's heuristic solution u_g (its eq. (18)) used
// directly as the control: the sum of every energy's negative-gradient and
// damping terms, saturated at u_max. A baseline without candidate inference.
#include <algorithm>
#include <stdexcept>

#include "gibbsflock/bind.hpp"
#include "gibbsflock/controller.hpp"
#include "gibbsflock/energy.hpp"
#include "gibbsflock/reference.hpp"

namespace gibbsflock {
namespace {

class ApfHeuristic final : public Controller {
 public:
  static const ParamBindings<ApfHeuristic>& bindings() {
    static const ParamBindings<ApfHeuristic> b{
        {ParamSpec::plugin_list("energies", "energy", "energy terms whose heuristic terms are summed into u_g")
             .make_required(),
         [](ApfHeuristic& c, const std::vector<PluginEntry>& entries, const BuildContext& ctx) {
           c.energies_ = create_energies(ctx, entries);
         }},
    };
    return b;
  }

  void configure(const Params& p, const BuildContext& ctx) override {
    bindings().apply(p, *this, ctx);
    if (energies_.empty()) p.fail("energies", "at least one enabled energy is needed");
  }

  Vec3 compute(const Observation& obs, ControlReport& report) override {
    report.candidates = 1;
    if (obs.clique.empty()) return Vec3::Zero();
    if (obs.reference == nullptr) throw std::logic_error("apf_heuristic: observation without a reference");
    const size_t n = obs.clique.size() - 1;
    // Sized once (with room for a typical clique), so steady-state steps do not allocate.
    if (neighbours_.capacity() < n) neighbours_.reserve(std::max<size_t>(n, 16));
    neighbours_.clear();
    for (size_t k = 1; k < obs.clique.size(); ++k) neighbours_.push_back(obs.clique[k].state);

    const HeuristicInput in{obs.clique[0], std::span<const RobotState>(neighbours_), obs.reference->sample(obs.t),
                            obs.limits};
    HeuristicSum sum;
    for (const auto& e : energies_) e->add_heuristic(in, sum);
    Vec3 u = sum.total;
    const double norm = u.norm();
    if (norm > obs.limits.u_max) u *= obs.limits.u_max / norm;  // scale, keep the direction
    return u;
  }

 private:
  std::vector<Owned<Energy>> energies_;
  std::vector<RobotState> neighbours_;
};

}  // namespace
}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::ApfHeuristic, "apf_heuristic",
                  "heuristic control u_g alone (sum of the energies' gradient terms), saturated at u_max")
