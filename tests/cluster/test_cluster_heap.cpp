// The contraction's two lazy queues on their own (LazyHeap, BucketQueue), at a size where the
// sorted initial run crosses several 2 MiB release boundaries (the contraction tests use small
// meshes that never reach them): every pop must be the least key still held, across pushes,
// replace_top and compaction, exactly as a reference multiset says, and second() the key after
// it. The same pop order means the same hierarchy (ties are broken inside the 64-bit key).
#include <gtest/gtest.h>

#include <cmath>
#include <iterator>
#include <random>
#include <set>

#include "cluster/bucket_queue.h"
#include "cluster/cluster_heap.h"

namespace facerad {
namespace {

template <class Queue>
class LazyQueue : public ::testing::Test {};
using LazyQueues = ::testing::Types<LazyHeap, BucketQueue>;
TYPED_TEST_SUITE(LazyQueue, LazyQueues);

TYPED_TEST(LazyQueue, PopsInOrderAcrossRunReleasesPushesAndCompaction) {
  // Three release blocks of the run (262,144 keys each) and a partial fourth; the compaction
  // (which starts a fresh run) comes after two releases.
  const size_t initial = 3 * (size_t(2) << 20) / sizeof(uint64_t) + 12345;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<float> cost(-1.0f, 1.0f);
  std::vector<uint64_t> keys(initial);
  std::multiset<uint64_t> reference;
  for (size_t e = 0; e < initial; ++e) {
    keys[e] = heap_key(cost(rng) + 0.0f, uint32_t(e));
    reference.insert(keys[e]);
  }
  TypeParam heap;
  heap.assign(std::move(keys));
  uint32_t next_edge = uint32_t(initial);
  size_t pops = 0;
  while (!heap.empty()) {
    ASSERT_EQ(heap.size(), reference.size());
    const uint64_t top = heap.top();
    ASSERT_EQ(top, *reference.begin()) << "after " << pops << " pops";
    ASSERT_EQ(heap.second(), reference.size() > 1 ? *std::next(reference.begin()) : TypeParam::kNoKey)
        << "after " << pops << " pops";
    const uint64_t action = rng() % 8;
    if (action == 0) {
      // Re-queue the top at a larger key (what a deferred edge whose cost rose does).
      const uint64_t key = heap_key(std::min(1.5f, key_cost(top) + 0.25f * cost(rng) * cost(rng) + 1e-3f), key_edge(top));
      heap.replace_top(key);
      reference.erase(reference.begin());
      reference.insert(key);
    } else {
      heap.pop();
      reference.erase(reference.begin());
      ++pops;
      if (action == 1) {  // a new, possibly lower, key (a cost that dropped)
        const uint64_t key = heap_key(key_cost(top) + 0.1f * std::abs(cost(rng)) + 0.0f, next_edge++);
        heap.push(key);
        reference.insert(key);
      }
    }
    if (pops == 600000) {
      // Drop every key whose edge id is divisible by 5, as a compaction would drop stale entries.
      heap.compact([](uint64_t k) { return key_edge(k) % 5 != 0; });
      for (auto it = reference.begin(); it != reference.end();) it = key_edge(*it) % 5 == 0 ? reference.erase(it) : ++it;
      ++pops;
    }
  }
  EXPECT_TRUE(reference.empty());
  EXPECT_GT(pops, initial / 2);
}

// What the bucket queue's buckets must survive beyond the contraction-like sequence above: keys
// spread over many binary orders of magnitude (pushed far above the least key, so buckets split
// several times before they reach the window), keys pushed below the last popped one (the
// contraction's out-of-order costs), exact duplicates, negative costs, and long stretches with
// no initial run left. Checked pop for pop against LazyHeap and a reference multiset.
TEST(BucketQueue, MatchesLazyHeapOnWidelySpreadOutOfOrderAndDuplicateKeys) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto spread_cost = [&](float around) {  // around + sign · 2^[-24, 2): many bucket levels
    const double magnitude = std::exp2(-24.0 + 26.0 * unit(rng));
    return float(around + (unit(rng) < 0.9 ? magnitude : -magnitude)) + 0.0f;
  };
  std::vector<uint64_t> initial;
  for (uint32_t e = 0; e < 20000; ++e) initial.push_back(heap_key(spread_cost(0.0f), e));
  std::multiset<uint64_t> reference(initial.begin(), initial.end());
  LazyHeap heap;
  BucketQueue queue;
  heap.assign(std::vector<uint64_t>(initial));
  queue.assign(std::move(initial));
  uint32_t next_edge = 20000;
  size_t steps = 0;
  while (!reference.empty() && steps < 400000) {
    ++steps;
    ASSERT_EQ(queue.size(), reference.size());
    ASSERT_EQ(queue.top(), *reference.begin()) << "step " << steps;
    ASSERT_EQ(queue.top(), heap.top());
    ASSERT_EQ(queue.second(), heap.second()) << "step " << steps;
    const uint64_t top = queue.top();
    const float top_cost = key_cost(top);
    const uint64_t action = rng() % 16;
    if (action < 3) {  // re-queue the top at a key anywhere above it
      const uint64_t key = heap_key(std::max(top_cost, spread_cost(top_cost)), key_edge(top));
      queue.replace_top(key);
      heap.replace_top(key);
      reference.erase(reference.begin());
      reference.insert(key);
      continue;
    }
    queue.pop();
    heap.pop();
    reference.erase(reference.begin());
    if (action < 12 && steps < 300000) {  // pushes: mostly above, some below the popped key
      const int count = 1 + int(rng() % 4);
      for (int k = 0; k < count; ++k) {
        const uint64_t key = heap_key(spread_cost(top_cost), next_edge++);
        queue.push(key);
        heap.push(key);
        reference.insert(key);
        if (rng() % 64 == 0) {  // the same key twice (a stale entry equal to a live one)
          queue.push(key);
          heap.push(key);
          reference.insert(key);
        }
      }
    }
    if (steps == 150000) {
      auto live = [](uint64_t k) { return key_edge(k) % 3 != 0; };
      queue.compact(live);
      heap.compact(live);
      for (auto it = reference.begin(); it != reference.end();) it = live(*it) ? ++it : reference.erase(it);
    }
  }
  EXPECT_GT(steps, 300000u);  // the run was long consumed: the buckets carried most of the sequence
  // The paths under test were taken, many times each: large buckets split, small ones moved into
  // the window, and a window grown large spilled its upper keys back into the buckets.
  EXPECT_GT(queue.splits(), 20u) << queue.window_moves() << " moves, " << queue.spills() << " spills";
  EXPECT_GT(queue.window_moves(), 200u);
  EXPECT_GT(queue.spills(), 5u) << queue.splits() << " splits, " << queue.window_moves() << " moves";
}

}  // namespace
}  // namespace facerad
