#pragma once
// Union-find over dense uint32 ids (faces, triangles), for grouping them into connected sets.
// Path halving keeps find near O(1) amortised without recursion; uniting under the smaller root
// makes every set's representative its smallest id, so results never depend on union order.

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

namespace facerad {

struct DisjointSets {
  std::vector<uint32_t> parent;
  explicit DisjointSets(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  uint32_t find(uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(uint32_t a, uint32_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

}  // namespace facerad
