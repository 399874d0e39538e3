// The clique model a predictive controller builds for robot i (Algorithm 1,
// steps 1-2): who perceives whom, one member block per clique member and one
// pair matrix per coupled pair of members (those within r_s of each other, or
// with whole-clique coupling every pair of the clique), each claimed from
// a CliqueCache (the group's, shared, or a private one) and computed only by
// the call that claims it first. What a block holds is the controller's: the
// model asks it to fill the blocks this call must compute.
//
// Members are visited in ascending robot id (clique index on ties) wherever
// an order matters, so that sums over neighbours do not depend on whose
// clique they are computed in; the same order orients each pair matrix.
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "gibbsflock/clique_cache.hpp"
#include "gibbsflock/mean_field.hpp"

namespace gibbsflock {

class GIBBSFLOCK_SDK_LOCAL CliqueModel {
 public:
  // Whether the clique's robot ids can key the group's shared cache: all set and distinct.
  static bool distinct_ids(const Observation& obs);

  // Buffers for cliques of up to `members` members; only ever grows.
  void reserve(size_t members);

  // Starts robot i's model: which members are within r_s of each other at t,
  // and their visiting order. Cache keys are robot ids when `shared`, clique
  // indices otherwise (a hand-made clique may leave ids unset). With
  // `whole_clique` every pair of members is coupled (Algorithm 1's psi_two
  // sums over the whole clique), not only those within r_s of each other; the
  // neighbours of a member (its heuristic) stay those within r_s.
  void begin(const Observation& obs, CliqueCache& cache, uint64_t snapshot, bool shared, bool whole_clique);
  int size() const { return c_; }

  // Member h's neighbours (the other members within r_s of it) in visiting
  // order: their states (neighbour_states()) and cache keys; returns how many.
  int neighbours(int h) {
    int nn = 0;
    for (int k = 0; k < c_; ++k) {
      const int j = order_[static_cast<size_t>(k)];
      if (!near(h, j)) continue;
      keys_[static_cast<size_t>(nn)] = key(j);
      states_[static_cast<size_t>(nn++)] = obs_->clique[static_cast<size_t>(j)].state;
    }
    return nn;
  }
  // The same keys without the states.
  int neighbour_keys(int h) {
    int nn = 0;
    for (int k = 0; k < c_; ++k) {
      const int j = order_[static_cast<size_t>(k)];
      if (near(h, j)) keys_[static_cast<size_t>(nn++)] = key(j);
    }
    return nn;
  }
  std::span<const RobotState> neighbour_states(int nn) const { return {states_.data(), static_cast<size_t>(nn)}; }

  // Claims member h's block of `variant`, keyed by the first `nn` neighbour
  // keys listed last; `fill(block)` computes and publishes it when this call
  // must. Returns false if the cache refused the claim.
  template <class Fill>
  bool member(int h, int32_t variant, int nn, Fill&& fill) {
    const std::span<const int32_t> keys(keys_.data(), static_cast<size_t>(nn));
    auto claim = cache_->claim_member(snapshot_, key(h), variant, keys);
    if (claim.refused) return false;
    if (claim.compute)
      fill_or_abandon(*claim.block, fill);
    else
      reused_ += claim.block->count;
    blocks_[static_cast<size_t>(h)] = claim.block;
    return true;
  }
  const MemberBlock& block(int h) const { return *blocks_[static_cast<size_t>(h)]; }

  // Once every member has its final block: the candidates of all members
  // (also counted as energy evaluations) and each member's count.
  int64_t count_candidates();
  std::span<const int> counts() const { return {count_.data(), static_cast<size_t>(c_)}; }
  // Doubles of the pair matrices of every coupled pair, and how many pairs.
  int64_t pair_doubles(int64_t& pairs) const;

  // Claims the pair matrix of every coupled pair of members (oriented in
  // visiting order); `fill(block)` computes one this call must (the model
  // publishes it). Couples each into `mf`. Returns false if the cache refused
  // a claim.
  template <class Fill>
  bool pairs(MeanField& mf, Fill&& fill) {
    for (int a = 0; a < c_; ++a)
      for (int b = a + 1; b < c_; ++b) {
        if (!coupled(a, b)) continue;
        const int lo = before(a, b) ? a : b, hi = lo == a ? b : a;
        const MemberBlock& blo = block(lo);
        const MemberBlock& bhi = block(hi);
        auto claim = cache_->claim_pair(snapshot_, blo, bhi);
        if (claim.refused) return false;
        const int64_t entries = static_cast<int64_t>(blo.count) * bhi.count;
        if (claim.compute) {
          fill_or_abandon(*claim.block, fill);
          cache_->publish(*claim.block);
        } else {
          reused_ += entries;
        }
        mf.couple_external(lo, hi, claim.block->psi);
        evaluations_ += entries;
      }
    return true;
  }

  // Unary and pairwise entries of the model, and of those how many another call computed.
  int64_t evaluations() const { return evaluations_; }
  int64_t reused() const { return reused_; }

 private:
  bool near(int a, int b) const { return near_[static_cast<size_t>(a * c_ + b)] != 0; }
  bool coupled(int a, int b) const { return whole_clique_ || near(a, b); }
  int32_t key(int h) const { return shared_ ? obs_->clique[static_cast<size_t>(h)].id : static_cast<int32_t>(h); }
  // Visiting order: ascending id, clique index on ties.
  bool before(int a, int b) const {
    const int32_t ia = obs_->clique[static_cast<size_t>(a)].id, ib = obs_->clique[static_cast<size_t>(b)].id;
    return ia != ib ? ia < ib : a < b;
  }
  template <class Block, class Fill>
  void fill_or_abandon(Block& b, Fill& fill) {
    try {
      fill(b);
    } catch (...) {
      cache_->abandon(b);
      throw;
    }
  }

  const Observation* obs_ = nullptr;
  CliqueCache* cache_ = nullptr;
  uint64_t snapshot_ = 0;
  bool shared_ = false;
  bool whole_clique_ = false;
  int c_ = 0;
  int64_t evaluations_ = 0, reused_ = 0;
  std::vector<char> near_;  // c x c
  std::vector<int> order_, count_;
  std::vector<int32_t> keys_;
  std::vector<RobotState> states_;
  std::vector<const MemberBlock*> blocks_;
};

}  // namespace gibbsflock
