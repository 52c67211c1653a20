// The two priority queues the greedy contraction can run on, with one order: least cost first,
// ties broken by the smaller dual edge id (so both produce the same hierarchy, bit for bit).
//
// LazyHeap: a sorted run of the initial keys plus an 8-ary min-heap of 64-bit keys (cost, edge) packed so that one integer compare is
//   the (cost, edge id) order. The eight children of a node fill exactly one 64-byte cache line,
//   so a pop touches one line per level, log8 n levels (vs log4 n half-lines before, log2 n for a
//   binary heap): the heap of a 1M-triangle mesh does not fit in cache, its levels are the misses.
//   The contraction keeps entries as LOWER BOUNDS (face_clustering.cpp): a cost that rose is not
//   pushed again until its old entry surfaces, so most re-evaluations push nothing.
// IndexedHeap: a binary heap of edge ids with a position per edge, so a cost change is a sift
//   up or down in place (decrease/increase-key) and removal is O(log n); no stale entries.
#pragma once
#include <algorithm>
#include <bit>
#include <iterator>
#include <vector>

#include <tbb/parallel_sort.h>

#include "cluster/huge_pages.h"
#include "scene/math.h"

namespace facerad {

// Monotone map of a non-NaN float to uint32 (negative costs exist, see cluster_cost.h): a < b
// as floats <=> bits(a) < bits(b). −0 must not reach it (callers canonicalise it to +0).
inline uint32_t cost_order_bits(float cost) {
  uint32_t u = std::bit_cast<uint32_t>(cost);
  return (u & 0x80000000u) ? ~u : (u | 0x80000000u);
}
inline float cost_from_order_bits(uint32_t bits) {
  return std::bit_cast<float>((bits & 0x80000000u) ? (bits & 0x7fffffffu) : ~bits);
}
inline uint64_t heap_key(float cost, uint32_t edge) { return (uint64_t(cost_order_bits(cost)) << 32) | edge; }
inline uint32_t key_edge(uint64_t key) { return uint32_t(key); }
inline float key_cost(uint64_t key) { return cost_from_order_bits(uint32_t(key >> 32)); }

// An 8-ary min-heap of packed keys: the eight children of a node fill exactly one 64-byte cache
// line, so a sift touches one line per level (log8 n levels). The heap part of LazyHeap and the
// window of BucketQueue.
class OctaryHeap {
 public:
  static constexpr uint64_t kNoKey = ~uint64_t(0);  // above every heap_key (NaN costs never enter)
  OctaryHeap() { heap_.assign(kPad, 0); }
  // Pages for `entries` reserved (and advised huge) before the first push.
  void reserve(size_t entries) {
    Storage fresh;
    fresh.reserve(kPad + entries);
    advise_huge_pages(fresh.data(), fresh.capacity() * sizeof(uint64_t));
    fresh.assign(heap_.begin(), heap_.end());
    heap_.swap(fresh);
  }
  size_t size() const { return heap_.size() - kPad; }
  bool empty() const { return size() == 0; }
  uint64_t top() const { return at(0); }
  void push(uint64_t key) {
    heap_.push_back(key);
    size_t pos = size() - 1;
    while (pos > 0) {
      size_t parent = (pos - 1) / kArity;
      uint64_t up = at(parent);
      if (up <= key) break;
      at(pos) = up;
      pos = parent;
    }
    at(pos) = key;
  }
  // Appends keys that are each >= every key already held, in increasing order: a sorted run
  // after the held ones keeps the heap property (parents have smaller indices).
  template <class It>
  void append_sorted(It begin, It end) { heap_.insert(heap_.end(), begin, end); }
  // The least key after top() (the root's eight children, one cache line), kNoKey if none.
  uint64_t second() const {
    uint64_t next = kNoKey;
    const size_t end = std::min(kArity + 1, size());
    for (size_t c = 1; c < end; ++c) next = std::min(next, at(c));
    return next;
  }
  void pop() {
    uint64_t last = heap_.back();
    heap_.pop_back();
    if (size() > 0) sift_down(0, last);
  }
  // pop() then push(key) in one sift.
  void replace_top(uint64_t key) { sift_down(0, key); }
  // Keeps the keys for which keep(key) holds, handing the others to drop(key), and restores the
  // heap in O(size).
  template <class Keep, class Drop>
  void filter(Keep keep, Drop drop) {
    auto end = std::partition(heap_.begin() + kPad, heap_.end(), keep);
    std::for_each(end, heap_.end(), drop);
    heap_.erase(end, heap_.end());
    for (size_t i = size() / kArity + 1; i-- > 0;)
      if (i < size()) sift_down(i, at(i));
  }
  template <class IsLive>
  void compact(IsLive is_live) {
    filter(is_live, [](uint64_t) {});
  }
  // The keys held, in heap order.
  const uint64_t* begin() const { return heap_.data() + kPad; }
  const uint64_t* end() const { return heap_.data() + heap_.size(); }

 private:
  static constexpr size_t kArity = 8;
  // Logical node i lives at heap_[i + kPad]: the children 8i+1 .. 8i+8 then start at physical
  // 8(i+1), a multiple of 8 entries = 64 bytes, i.e. on a cache line boundary.
  static constexpr size_t kPad = 7;
  using Storage = std::vector<uint64_t, AlignedAllocator<uint64_t, 64>>;
  uint64_t& at(size_t i) { return heap_[i + kPad]; }
  const uint64_t& at(size_t i) const { return heap_[i + kPad]; }
  void sift_down(size_t pos, uint64_t item) {
    const size_t n = size();
    for (;;) {
      size_t first = kArity * pos + 1;
      if (first >= n) break;
      size_t best = first;
      uint64_t best_key = at(first);
      const size_t end = std::min(first + kArity, n);
      for (size_t c = first + 1; c < end; ++c) {
        uint64_t k = at(c);
        if (k < best_key) {
          best_key = k;
          best = c;
        }
      }
      if (item <= best_key) break;
      at(pos) = best_key;
      pos = best;
    }
    at(pos) = item;
  }
  Storage heap_;
};

// The sorted initial keys, consumed in order: the first pass over the ~1.5 n initial entries is a
// sequential read instead of heap pops. The consumed front is never read again: its pages go back
// to the kernel every 2 MiB (the run is ~12 bytes per face; by the end of the contraction all of
// it is consumed).
class SortedRun {
 public:
  void assign(std::vector<uint64_t>&& keys) {
    run_ = std::move(keys);
    tbb::parallel_sort(run_.begin(), run_.end());
    cursor_ = 0;
  }
  size_t size() const { return run_.size() - cursor_; }
  bool empty() const { return cursor_ == run_.size(); }
  uint64_t front() const { return run_[cursor_]; }
  uint64_t after_front() const { return cursor_ + 1 < run_.size() ? run_[cursor_ + 1] : OctaryHeap::kNoKey; }
  // The key k places after the front (kNoKey past the end): for prefetching what it names.
  uint64_t ahead(size_t k) const { return cursor_ + k < run_.size() ? run_[cursor_ + k] : OctaryHeap::kNoKey; }
  void pop() {
    if ((++cursor_ & (kReleaseEntries - 1)) == 0) release_consumed();
  }
  // Keeps the keys for which is_live(key) holds, in a fresh, smaller buffer (the old one, partly
  // released, is freed).
  template <class IsLive>
  void compact(IsLive is_live) {
    std::vector<uint64_t> live_run;
    live_run.reserve(size_t(std::count_if(run_.begin() + cursor_, run_.end(), is_live)));
    std::copy_if(run_.begin() + cursor_, run_.end(), std::back_inserter(live_run), is_live);
    run_.swap(live_run);
    cursor_ = 0;
  }

 private:
  static constexpr size_t kReleaseEntries = (size_t(2) << 20) / sizeof(uint64_t);
  void release_consumed() {
    constexpr uintptr_t kPage = uintptr_t(2) << 20;
    const uintptr_t begin = (reinterpret_cast<uintptr_t>(run_.data()) + kPage - 1) & ~(kPage - 1);
    const uintptr_t end = reinterpret_cast<uintptr_t>(run_.data() + cursor_) & ~(kPage - 1);
    if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_DONTNEED);
  }
  std::vector<uint64_t> run_;
  size_t cursor_ = 0;
};

class LazyHeap {
 public:
  static constexpr uint64_t kNoKey = OctaryHeap::kNoKey;
  // Bulk load: the initial keys become the sorted run; only keys pushed later enter the 8-ary
  // heap, which therefore stays a fraction of the size.
  void assign(std::vector<uint64_t>&& keys) {
    const size_t count = keys.size();
    run_.assign(std::move(keys));
    heap_ = OctaryHeap();
    heap_.reserve(count / 2 + 64);
  }
  void push(uint64_t key) { heap_.push(key); }
  bool empty() const { return size() == 0; }
  size_t size() const { return heap_.size() + run_.size(); }
  uint64_t top() const { return from_run() ? run_.front() : heap_.top(); }
  // The sorted run's key k places after its front (kNoKey past its end), whether or not it is next.
  uint64_t run_ahead(size_t k) const { return run_.ahead(k); }
  // The key top() would return after pop() (kNoKey when none would be left), without popping:
  // the least of the run's next entry and the heap's top, or of the run's entry and the root's
  // eight children (one cache line). Lets the contraction see that a re-evaluated top is still
  // the least key, so it needs no re-queue.
  uint64_t second() const {
    if (from_run()) return std::min(run_.after_front(), heap_.empty() ? kNoKey : heap_.top());
    return std::min(run_.empty() ? kNoKey : run_.front(), heap_.second());
  }
  uint64_t pop() {
    const uint64_t key = top();
    if (from_run()) run_.pop();
    else heap_.pop();
    return key;
  }
  // pop() then push(key), in one sift when the top was in the heap.
  void replace_top(uint64_t key) {
    if (from_run()) {
      run_.pop();
      heap_.push(key);
    } else {
      heap_.replace_top(key);
    }
  }
  // Keeps the keys for which is_live(key) holds.
  template <class IsLive>
  void compact(IsLive is_live) {
    run_.compact(is_live);
    heap_.compact(is_live);
  }
  size_t heap_size() const { return heap_.size(); }

 private:
  bool from_run() const { return !run_.empty() && (heap_.empty() || run_.front() < heap_.top()); }
  SortedRun run_;
  OctaryHeap heap_;
};

class IndexedHeap {
 public:
  // All edges 0..n-1 with their costs; heapified in O(n).
  void assign(std::vector<float>&& costs) {
    cost_ = std::move(costs);
    heap_.resize(cost_.size());
    position_.resize(cost_.size());
    for (uint32_t i = 0; i < heap_.size(); ++i) heap_[i] = i;
    for (size_t i = heap_.size() / 2; i-- > 0;) sift_down(i);
    for (uint32_t i = 0; i < heap_.size(); ++i) position_[heap_[i]] = i;
  }
  bool empty() const { return heap_.empty(); }
  size_t size() const { return heap_.size(); }
  uint32_t top() const { return heap_[0]; }
  float cost(uint32_t edge) const { return cost_[edge]; }
  void remove(uint32_t edge) {
    uint32_t pos = position_[edge];
    if (pos == kInvalidIndex) return;
    uint32_t last = heap_.back();
    heap_.pop_back();
    position_[edge] = kInvalidIndex;
    if (pos == heap_.size()) return;
    heap_[pos] = last;
    position_[last] = pos;
    restore(pos);
  }
  void update(uint32_t edge, float cost) {
    cost_[edge] = cost;
    restore(position_[edge]);
  }

 private:
  bool before(uint32_t a, uint32_t b) const {
    return cost_[a] < cost_[b] || (cost_[a] == cost_[b] && a < b);
  }
  void restore(size_t pos) {
    if (pos > 0 && before(heap_[pos], heap_[(pos - 1) / 2])) sift_up(pos);
    else sift_down(pos);
  }
  void sift_up(size_t pos) {
    uint32_t item = heap_[pos];
    while (pos > 0) {
      size_t parent = (pos - 1) / 2;
      if (!before(item, heap_[parent])) break;
      heap_[pos] = heap_[parent];
      position_[heap_[pos]] = uint32_t(pos);
      pos = parent;
    }
    heap_[pos] = item;
    position_[item] = uint32_t(pos);
  }
  void sift_down(size_t pos) {
    uint32_t item = heap_[pos];
    const size_t n = heap_.size();
    for (;;) {
      size_t child = 2 * pos + 1;
      if (child >= n) break;
      if (child + 1 < n && before(heap_[child + 1], heap_[child])) ++child;
      if (!before(heap_[child], item)) break;
      heap_[pos] = heap_[child];
      position_[heap_[pos]] = uint32_t(pos);
      pos = child;
    }
    heap_[pos] = item;
    position_[item] = uint32_t(pos);
  }

  std::vector<float> cost_;
  std::vector<uint32_t> heap_;
  std::vector<uint32_t> position_;
};

}  // namespace facerad
