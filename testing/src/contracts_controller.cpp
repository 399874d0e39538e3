// The controllers' contracts (contracts.hpp): finite, deterministic, and no
// allocation after a warm-up.
#include <algorithm>
#include <memory>

#include "contract_support.hpp"
#include "gibbsflock/testing/alloc_counter.hpp"

namespace gibbsflock::testing {

using namespace internal;

namespace {

// Cliques of every size 1..max_clique in turn, drawn up front (so that drawing
// allocates before any allocation is counted). Held by pointer: observations
// point into them.
std::vector<std::unique_ptr<Clique>> draw_cliques(uint64_t seed, int count, const ContractOptions& o) {
  RandomInputs rnd(seed);
  std::vector<std::unique_ptr<Clique>> out;
  for (int k = 0; k < count; ++k) {
    auto c = std::make_unique<Clique>();
    rnd.clique(*c, 1 + k % std::max(1, o.max_clique), o.max_obstacles, o.limits);
    c->step = k;
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace

Findings controller_finite(Controller& c, const ContractOptions& o) {
  Findings f("controller.finite");
  auto cliques = draw_cliques(o.seed + 8, o.trials, o);
  for (auto& cl : cliques) {
    const Observation obs = cl->observation();
    const std::string at = "a clique of " + std::to_string(obs.clique.size()) + " at t = " + num(obs.t) + ", step " +
                           std::to_string(obs.step) + ", robot at " + vec(obs.clique[0].state.p);
    guarded(f, "compute(" + at + ")", [&] {
      ControlReport report;
      const Vec3 u = c.compute(obs, report);
      f.expect(u.allFinite(), [&] { return "compute(" + at + ") returned " + vec(u); });
    });
  }
  return f;
}

Findings controller_deterministic(Controller& a, Controller& b, const ContractOptions& o) {
  Findings f("controller.deterministic");
  auto cliques = draw_cliques(o.seed + 9, o.trials, o);
  for (auto& cl : cliques) {
    const Observation obs = cl->observation();
    const std::string at = "a clique of " + std::to_string(obs.clique.size()) + " at step " + std::to_string(obs.step);
    guarded(f, "compute(" + at + ")", [&] {
      ControlReport ra, rb;
      const Vec3 ua = a.compute(obs, ra);
      const Vec3 ub = b.compute(obs, rb);
      f.expect(same_bits(ua, ub), [&] {
        return "compute(" + at + ") gave " + vec(ua) + " and " + vec(ub) +
               " on two objects built from the same entry, after the same observations";
      });
      f.expect(ra.candidates == rb.candidates && ra.iterations == rb.iterations &&
                   ra.energy_evaluations == rb.energy_evaluations && ra.reused_evaluations == rb.reused_evaluations,
               [&] { return "compute(" + at + ") filled different reports on two objects built from the same entry"; });
    });
  }
  return f;
}

Findings controller_no_allocation(Controller& c, const ContractOptions& o) {
  Findings f("controller.no_allocation");
  if (!allocation_counting()) {
    f.skipped = "allocations are not counted in this build (sanitizers)";
    return f;
  }
  auto warm = draw_cliques(o.seed + 10, o.trials, o);
  auto measured = draw_cliques(o.seed + 11, o.trials, o);
  std::vector<Observation> obs_warm, obs_measured;
  for (auto& cl : warm) obs_warm.push_back(cl->observation());
  for (auto& cl : measured) obs_measured.push_back(cl->observation());
  guarded(f, "the warm-up pass", [&] {
    for (const Observation& obs : obs_warm) {
      ControlReport r;
      c.compute(obs, r);
    }
  });
  if (!f.ok()) return f;
  std::vector<long> counts(obs_measured.size(), 0);
  guarded(f, "the measured pass", [&] {
    for (size_t k = 0; k < obs_measured.size(); ++k) {
      ControlReport r;
      const AllocationScope scope;
      c.compute(obs_measured[k], r);
      counts[k] = scope.count();
    }
  });
  for (size_t k = 0; k < counts.size(); ++k)
    f.expect(counts[k] == 0, [&] {
      return "compute() allocated " + std::to_string(counts[k]) + " time(s) for a clique of " +
             std::to_string(obs_measured[k].clique.size()) + " (step " + std::to_string(obs_measured[k].step) +
             ") after a warm-up over " + std::to_string(obs_warm.size()) + " cliques of up to " +
             std::to_string(o.max_clique) + " members";
    });
  return f;
}

}  // namespace gibbsflock::testing
