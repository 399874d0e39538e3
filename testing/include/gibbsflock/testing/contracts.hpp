// The plugin contracts: what every plugin of a kind must do, checked on random
// inputs. Each check returns Findings (empty when the plugin keeps the
// contract) and never aborts, so a test can run it on a plugin that is broken
// on purpose and assert that it is reported (tests/contract/). The contract
// executable (gibbsflock_contract_tests) runs them as GoogleTest
// value-parameterised suites over every plugin it finds; docs/plugins.md,
// "The contract kit".
#pragma once
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "gibbsflock/controller.hpp"
#include "gibbsflock/energy.hpp"
#include "gibbsflock/obstacle.hpp"
#include "gibbsflock/params.hpp"
#include "gibbsflock/sampler.hpp"
#include "gibbsflock/sensing_model.hpp"
#include "gibbsflock/testing/builders.hpp"

namespace gibbsflock {
class Registry;
}

namespace gibbsflock::testing {

// What one contract check found.
struct Findings {
  explicit Findings(std::string name = {}) : contract(std::move(name)) {}
  std::string contract;               // e.g. "energy.gradient"
  int64_t checked = 0;                // individual checks run
  int64_t failed = 0;                 // of those, failed
  std::vector<std::string> messages;  // the first few failures, one line each
  std::string skipped;                // non-empty: the contract does not apply (why)

  bool ok() const { return failed == 0; }
  // Records one check; `what` is called only when it failed.
  void expect(bool ok, const std::function<std::string()>& what);
  // "energy.gradient: 3 of 120 checks failed:\n  ..." (or "... passed").
  std::string report() const;
};

// How hard to look: trials per contract, the random seed, the limits of the
// robots (the paper's by default), and the sizes controllers are configured for.
struct ContractOptions {
  uint64_t seed = 1;
  int trials = 100;
  Limits limits = paper_limits();
  int max_clique = 5;     // members of a random clique (SceneInfo::group_count)
  int max_obstacles = 4;  // beta-points per member (SceneInfo::max_obstacle_points)
};

// The scene context the kit configures plugins with: default_scene() plus a
// group of options.max_clique robots perceiving at most options.max_obstacles
// beta-points each, one thread.
SceneInfo contract_scene(const ContractOptions& options = {});

// Random inputs, reproducible from a seed (std::mt19937_64).
class RandomInputs {
 public:
  explicit RandomInputs(uint64_t seed) : rng_(seed) {}
  double uniform(double lo, double hi);
  int integer(int lo, int hi);  // inclusive
  bool chance(double p);
  Vec3 in_ball(double radius);                // uniform in the ball
  Vec3 at_distance(double lo, double hi);     // uniform direction, |x| uniform in [lo, hi]
  Vec3 unit();
  // A random clique around a random point of the arena: `members` robots within
  // r_s of the first, each perceiving up to `max_obstacles` beta-points (static
  // points and moving spheres within r_s), and a straight-line reference near it.
  void clique(Clique& out, int members, int max_obstacles, const Limits& limits);
  std::mt19937_64& engine() { return rng_; }

 private:
  std::mt19937_64 rng_;
};

// ---- energies ----------------------------------------------------------------
// add_heuristic, add_unary and add_pairwise give finite values on random
// members, obstacles, references and candidate blocks (1 to 130 candidates).
Findings energy_finite(const Energy& e, const ContractOptions& o = {});
// They add into the caller's buffers: a non-zero HeuristicSum, a block of a
// larger unary vector, a block of a larger pairwise matrix end up as the
// buffer plus what a zero buffer gets, and nothing outside the block changes.
Findings energy_additive(const Energy& e, const ContractOptions& o = {});
// A pure function of its inputs and configuration: add_heuristic, add_unary and add_pairwise
// give the same values, bit for bit, called twice on `a` and on `b`, a second object built from
// the same entry (what `run --check-plugins` checks in a run, call by call).
Findings energy_deterministic(const Energy& a, const Energy& b, const ContractOptions& o = {});
// Where e.heuristic_is_gradient(): with every velocity equal (robot, reference,
// neighbours, obstacles, so that damping terms vanish), add_heuristic's total
// is minus the central finite-difference gradient, in the member's position, of
// add_unary at the member's state plus add_pairwise against each neighbour.
// Skipped for energies that do not declare it.
Findings energy_gradient(const Energy& e, const ContractOptions& o = {});

// ---- samplers ----------------------------------------------------------------
// 1 <= n <= capacity(), and no column past capacity() is written (guard columns).
Findings sampler_capacity(const Sampler& s, const ContractOptions& o = {});
// The same inputs give the same candidates, bit for bit: called twice on `a`,
// and on `b`, a second object built from the same entry.
Findings sampler_deterministic(const Sampler& a, const Sampler& b, const ContractOptions& o = {});
// Every candidate is finite and |u| <= u_max (1 + 1e-12), for several u_max.
Findings sampler_within_u_max(const Sampler& s, const ContractOptions& o = {});

// ---- obstacle sources --------------------------------------------------------
// For every static shape and random points in and around it: closest_point is
// on the surface (just inside along the normal, just outside beyond it) and
// signed_distance agrees, within the grid's resolution, with a brute-force
// distance to the inside / outside points of a grid classified by contains().
// Skipped when the source has no static shapes.
Findings obstacle_closest_points(const ObstacleSource& src, const ContractOptions& o = {});
// The host's StaticWorld built from the source's shapes agrees with brute force
// over the shapes: static_points(p, range) finds exactly the shapes within
// range (so collision_shape() encloses each shape: the broadphase culls by it),
// and clearance(p) is the least signed distance.
Findings obstacle_world(const ObstacleSource& src, const SceneInfo& scene, const ContractOptions& o = {});
// Dynamic obstacles: finite positions and velocities, radius > 0, marked dynamic,
// and the same states when asked twice for the same time.
Findings obstacle_dynamic(const ObstacleSource& src, const ContractOptions& o = {});

// ---- controllers ---------------------------------------------------------------
// compute() returns a finite control on random cliques (sizes up to max_clique).
Findings controller_finite(Controller& c, const ContractOptions& o = {});
// Two objects built from the same entry, given the same observations in the
// same order, return the same controls and reports, bit for bit.
Findings controller_deterministic(Controller& a, Controller& b, const ContractOptions& o = {});
// After a warm-up pass over random cliques, a pass over other random cliques of
// the sizes the scene declared allocates nothing. Skipped when allocations are
// not counted (sanitizers).
Findings controller_no_allocation(Controller& c, const ContractOptions& o = {});

// ---- sensing models ------------------------------------------------------------
// Over a small world of two groups crossing (one static point per robot, one
// moving obstacle), stepped with record() then view() for every observer: a
// view hears only robots in reach (neighbours among the true neighbours, at
// most as many robots as in reach), with finite states and ages >= 0, and its
// counters hold lost = held + dropped and heard + held >= robots used. Skipped
// for a model whose exact() is true (the host never asks it for a view).
Findings sensing_within_truth(SensingModel& m, const ContractOptions& o = {});
// Two objects built from the same entry, one asked for the observers in robot
// order and one in reverse order, give the same views bit for bit (obstacles
// compared in a canonical order): a view depends only on its inputs and the seed.
Findings sensing_order_independent(SensingModel& a, SensingModel& b, const ContractOptions& o = {});
// After a warm-up, view() allocates nothing when the output buffers have room
// for every robot. Skipped when allocations are not counted (sanitizers).
Findings sensing_no_allocation(SensingModel& m, const ContractOptions& o = {});

// ---- every plugin ------------------------------------------------------------
// The entry's declared parameters survive the effective configuration:
// validate -> config.yaml (emit_params_yaml) -> validate gives the same Params
// (and the same YAML again), with the entry as written and with every number
// moved to its next representable value within bounds.
Findings params_round_trip(const Registry& registry, const PluginEntry& entry);
// Params equal in every declared value (types, numbers bit for bit, strings,
// lists, sections, nested plugin entries); source locations are not compared.
bool same_params(const Params& a, const Params& b, std::string* why = nullptr);

}  // namespace gibbsflock::testing
