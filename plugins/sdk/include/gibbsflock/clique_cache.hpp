// The per-step store of clique work a predictive controller can share between
// the robots of a group (docs/performance.md, "Shared clique work").
//
// A member block is what a controller computes for one clique member: its
// heuristic input, candidate controls, predicted states and unary energies.
// It is keyed by (robot id, variant, ids of the neighbours it was computed
// from): within one exact-perception step (Observation::snapshot) those fix
// every input, so every clique holding the same key would compute the same
// numbers. A pair block is the pairwise energy matrix of two member blocks.
// Whoever claims a key first computes it and publishes it; the others wait for
// it (a claim never waits while holding an unfinished block, so there is no
// cycle) and reuse it.
//
// Identity with the unshared computation holds by construction: a controller
// on its own uses a private cache of the same class, empty for every call, so
// both paths run the same code on data at the same alignment (every array
// starts on a 64-byte boundary, because Eigen's vectorised kernels peel to
// alignment and would otherwise round the first entries differently).
//
// Storage is chunked: blocks and arrays keep their addresses for the whole
// step, and a new step reuses the memory of the last one, so steady steps do
// not allocate.
#pragma once
#include <Eigen/Core>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>
#include <span>
#include <vector>

#include "gibbsflock/types.hpp"

#define GIBBSFLOCK_SDK_LOCAL __attribute__((visibility("hidden")))

namespace gibbsflock {

struct GIBBSFLOCK_SDK_LOCAL MemberBlock {
  int32_t id = -1;
  int32_t variant = 0;
  Vec3 u_g = Vec3::Zero();
  Vec3 u_avoid = Vec3::Zero();
  int count = 0;
  double* u = nullptr;    // 3 x count, column-major
  double* p = nullptr;    // 3 x count
  double* v = nullptr;    // 3 x count
  double* phi = nullptr;  // count

  Eigen::Map<const Eigen::Matrix3Xd> controls() const { return {u, 3, count}; }
  Eigen::Map<const Eigen::Matrix3Xd> positions() const { return {p, 3, count}; }
  Eigen::Map<const Eigen::Matrix3Xd> velocities() const { return {v, 3, count}; }
  Eigen::Map<const Eigen::VectorXd> unary() const { return {phi, count}; }

 private:
  friend class CliqueCache;
  size_t key_offset = 0;  // neighbour ids in the cache's key pool
  int key_length = 0;
  int32_t slot = -1;      // its place in the cache's table
  std::atomic<int> state{0};  // 0 being computed, 1 ready, 2 failed
};

struct GIBBSFLOCK_SDK_LOCAL PairBlock {
  const MemberBlock* a = nullptr;
  const MemberBlock* b = nullptr;
  double* psi = nullptr;  // a->count x b->count, column-major

  Eigen::Map<Eigen::MatrixXd> matrix() { return {psi, a->count, b->count}; }
  Eigen::Map<const Eigen::MatrixXd> matrix() const { return {psi, a->count, b->count}; }

 private:
  friend class CliqueCache;
  int32_t slot = -1;  // its place in the cache's table
  std::atomic<int> state{0};
};

// Thrown by a claim whose block another robot's computation abandoned: the
// caller redoes its whole computation without sharing, which reproduces (and
// reports) the fault itself.
struct GIBBSFLOCK_SDK_LOCAL SharedWorkFailed {};

// A lock for critical sections of a few hundred instructions taken thousands
// of times per step by every worker: spinning is far cheaper than the
// futex sleep a contended std::mutex falls into (measured: N = 1000 on two
// threads, t_cal 59 ms with std::mutex against 47 ms unshared).
class GIBBSFLOCK_SDK_LOCAL SpinLock {
 public:
  void lock() {
    for (int spins = 0; flag_.exchange(true, std::memory_order_acquire); ++spins) {
      while (flag_.load(std::memory_order_relaxed)) {
        if (++spins > 64) std::this_thread::yield();
      }
    }
  }
  void unlock() { flag_.store(false, std::memory_order_release); }

 private:
  std::atomic<bool> flag_{false};
};

// Blocks that keep their address while more are added: chunks of 64. (Not
// std::deque: clang exports the instantiations of its free iterator operators
// over our types, and a plugin may export only its manifest.)
template <class T>
class GIBBSFLOCK_SDK_LOCAL StableBlocks {
 public:
  size_t size() const { return size_; }
  void emplace_back() {
    if (size_ == chunks_.size() * kChunk) chunks_.emplace_back(new T[kChunk]);
    ++size_;
  }
  T& operator[](size_t i) { return chunks_[i / kChunk][i % kChunk]; }
  const T& operator[](size_t i) const { return chunks_[i / kChunk][i % kChunk]; }

 private:
  static constexpr size_t kChunk = 64;
  std::vector<std::unique_ptr<T[]>> chunks_;
  size_t size_ = 0;
};

class GIBBSFLOCK_SDK_LOCAL CliqueCache {
 public:
  template <class Block>
  struct Claim {
    Block* block = nullptr;
    bool compute = false;  // the caller must fill the block, then publish() or abandon() it
    bool refused = false;  // a limited cache is full for this step: compute alone (block is null)
  };

  CliqueCache();
  ~CliqueCache();
  CliqueCache(const CliqueCache&) = delete;
  CliqueCache& operator=(const CliqueCache&) = delete;

  // Drops every block if `snapshot` differs from the current one. Every call
  // of one step passes the same snapshot; calls of two steps never overlap.
  // Returns the member block of the key, waiting if someone else computes it.
  // With compute = true the block has its key and nothing else.
  Claim<MemberBlock> claim_member(uint64_t snapshot, int32_t id, int32_t variant, std::span<const int32_t> neighbours);
  // Stores `count` candidates with their predicted states and unary energies
  // (the arrays are copied) and marks the block ready.
  void publish(MemberBlock& block, const Vec3& u_g, const Vec3& u_avoid, int count, const double* u, const double* p,
               const double* v, const double* phi);
  void abandon(MemberBlock& block);

  // The pair block of two published member blocks (a first). With compute =
  // true its matrix is allocated (a->count x b->count, uninitialised).
  Claim<PairBlock> claim_pair(uint64_t snapshot, const MemberBlock& a, const MemberBlock& b);
  void publish(PairBlock& block);
  void abandon(PairBlock& block);

  // Sizes the storage, before the steps begin, for steps of up to `members`
  // member blocks of up to `count` candidates each, `pairs` pair blocks of
  // up to `pair_entries` entries (default count x count) and `key_ids`
  // neighbour ids in all, so that such steps do not allocate. Only grows;
  // array memory beyond kLimitDoubles is left to grow when a step needs it.
  // Not to be called while a step runs.
  void reserve(size_t members, size_t pairs, size_t count, size_t key_ids, size_t pair_entries = SIZE_MAX);
  // The most array memory reserve() sets aside per cache, and what limit()
  // allows a shared cache: 2^24 doubles (128 MiB of address space; pages are
  // touched only as steps use them).
  static constexpr size_t kLimitDoubles = size_t{1} << 24;
  // Caps the arrays of one step at kLimitDoubles (for a group's shared cache:
  // a step of a large group could otherwise hold every block of every robot,
  // e.g. 1 GB for grf_uniform at N = 1000). A claim that would pass it is
  // refused (Claim::refused; not an exception, which would allocate), and so
  // is every later claim of that step, and shares() says no: the callers
  // compute alone. The next kProbeEvery - 1 steps then do not share.
  void limit() { limited_ = true; }

  // Whether the group shares work in this step. Sharing costs locking and
  // cache traffic between the workers, which pays only when blocks are
  // reused: in a lattice (every clique a cross whose arms do not see each
  // other) almost nothing repeats. So a step shares while the last sharing
  // step found at least kReuseToShare of its claims already there; after a
  // step below that, the next kProbeEvery - 1 steps compute alone and the one
  // after measures again. Counts and step numbers decide, not timing, so the
  // decision is the same for any thread count, unless a step reaches the
  // limit: which claims are then refused depends on timing, and so can the
  // reuse statistic and the decision. The controls are identical either way.
  bool shares(uint64_t snapshot);
  static constexpr double kReuseToShare = 0.1;
  static constexpr int kProbeEvery = 20;

  // Blocks made since the current snapshot began (for tests and statistics).
  int member_blocks() const;
  int pair_blocks() const;

  // Rounds a count of doubles up to whole 64-byte lines.
  static size_t padded(size_t doubles) { return (doubles + 7) & ~size_t{7}; }

 private:
  void begin(uint64_t snapshot);  // under the lock
  bool take(size_t doubles);      // under the lock: counts against the limit; false when full
  template <class Blocks>
  static bool live(const std::vector<int32_t>& slots, size_t s, size_t used, const Blocks& blocks);
  template <class Block, class Matches>
  static Block* probe(std::vector<int32_t>& slots, size_t used, StableBlocks<Block>& blocks, uint64_t hash,
                      size_t& slot, Matches matches);
  template <class Blocks, class HashOf>
  static void rehash(std::vector<int32_t>& slots, size_t used, Blocks& blocks, HashOf hash_of);
  size_t member_doubles(size_t count) const { return 3 * padded(3 * count) + padded(count); }
  double* allocate(size_t doubles);  // under the lock; 64-byte aligned, stable for the step
  void add_chunk(size_t doubles);
  template <class Block>
  Claim<Block> wait(Block* b);

  mutable SpinLock mutex_;
  uint64_t snapshot_ = 0;
  bool started_ = false;
  StableBlocks<MemberBlock> members_;
  StableBlocks<PairBlock> pairs_;
  size_t members_used_ = 0, pairs_used_ = 0;
  size_t claims_ = 0;     // claim_member + claim_pair calls since the snapshot began
  bool limited_ = false;  // limit() was called
  bool full_ = false;     // this step reached the limit
  size_t committed_ = 0;  // doubles this step's blocks take (a member being computed: at most)
  size_t max_count_ = 0;  // candidates per member block, for the limit (from reserve)
  bool active_ = true;    // this step shares (the first step does)
  int quiet_steps_ = 0;   // steps left to compute alone before the next measurement
  std::vector<int32_t> keys_;         // neighbour ids of every member block, side by side
  std::vector<int32_t> member_slots_;  // open addressing: index into members_ or -1
  std::vector<int32_t> pair_slots_;
  struct Chunk {
    std::unique_ptr<double[]> memory;
    double* base = nullptr;  // 64-byte aligned
    size_t size = 0;         // doubles usable from base
  };
  std::vector<Chunk> chunks_;
  size_t chunk_ = 0, cursor_ = 0;  // next free double: chunks_[chunk_].base + cursor_
};

}  // namespace gibbsflock
