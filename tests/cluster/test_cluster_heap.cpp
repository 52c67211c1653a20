// The lazy heap on its own, at a size where its sorted initial run crosses several 2 MiB release
// boundaries (the contraction tests use small meshes that never reach them): every pop must be the
// least key still held, across pushes, replace_top and compaction, exactly as a reference
// multiset says, and second() the key after it.
#include <gtest/gtest.h>

#include <iterator>
#include <random>
#include <set>

#include "cluster/cluster_heap.h"

namespace facerad {
namespace {

TEST(LazyHeap, PopsInOrderAcrossRunReleasesPushesAndCompaction) {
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
  LazyHeap heap;
  heap.assign(std::move(keys));
  uint32_t next_edge = uint32_t(initial);
  size_t pops = 0;
  while (!heap.empty()) {
    ASSERT_EQ(heap.size(), reference.size());
    const uint64_t top = heap.top();
    ASSERT_EQ(top, *reference.begin()) << "after " << pops << " pops";
    ASSERT_EQ(heap.second(), reference.size() > 1 ? *std::next(reference.begin()) : LazyHeap::kNoKey)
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

}  // namespace
}  // namespace facerad
