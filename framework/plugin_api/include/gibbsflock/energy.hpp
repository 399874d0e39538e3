// A potential-energy term of the Gibbs random field (one plugin per term).
//
// Batched like Nav2 MPPI's critics: one virtual call scores every candidate of
// a clique member, and adds into a caller-owned buffer.
#pragma once
#include <Eigen/Core>
#include <span>
#include <vector>

#include "gibbsflock/plugin.hpp"

namespace gibbsflock {

// What a term needs for its share of the heuristic control u_g of one robot
// at the current time t (the paper's eq. (18)).
struct HeuristicInput {
  const Agent& self;                       // state at t, obstacles perceived at t
  std::span<const RobotState> neighbours;  // same-group neighbours of this robot
  ReferenceSample reference;               // x_r(t)
  Limits limits;
};

// u_g is summed over all terms. `avoidance` collects the obstacle-avoidance
// part (u_gor + u_gob), whose direction is u_go of the paper's eq. (5).
struct HeuristicSum {
  Vec3 total = Vec3::Zero();
  Vec3 avoidance = Vec3::Zero();
};

// What a unary term sees for one clique member, evaluated at t + H.
struct UnaryInput {
  const Agent& member;                     // state at t (and obstacles at t)
  std::span<const BetaPoint> obstacles;    // perceived at t; dynamic ones moved to t + H
  ReferenceSample reference;               // x_r(t + H)
  double horizon = 0.15;                   // H [s]
  Vec3 u_g = Vec3::Zero();                 // heuristic control of this member at t
  Vec3 u_avoid = Vec3::Zero();             // its avoidance part (direction u_go)
  Limits limits;
};

class Energy : public Plugin {
 public:
  static constexpr const char* kKind = "energy";
  // The switch the host declares for every energy entry (bool, default true,
  // not tunable): a term switched off is left out by whoever builds it.
  static constexpr const char* kEnabled = "enabled";

  // Adds this term's negative-gradient (plus damping) contribution to u_g.
  virtual void add_heuristic(const HeuristicInput& in, HeuristicSum& sum) const = 0;

  // Adds psi(x_m) for every predicted candidate state m (columns of p and v).
  virtual void add_unary(const UnaryInput& in, const Eigen::Ref<const Eigen::Matrix3Xd>& p,
                         const Eigen::Ref<const Eigen::Matrix3Xd>& v,
                         Eigen::Ref<Eigen::VectorXd> out) const {
    (void)in, (void)p, (void)v, (void)out;
  }

  // A declaration the contract kit checks (docs/plugins.md): add_heuristic's
  // total is minus the gradient, in the member's position, of this term's
  // potential (add_unary at the member's own state plus add_pairwise against
  // each neighbour), up to damping terms that vanish when every velocity
  // (robot, reference, neighbours, obstacles) is the same. False, the default,
  // claims nothing (e.g. a bypass term that is no gradient).
  virtual bool heuristic_is_gradient() const { return false; }

  // Pairwise terms couple two clique members: out(m, n) += psi(a_m, b_n).
  virtual bool is_pairwise() const { return false; }
  virtual void add_pairwise(const Eigen::Ref<const Eigen::Matrix3Xd>& pa,
                            const Eigen::Ref<const Eigen::Matrix3Xd>& va,
                            const Eigen::Ref<const Eigen::Matrix3Xd>& pb,
                            const Eigen::Ref<const Eigen::Matrix3Xd>& vb,
                            Eigen::Ref<Eigen::MatrixXd> out) const {
    (void)pa, (void)va, (void)pb, (void)vb, (void)out;
  }
};

// Whether an energy entry is switched on (an entry validated without the
// host's declaration has no switch and is on).
inline bool energy_enabled(const PluginEntry& entry) {
  const Value* v = entry.params.find(Energy::kEnabled);
  return v == nullptr || v->b;
}

// The switched-on entries of an `energies:` list built, in order: an energy
// user gets the same terms as if the disabled ones were not written.
inline std::vector<Owned<Energy>> create_energies(const BuildContext& ctx, const std::vector<PluginEntry>& entries) {
  std::vector<Owned<Energy>> out;
  for (const PluginEntry& e : entries)
    if (energy_enabled(e)) out.push_back(ctx.create<Energy>(e));
  return out;
}

}  // namespace gibbsflock
