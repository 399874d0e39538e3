// The per-step store of shared clique work (plugins/sdk clique_cache.hpp):
// keys, one computation per key under threads, reset per snapshot, failure
// propagation and the alignment the identity argument relies on.
#include "gibbsflock/clique_cache.hpp"
#include "gibbsflock/scratch_pool.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

#include "gibbsflock/testing/alloc_counter.hpp"

using namespace gibbsflock;

namespace {

// Publishes a block of n candidates whose entries encode (tag, index).
void fill(CliqueCache& cache, MemberBlock& b, int n, double tag) {
  std::vector<double> u(3 * static_cast<size_t>(n)), p(u.size()), v(u.size()), phi(static_cast<size_t>(n));
  for (size_t k = 0; k < u.size(); ++k) {
    u[k] = tag + static_cast<double>(k);
    p[k] = tag + 1000.0 + static_cast<double>(k);
    v[k] = tag + 2000.0 + static_cast<double>(k);
  }
  for (size_t k = 0; k < phi.size(); ++k) phi[k] = tag + 3000.0 + static_cast<double>(k);
  cache.publish(b, Vec3(tag, 0, 0), Vec3(0, tag, 0), n, u.data(), p.data(), v.data(), phi.data());
}

bool aligned64(const void* p) { return reinterpret_cast<uintptr_t>(p) % 64 == 0; }

}  // namespace

TEST(CliqueCache, SameKeyIsComputedOnceAndReused) {
  CliqueCache cache;
  const std::vector<int32_t> nb{2, 5};
  auto first = cache.claim_member(7, 3, 0, nb);
  ASSERT_TRUE(first.compute);
  EXPECT_EQ(first.block->id, 3);
  fill(cache, *first.block, 4, 10.0);
  auto again = cache.claim_member(7, 3, 0, nb);
  EXPECT_FALSE(again.compute);
  EXPECT_EQ(again.block, first.block);
  EXPECT_EQ(again.block->count, 4);
  EXPECT_EQ(again.block->u_g, Vec3(10.0, 0, 0));
  EXPECT_EQ(again.block->u_avoid, Vec3(0, 10.0, 0));
  EXPECT_EQ(again.block->controls()(2, 3), 10.0 + 11.0);
  EXPECT_EQ(again.block->positions()(0, 1), 10.0 + 1000.0 + 3.0);
  EXPECT_EQ(again.block->velocities()(1, 0), 10.0 + 2000.0 + 1.0);
  EXPECT_EQ(again.block->unary()(3), 10.0 + 3003.0);
  // Any part of the key that differs is another block.
  for (auto other : {cache.claim_member(7, 4, 0, nb), cache.claim_member(7, 3, 1, nb),
                     cache.claim_member(7, 3, 0, std::vector<int32_t>{2}),
                     cache.claim_member(7, 3, 0, std::vector<int32_t>{2, 6}),
                     cache.claim_member(7, 3, 0, std::vector<int32_t>{})}) {
    EXPECT_TRUE(other.compute);
    EXPECT_NE(other.block, first.block);
    fill(cache, *other.block, 1, 0.0);
  }
  EXPECT_EQ(cache.member_blocks(), 6);
}

TEST(CliqueCache, NewSnapshotStartsEmpty) {
  CliqueCache cache;
  auto a = cache.claim_member(1, 0, 0, {});
  fill(cache, *a.block, 2, 1.0);
  EXPECT_FALSE(cache.claim_member(1, 0, 0, {}).compute);
  auto b = cache.claim_member(2, 0, 0, {});
  EXPECT_TRUE(b.compute);
  EXPECT_EQ(cache.member_blocks(), 1);
  fill(cache, *b.block, 2, 2.0);
  EXPECT_EQ(cache.claim_member(2, 0, 0, {}).block->u_g.x(), 2.0);
}

TEST(CliqueCache, StaleSlotsOfEarlierStepsAreNeitherFoundNorInTheWay) {
  // The table is not cleared between steps. Step 1 fills it with 40 keys;
  // step 2 claims 12 of those and 12 new ones, all computed afresh, then finds
  // each of its 24 again; step 3 (fewer blocks than the stale indices)
  // finds none of step 2's.
  CliqueCache cache;
  const double x[3] = {1, 2, 3};
  auto claim = [&](uint64_t snap, int32_t id, int32_t nb) {
    const int32_t n[] = {nb};
    auto c = cache.claim_member(snap, id, 0, n);
    if (c.compute) cache.publish(*c.block, Vec3::Zero(), Vec3::Zero(), 1, x, x, x, x);
    return c;
  };
  for (int i = 0; i < 40; ++i) ASSERT_TRUE(claim(1, i, 7).compute);
  for (int i = 0; i < 12; ++i) EXPECT_TRUE(claim(2, i, 7).compute) << i;
  for (int i = 0; i < 12; ++i) EXPECT_TRUE(claim(2, 100 + i, 8).compute) << i;
  for (int i = 0; i < 12; ++i) EXPECT_FALSE(claim(2, i, 7).compute) << i;
  for (int i = 0; i < 12; ++i) EXPECT_FALSE(claim(2, 100 + i, 8).compute) << i;
  EXPECT_EQ(cache.member_blocks(), 24);
  EXPECT_TRUE(claim(3, 105, 8).compute);
  EXPECT_TRUE(claim(3, 3, 7).compute);
  EXPECT_FALSE(claim(3, 105, 8).compute);
  EXPECT_EQ(cache.member_blocks(), 2);
}

TEST(CliqueCache, PairsAreKeyedByOrderedMemberBlocks) {
  CliqueCache cache;
  auto a = cache.claim_member(1, 0, 0, {});
  fill(cache, *a.block, 3, 0.0);
  auto b = cache.claim_member(1, 1, 0, {});
  fill(cache, *b.block, 2, 0.0);
  auto ab = cache.claim_pair(1, *a.block, *b.block);
  ASSERT_TRUE(ab.compute);
  EXPECT_EQ(ab.block->matrix().rows(), 3);
  EXPECT_EQ(ab.block->matrix().cols(), 2);
  ab.block->matrix().setConstant(4.5);
  cache.publish(*ab.block);
  auto again = cache.claim_pair(1, *a.block, *b.block);
  EXPECT_FALSE(again.compute);
  EXPECT_EQ(again.block, ab.block);
  EXPECT_EQ(std::as_const(*again.block).matrix()(2, 1), 4.5);
  auto ba = cache.claim_pair(1, *b.block, *a.block);  // the other orientation is another matrix
  EXPECT_TRUE(ba.compute);
  cache.publish(*ba.block);
  EXPECT_EQ(cache.pair_blocks(), 2);
}

TEST(CliqueCache, ArraysStartOn64ByteLines) {
  CliqueCache cache;
  for (int n : {1, 3, 7, 13}) {
    auto c = cache.claim_member(5, n, 0, {});
    fill(cache, *c.block, n, 0.0);
    EXPECT_TRUE(aligned64(c.block->u) && aligned64(c.block->p) && aligned64(c.block->v) && aligned64(c.block->phi)) << n;
  }
  auto a = cache.claim_member(5, 1, 0, {});
  auto b = cache.claim_member(5, 3, 0, {});
  auto pair = cache.claim_pair(5, *a.block, *b.block);
  EXPECT_TRUE(aligned64(pair.block->psi));
  cache.publish(*pair.block);
}

TEST(CliqueCache, ConcurrentClaimsComputeEachKeyOnce) {
  CliqueCache cache;
  constexpr int kThreads = 4, kKeys = 50;
  for (uint64_t snapshot = 1; snapshot <= 20; ++snapshot) {
    std::atomic<int> computed{0}, wrong{0};
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t)
      threads.emplace_back([&, t] {
        for (int k = 0; k < kKeys; ++k) {
          const int key = (k + t * 7) % kKeys;  // the threads meet on every key in another order
          auto c = cache.claim_member(snapshot, key, 0, std::vector<int32_t>{key + 1});
          if (c.compute) {
            ++computed;
            std::this_thread::yield();  // give the others time to find it unfinished
            fill(cache, *c.block, 1 + key % 5, static_cast<double>(key));
          }
          if (c.block->count != 1 + key % 5 || c.block->u_g.x() != key) ++wrong;
        }
      });
    for (auto& th : threads) th.join();
    EXPECT_EQ(computed.load(), kKeys) << "snapshot " << snapshot;
    EXPECT_EQ(wrong.load(), 0) << "snapshot " << snapshot;
    EXPECT_EQ(cache.member_blocks(), kKeys);
  }
}

TEST(CliqueCache, AbandonedBlockMakesWaitersRedoAlone) {
  CliqueCache cache;
  auto owner = cache.claim_member(1, 0, 0, {});
  ASSERT_TRUE(owner.compute);
  std::atomic<bool> threw{false};
  std::thread waiter([&] {
    try {
      cache.claim_member(1, 0, 0, {});
    } catch (const SharedWorkFailed&) {
      threw = true;
    }
  });
  cache.abandon(*owner.block);
  waiter.join();
  EXPECT_TRUE(threw.load());
  EXPECT_THROW(cache.claim_member(1, 0, 0, {}), SharedWorkFailed);
  EXPECT_TRUE(cache.claim_member(2, 0, 0, {}).compute);  // the next step starts clean
}

TEST(CliqueCache, RepeatedStepDoesNotAllocate) {
  if (!gibbsflock::testing::allocation_counting()) GTEST_SKIP() << "allocation counting is off under AddressSanitizer";
  CliqueCache cache;
  std::vector<double> data(3 * 40, 1.0);
  std::vector<MemberBlock*> blocks;  // reserved here: only the cache's allocations count
  blocks.reserve(30);
  auto step = [&](uint64_t snapshot) {
    blocks.clear();
    for (int i = 0; i < 30; ++i) {
      const int32_t nb[] = {i + 1, i + 2, i + 3};
      auto c = cache.claim_member(snapshot, i, 0, nb);
      cache.publish(*c.block, Vec3::Zero(), Vec3::Zero(), 40, data.data(), data.data(), data.data(), data.data());
      blocks.push_back(c.block);
    }
    for (size_t i = 0; i + 1 < blocks.size(); ++i) cache.publish(*cache.claim_pair(snapshot, *blocks[i], *blocks[i + 1]).block);
  };
  step(1);
  long n = 0;
  {
    const gibbsflock::testing::AllocationScope scope;
    for (uint64_t s = 2; s < 6; ++s) step(s);
    n = scope.count();
  }
  EXPECT_EQ(n, 0);
}

TEST(CliqueCache, ReservedStepDoesNotAllocateTheFirstTime) {
  if (!gibbsflock::testing::allocation_counting()) GTEST_SKIP() << "allocation counting is off under AddressSanitizer";
  // 30 members of 40 candidates with 3 neighbours each, 29 pairs: within the
  // reservation, so even the first step allocates nothing. One member more
  // than reserved must allocate (the probe sees the growth).
  CliqueCache cache;
  cache.reserve(30, 29, 40, 90);
  std::vector<double> data(3 * 40, 1.0);
  std::vector<MemberBlock*> blocks;
  blocks.reserve(31);
  auto step = [&](uint64_t snapshot, int members) {
    blocks.clear();
    for (int i = 0; i < members; ++i) {
      const int32_t nb[] = {i + 1, i + 2, i + 3};
      auto c = cache.claim_member(snapshot, i, 0, nb);
      cache.publish(*c.block, Vec3::Zero(), Vec3::Zero(), 40, data.data(), data.data(), data.data(), data.data());
      blocks.push_back(c.block);
    }
    for (size_t i = 0; i + 1 < blocks.size() && i < 29; ++i)
      cache.publish(*cache.claim_pair(snapshot, *blocks[i], *blocks[i + 1]).block);
  };
  long first = 0, over = 0;
  {
    const gibbsflock::testing::AllocationScope scope;
    step(1, 30);
    first = scope.count();
  }
  {
    const gibbsflock::testing::AllocationScope scope;
    step(2, 31);
    over = scope.count();
  }
  EXPECT_EQ(first, 0);
  EXPECT_GT(over, 0);
}

TEST(ScratchPool, LeasesAreDistinctSizedAndReused) {
  ScratchPool<CliqueCache> pool;
  int sized = 0;
  pool.reserve(2, [&](CliqueCache& c) {
    ++sized;
    c.reserve(4, 6, 10, 12);
  });
  EXPECT_EQ(sized, 2);
  const auto a = pool.acquire(), b = pool.acquire();
  EXPECT_NE(a.item, b.item);
  EXPECT_NE(a.serial, b.serial);
  // A block left by the last lease is not seen by the next one: its serial,
  // used as the snapshot, is new.
  const int32_t nb[] = {1};
  auto c = a.item->claim_member(a.serial, 0, 0, nb);
  ASSERT_TRUE(c.compute);
  const double x[3] = {1, 2, 3};
  a.item->publish(*c.block, Vec3::Zero(), Vec3::Zero(), 1, x, x, x, x);
  pool.release(a);
  const auto again = pool.acquire();
  EXPECT_EQ(again.item, a.item);  // the free one, no new object
  EXPECT_GT(again.serial, b.serial);
  EXPECT_TRUE(again.item->claim_member(again.serial, 0, 0, nb).compute);
  // More leases at once than reserved still work: a new object, sized too.
  const auto extra = pool.acquire();
  EXPECT_NE(extra.item, again.item);
  EXPECT_NE(extra.item, b.item);
  EXPECT_EQ(sized, 3);
  pool.release(b);
  pool.release(again);
  pool.release(extra);
  {
    // A scoped lease returns its object even when the scope throws.
    try {
      ScratchPool<CliqueCache>::Scoped s(pool);
      throw 1;
    } catch (int) {
    }
    const auto l1 = pool.acquire(), l2 = pool.acquire(), l3 = pool.acquire();
    EXPECT_EQ(sized, 3);  // all three were free again
    pool.release(l1);
    pool.release(l2);
    pool.release(l3);
  }
}

TEST(CliqueCache, LimitedCacheRefusesPastItsLimitForTheRestOfTheStep) {
  // Pairs of 2048 x 2048 candidates take 2^22 doubles each: after six member
  // blocks the fourth pair would pass the limit of 2^24. That claim, and
  // every later one of the step, is refused, and shares() says no; the next
  // steps do not share, until a measuring step.
  CliqueCache cache;
  cache.reserve(8, 8, 2048, 8);
  cache.limit();
  ASSERT_TRUE(cache.shares(1));
  std::vector<double> data(3 * 2048, 0.5);
  std::vector<MemberBlock*> blocks;
  for (int i = 0; i < 6; ++i) {
    const int32_t nb[] = {i + 100};
    auto c = cache.claim_member(1, i, 0, nb);
    ASSERT_TRUE(c.compute);
    ASSERT_FALSE(c.refused);
    cache.publish(*c.block, Vec3::Zero(), Vec3::Zero(), 2048, data.data(), data.data(), data.data(), data.data());
    blocks.push_back(c.block);
  }
  // 6 members take 6 x (3 x 6144 + 2048) = 122 880 doubles; then 3 pairs fit.
  int made = 0;
  for (size_t i = 0; i + 1 < blocks.size(); ++i) {
    auto c = cache.claim_pair(1, *blocks[i], *blocks[i + 1]);
    if (c.refused) {
      EXPECT_EQ(c.block, nullptr);
      break;
    }
    cache.publish(*c.block);
    ++made;
  }
  EXPECT_EQ(made, 3);
  const int32_t nb[] = {7};
  EXPECT_TRUE(cache.claim_member(1, 40, 0, nb).refused);  // the step is full
  EXPECT_FALSE(cache.shares(1));
  EXPECT_FALSE(cache.shares(2));  // a full step counts as not worth sharing
  EXPECT_FALSE(cache.claim_member(3, 40, 0, nb).refused);  // a new step starts empty
}

TEST(CliqueCache, LimitCountsMembersByTheirActualSize) {
  // A member is counted at max_count_ while computed and at its own size once
  // published: 700 members of 16 candidates fit (700 x 160 doubles), though
  // 700 at the bound of 2048 would not (700 x 20 480 > 2^24).
  CliqueCache cache;
  cache.reserve(8, 8, 2048, 8);
  cache.limit();
  std::vector<double> data(3 * 16, 0.5);
  for (int i = 0; i < 700; ++i) {
    const int32_t nb[] = {i};
    auto c = cache.claim_member(1, i, 0, nb);
    ASSERT_FALSE(c.refused) << i;
    cache.publish(*c.block, Vec3::Zero(), Vec3::Zero(), 16, data.data(), data.data(), data.data(), data.data());
  }
}

TEST(CliqueCache, StopsSharingWhileNothingRepeatsAndMeasuresAgain) {
  CliqueCache cache;
  const int quiet = CliqueCache::kProbeEvery - 1;
  auto distinct_step = [&](uint64_t s) {  // 10 claims, no key twice: 0 % reuse
    for (int i = 0; i < 10; ++i) fill(cache, *cache.claim_member(s, i, 0, {}).block, 1, 0.0);
  };
  auto repeating_step = [&](uint64_t s) {  // 10 claims of 5 keys: 50 % reuse
    for (int i = 0; i < 10; ++i) {
      auto c = cache.claim_member(s, i % 5, 0, {});
      if (c.compute) fill(cache, *c.block, 1, 0.0);
    }
  };
  uint64_t s = 1;
  ASSERT_TRUE(cache.shares(s));  // the first step shares
  distinct_step(s);
  for (int k = 0; k < quiet; ++k) EXPECT_FALSE(cache.shares(++s)) << k;
  EXPECT_TRUE(cache.shares(++s));  // the measuring step
  repeating_step(s);
  for (int k = 0; k < 3 * CliqueCache::kProbeEvery; ++k) {
    ASSERT_TRUE(cache.shares(++s)) << k;  // enough reuse: keeps sharing
    repeating_step(s);
  }
  // Just below the threshold (1 repeat in 11 claims = 9 %) stops it again.
  ASSERT_TRUE(cache.shares(++s));
  for (int i = 0; i < 11; ++i) {
    auto c = cache.claim_member(s, i == 10 ? 0 : i, 0, {});
    if (c.compute) fill(cache, *c.block, 1, 0.0);
  }
  EXPECT_FALSE(cache.shares(++s));
}
