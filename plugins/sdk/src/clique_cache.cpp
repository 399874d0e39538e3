// The per-step store of shared clique work (see clique_cache.hpp).
#include "gibbsflock/clique_cache.hpp"

#include <algorithm>
#include <cstring>
#include <thread>

namespace gibbsflock {
namespace {

uint64_t mix(uint64_t h, uint64_t x) {
  h ^= x + 0x9E3779B97F4A7C15ULL + (h << 6) + (h >> 2);
  h ^= h >> 31;
  h *= 0xBF58476D1CE4E5B9ULL;
  return h ^ (h >> 29);
}

uint64_t member_hash(int32_t id, int32_t variant, std::span<const int32_t> neighbours) {
  uint64_t h = mix(mix(0x51ED27, static_cast<uint32_t>(id)), static_cast<uint32_t>(variant));
  for (int32_t j : neighbours) h = mix(h, static_cast<uint32_t>(j));
  return mix(h, neighbours.size());
}

uint64_t pair_hash(const MemberBlock* a, const MemberBlock* b) {
  return mix(mix(0xC0FFEE, reinterpret_cast<uintptr_t>(a)), reinterpret_cast<uintptr_t>(b));
}

// Slots hold block indices; the table is kept at most half full.
void grow_table(std::vector<int32_t>& slots, size_t used) {
  size_t want = 64;
  while (want < 2 * (used + 1)) want *= 2;
  if (slots.size() < want) slots.assign(want, -1);
}

}  // namespace

// Whether slot s holds a block of this step. Slots are not cleared between
// steps (that was a memset of the whole table per call): a slot is live if its
// index is one of this step's blocks and that block sits in this slot. A
// lookup cannot miss a block behind a stale slot: a block of this step went
// to the first free-or-stale slot of its probe sequence, and live slots stay
// live for the whole step.
template <class Blocks>
bool CliqueCache::live(const std::vector<int32_t>& slots, size_t s, size_t used, const Blocks& blocks) {
  const int32_t k = slots[s];
  return k >= 0 && static_cast<size_t>(k) < used && blocks[static_cast<size_t>(k)].slot == static_cast<int32_t>(s);
}

// Probes `slots` (grown first if needed) from `hash` to the live block that
// `matches` accepts, returned, or to the free slot its key would take
// (nullptr returned); `slot` is where it stopped.
template <class Block, class Matches>
Block* CliqueCache::probe(std::vector<int32_t>& slots, size_t used, StableBlocks<Block>& blocks, uint64_t hash,
                          size_t& slot, Matches matches) {
  grow_table(slots, used);
  const size_t mask = slots.size() - 1;
  for (slot = hash & mask;; slot = (slot + 1) & mask) {
    if (!live(slots, slot, used, blocks)) return nullptr;
    Block& b = blocks[static_cast<size_t>(slots[slot])];
    if (matches(b)) return &b;
  }
}

// Doubles the table and re-inserts blocks 0..used-1 by their hash.
template <class Blocks, class HashOf>
void CliqueCache::rehash(std::vector<int32_t>& slots, size_t used, Blocks& blocks, HashOf hash_of) {
  slots.assign(slots.size() * 2, -1);
  const size_t mask = slots.size() - 1;
  for (size_t k = 0; k < used; ++k) {
    size_t s = hash_of(k) & mask;
    while (slots[s] >= 0) s = (s + 1) & mask;
    slots[s] = static_cast<int32_t>(k);
    blocks[k].slot = static_cast<int32_t>(s);
  }
}

CliqueCache::CliqueCache() = default;
CliqueCache::~CliqueCache() = default;

void CliqueCache::begin(uint64_t snapshot) {
  if (started_ && snapshot == snapshot_) return;
  started_ = true;
  snapshot_ = snapshot;
  if (active_ && claims_ > 0) {
    const size_t reused = claims_ - members_used_ - pairs_used_;
    if (full_ || static_cast<double>(reused) < kReuseToShare * static_cast<double>(claims_))
      quiet_steps_ = kProbeEvery - 1;
  } else if (!active_) {
    --quiet_steps_;
  }
  active_ = quiet_steps_ <= 0;
  claims_ = 0;
  full_ = false;
  committed_ = 0;
  members_used_ = pairs_used_ = 0;
  keys_.clear();
  chunk_ = cursor_ = 0;
}

void CliqueCache::add_chunk(size_t doubles) {
  Chunk c;
  c.size = std::max<size_t>(padded(doubles), 1 << 14);
  c.memory.reset(new double[c.size + 8]);
  const uintptr_t raw = reinterpret_cast<uintptr_t>(c.memory.get());
  c.base = reinterpret_cast<double*>((raw + 63) & ~uintptr_t{63});
  chunks_.push_back(std::move(c));
}

double* CliqueCache::allocate(size_t doubles) {
  doubles = padded(doubles);
  while (chunk_ < chunks_.size() && cursor_ + doubles > chunks_[chunk_].size) {
    ++chunk_;
    cursor_ = 0;
  }
  if (chunk_ == chunks_.size()) {
    // Geometric growth: a step needing more than any step before allocates
    // once, not once per block.
    size_t total = 0;
    for (const Chunk& c : chunks_) total += c.size;
    add_chunk(std::max(doubles, total));
    cursor_ = 0;
  }
  double* out = chunks_[chunk_].base + cursor_;
  cursor_ += doubles;
  return out;
}

template <class Block>
CliqueCache::Claim<Block> CliqueCache::wait(Block* b) {
  // Someone else is computing it: that is a few microseconds of work, and the
  // computing thread never waits on us.
  int s;
  while ((s = b->state.load(std::memory_order_acquire)) == 0) std::this_thread::yield();
  if (s == 2) throw SharedWorkFailed{};
  return {b, false};
}

CliqueCache::Claim<MemberBlock> CliqueCache::claim_member(uint64_t snapshot, int32_t id, int32_t variant,
                                                          std::span<const int32_t> neighbours) {
  MemberBlock* found = nullptr;
  {
    std::lock_guard<SpinLock> lock(mutex_);
    begin(snapshot);
    ++claims_;
    size_t slot = 0;
    found = probe(member_slots_, members_used_, members_, member_hash(id, variant, neighbours), slot,
                  [&](const MemberBlock& b) {
                    return b.id == id && b.variant == variant && b.key_length == static_cast<int>(neighbours.size()) &&
                           std::equal(neighbours.begin(), neighbours.end(),
                                      keys_.begin() + static_cast<std::ptrdiff_t>(b.key_offset));
                  });
    if (found == nullptr) {
      // A member block of at most max_count_ candidates (publish() settles it).
      if (!take(member_doubles(max_count_))) return {nullptr, false, true};
      // Storage at least doubles when it must grow, so allocations become rare
      // as a run goes on (a step allocates only when it needs more than the
      // cache holds, which is 1-2x the busiest step before it).
      if (members_used_ == members_.size())
        for (size_t k = std::max<size_t>(16, members_.size()); k > 0; --k) members_.emplace_back();
      // What can throw (std::bad_alloc) comes before the block goes live, or
      // abandons it: a live block left in state 0 would hold its waiters forever.
      if (keys_.size() + neighbours.size() > keys_.capacity()) keys_.reserve(2 * (keys_.size() + neighbours.size()) + 64);
      MemberBlock& b = members_[members_used_];
      b.key_offset = keys_.size();
      keys_.insert(keys_.end(), neighbours.begin(), neighbours.end());
      member_slots_[slot] = static_cast<int32_t>(members_used_++);
      b.slot = static_cast<int32_t>(slot);
      b.id = id;
      b.variant = variant;
      b.key_length = static_cast<int>(neighbours.size());
      b.count = 0;
      b.u = b.p = b.v = b.phi = nullptr;
      b.state.store(0, std::memory_order_relaxed);
      // Keep the table at most half full; a rehash happens only when a step
      // holds more blocks than any step before.
      if (2 * (members_used_ + 1) > member_slots_.size()) {
        try {
          rehash(member_slots_, members_used_, members_, [&](size_t k) {
            const MemberBlock& e = members_[k];
            return member_hash(e.id, e.variant,
                               std::span<const int32_t>(keys_.data() + e.key_offset, static_cast<size_t>(e.key_length)));
          });
        } catch (...) {
          b.state.store(2, std::memory_order_release);
          throw;
        }
      }
      return {&b, true};
    }
  }
  return wait(found);
}

void CliqueCache::publish(MemberBlock& b, const Vec3& u_g, const Vec3& u_avoid, int count, const double* u,
                          const double* p, const double* v, const double* phi) {
  const size_t n3 = 3 * static_cast<size_t>(count);
  {
    std::lock_guard<SpinLock> lock(mutex_);
    if (limited_) committed_ = committed_ - member_doubles(max_count_) + member_doubles(static_cast<size_t>(count));
    b.u = allocate(n3);
    b.p = allocate(n3);
    b.v = allocate(n3);
    b.phi = allocate(static_cast<size_t>(count));
  }
  b.u_g = u_g;
  b.u_avoid = u_avoid;
  b.count = count;
  std::memcpy(b.u, u, n3 * sizeof(double));
  std::memcpy(b.p, p, n3 * sizeof(double));
  std::memcpy(b.v, v, n3 * sizeof(double));
  std::memcpy(b.phi, phi, static_cast<size_t>(count) * sizeof(double));
  b.state.store(1, std::memory_order_release);
}

void CliqueCache::abandon(MemberBlock& b) { b.state.store(2, std::memory_order_release); }

CliqueCache::Claim<PairBlock> CliqueCache::claim_pair(uint64_t snapshot, const MemberBlock& a, const MemberBlock& b) {
  PairBlock* found = nullptr;
  {
    std::lock_guard<SpinLock> lock(mutex_);
    begin(snapshot);
    ++claims_;
    size_t slot = 0;
    found = probe(pair_slots_, pairs_used_, pairs_, pair_hash(&a, &b), slot,
                  [&](const PairBlock& e) { return e.a == &a && e.b == &b; });
    if (found == nullptr) {
      if (!take(padded(static_cast<size_t>(a.count) * static_cast<size_t>(b.count)))) return {nullptr, false, true};
      if (pairs_used_ == pairs_.size())
        for (size_t k = std::max<size_t>(16, pairs_.size()); k > 0; --k) pairs_.emplace_back();
      PairBlock& e = pairs_[pairs_used_];
      e.psi = allocate(static_cast<size_t>(a.count) * static_cast<size_t>(b.count));  // before it goes live
      pair_slots_[slot] = static_cast<int32_t>(pairs_used_++);
      e.slot = static_cast<int32_t>(slot);
      e.a = &a;
      e.b = &b;
      e.state.store(0, std::memory_order_relaxed);
      if (2 * (pairs_used_ + 1) > pair_slots_.size()) {
        try {
          rehash(pair_slots_, pairs_used_, pairs_, [&](size_t k) { return pair_hash(pairs_[k].a, pairs_[k].b); });
        } catch (...) {
          e.state.store(2, std::memory_order_release);
          throw;
        }
      }
      return {&e, true};
    }
  }
  return wait(found);
}

bool CliqueCache::take(size_t doubles) {
  if (!limited_) return true;
  if (full_ || committed_ + doubles > kLimitDoubles) {
    full_ = true;
    return false;
  }
  committed_ += doubles;
  return true;
}

void CliqueCache::reserve(size_t members, size_t pairs, size_t count, size_t key_ids, size_t pair_entries) {
  std::lock_guard<SpinLock> lock(mutex_);
  max_count_ = std::max(max_count_, count);
  while (members_.size() < members) members_.emplace_back();
  while (pairs_.size() < pairs) pairs_.emplace_back();
  grow_table(member_slots_, members);
  grow_table(pair_slots_, pairs);
  if (keys_.capacity() < key_ids) keys_.reserve(key_ids);
  // What publish() and claim_pair() take for blocks of `count` candidates,
  // with padding at most 7 per array; in floating point, because a huge
  // candidate count would wrap size_t.
  const double c = static_cast<double>(count);
  const double entries = pair_entries == SIZE_MAX ? c * c : static_cast<double>(pair_entries);
  const double want = static_cast<double>(members) * (10.0 * c + 28.0) + static_cast<double>(pairs) * (entries + 7.0);
  const size_t need = want >= static_cast<double>(kLimitDoubles) ? kLimitDoubles : static_cast<size_t>(want);
  size_t total = 0;
  for (const Chunk& k : chunks_) total += k.size;
  if (total < need) {
    // One chunk, so that blocks are never skipped to a next chunk's start.
    chunks_.clear();
    add_chunk(need);
  }
  chunk_ = cursor_ = 0;
}

bool CliqueCache::shares(uint64_t snapshot) {
  std::lock_guard<SpinLock> lock(mutex_);
  begin(snapshot);
  return active_ && !full_;
}

void CliqueCache::publish(PairBlock& b) { b.state.store(1, std::memory_order_release); }
void CliqueCache::abandon(PairBlock& b) { b.state.store(2, std::memory_order_release); }

int CliqueCache::member_blocks() const {
  std::lock_guard<SpinLock> lock(mutex_);
  return static_cast<int>(members_used_);
}
int CliqueCache::pair_blocks() const {
  std::lock_guard<SpinLock> lock(mutex_);
  return static_cast<int>(pairs_used_);
}

}  // namespace gibbsflock
