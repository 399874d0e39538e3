// The memory one call of a predictive controller may take for its clique model
// (inference.memory_mib): a pair matrix of candidates x candidates doubles per
// pair of clique members within r_s, and the candidate buffers. Checked at
// configure time for the largest pair that can occur, and in every call as the
// clique's blocks come, on the shared and private paths alike (so the outcome
// does not depend on sharing or threads).
#pragma once
#include <cstdint>
#include <string>

#include "gibbsflock/clique_cache.hpp"  // GIBBSFLOCK_SDK_LOCAL

namespace gibbsflock {

class GIBBSFLOCK_SDK_LOCAL MemoryBudget {
 public:
  MemoryBudget() = default;
  // `capacity`: the most candidates of one member block.
  MemoryBudget(double limit_mib, int capacity) : limit_mib_(limit_mib), capacity_(capacity) {}

  static double mib(int64_t doubles) { return static_cast<double>(doubles) * sizeof(double) / (1024.0 * 1024.0); }
  // Doubles per candidate in the buffers of a clique of c member blocks.
  static int64_t candidate_doubles(int64_t c) { return kMemberDoubles * c + kCallDoubles; }

  // At configure time: what is wrong when one pair matrix of `pair_entries`
  // doubles (0: no pair can occur) and the candidate buffers for cliques of up
  // to `members` members exceed the budget, or "" when they fit. The wording
  // names the sampler's candidates, the safety filter's extra one and the
  // held-input neighbour model.
  std::string configure_error(int members, int64_t pair_entries, bool filter, bool current_input) const;

  // In a call, after each member block: `candidates` of the blocks so far.
  void check_members(int c, int64_t candidates) const {
    const double need = mib(kMemberDoubles * candidates + kCallDoubles * int64_t{capacity_});
    if (need > limit_mib_) over(c, -2, need);
  }
  // In a call, before the pair matrices are claimed: every member's
  // candidates and `pair_doubles` in `pairs` pair matrices (-1: no pairwise
  // energies).
  void check_call(int c, int64_t candidates, int64_t pair_doubles, int64_t pairs) const {
    const int64_t doubles = kMemberDoubles * candidates + kCallDoubles * int64_t{capacity_} + pair_doubles;
    if (mib(doubles) > limit_mib_) over(c, pairs, mib(doubles));
  }

 private:
  // Per candidate (padding aside): per block, its controls, positions,
  // velocities (9) and unary energies (1), and the mean field's unary and
  // belief (2); once, the workspace's candidate matrices (su, sp, sv, fu: 12),
  // unary and clearance (2), and the mean field's field, product and update (3).
  static constexpr int64_t kMemberDoubles = 12, kCallDoubles = 17;
  // pairs: within r_s, or -1 without pairwise energies, -2 while the member
  // blocks are still being made.
  [[noreturn]] void over(int c, int64_t pairs, double need) const;

  double limit_mib_ = 1024.0;
  int capacity_ = 1;
};

}  // namespace gibbsflock
