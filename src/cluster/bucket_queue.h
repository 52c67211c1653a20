// An exact bucketed priority queue for the greedy contraction: the same keys, the same pop order
// (least (cost, edge) first, ties by the smaller edge id, since a key is one 64-bit integer) and
// the same interface as LazyHeap (cluster_heap.h), cheaper where the contraction spends its time.
//
// Why: the contraction's pops come out almost sorted (on the 1.31M sphere only 3,177 of 1.31M
// contractions had a lower key than the one before), and most pushed keys lie well above the
// current least. LazyHeap sifts every one of them through an 8-ary heap of up to ~1.3M entries
// (10 MB, beyond the caches: a miss per level). Here a pushed key at or above `hi_` is appended
// to a radix bucket (a sequential write), and only the keys below `hi_` live in a small 8-ary
// heap, the window, that stays in cache.
//
// Structure (a radix heap, Ahuja, Mehlhorn, Orlin & Tarjan 1990, with a heap for its low end):
// - run_: the sorted initial keys, consumed in order (as in LazyHeap).
// - window_: every pushed key below hi_, in an 8-ary heap (out-of-order keys, below the last
//   popped one, land here too: it is a full heap, not a monotone structure).
// - buckets: every pushed key at or above hi_ (>= base_), in bucket bit_width(key ^ base_):
//   bucket i > 0 holds the keys that agree with base_ above bit i − 1 and have that bit set, so
//   every key of bucket i is below every key of bucket j > i. Buckets are unsorted chains of 2 KiB
//   chunks (memory: the keys held plus at most one partial chunk per bucket).
// - Invariant: window_ holds at least two keys whenever a bucket holds any, so top() and
//   second() read the run and the window only. When the window runs low, the lowest non-empty
//   bucket moves into it if it is small (sorted, then hi_ = the end of its range); a large one is
//   split first: base_ becomes its least key and its keys drop into lower buckets (each key
//   moves down at most once per bit level, sequential reads and writes). A window that grows
//   past kSpillAt gives its keys above the kWindowKeys least back to the buckets (spill()).
#pragma once
#include <algorithm>
#include <bit>
#include <memory>
#include <vector>

#include "cluster/cluster_heap.h"

namespace facerad {

class BucketQueue {
 public:
  static constexpr uint64_t kNoKey = OctaryHeap::kNoKey;

  BucketQueue() { assign({}); }
  void assign(std::vector<uint64_t>&& keys) {
    run_.assign(std::move(keys));
    window_ = OctaryHeap();
    window_.reserve(kWindowReserve);
    std::fill(std::begin(head_), std::end(head_), kNoChunk);
    std::fill(std::begin(count_), std::end(count_), size_t(0));
    bucketed_ = 0;
    base_ = hi_ = 0;
    spill_at_ = kSpillAt;
  }
  void push(uint64_t key) {
    if (key < hi_) {
      window_.push(key);
      if (window_.size() > spill_at_) spill();
      return;
    }
    append(bucket_of(key), key);
    if (window_.size() < 2) settle();
  }
  bool empty() const { return size() == 0; }
  size_t size() const { return run_.size() + heap_size(); }
  // Pushed keys held (window and buckets), as LazyHeap::heap_size().
  size_t heap_size() const { return window_.size() + bucketed_; }
  uint64_t top() const { return from_run() ? run_.front() : window_.top(); }
  // The sorted run's key k places after its front (kNoKey past its end), as LazyHeap::run_ahead.
  uint64_t run_ahead(size_t k) const { return run_.ahead(k); }
  // The key top() would return after pop() (kNoKey when none would be left), as LazyHeap::second().
  uint64_t second() const {
    if (from_run()) return std::min(run_.after_front(), window_.empty() ? kNoKey : window_.top());
    return std::min(run_.empty() ? kNoKey : run_.front(), window_.second());
  }
  uint64_t pop() {
    const uint64_t key = top();
    if (from_run()) {
      run_.pop();
    } else {
      window_.pop();
      settle();
    }
    return key;
  }
  // pop() then push(key).
  void replace_top(uint64_t key) {
    if (from_run()) {
      run_.pop();
      push(key);
    } else if (key < hi_) {
      window_.replace_top(key);
    } else {
      window_.pop();
      push(key);  // settles the window if it ran low
    }
  }
  // How often a bucket was split, and moved into the window (for tests and measurements).
  size_t splits() const { return splits_; }
  size_t window_moves() const { return window_moves_; }
  size_t spills() const { return spills_; }
  // Keeps the keys for which is_live(key) holds.
  template <class IsLive>
  void compact(IsLive is_live) {
    run_.compact(is_live);
    window_.compact(is_live);
    for (int b = 0; b < kBuckets; ++b) {
      scratch_.clear();
      drain(b, scratch_);
      for (uint64_t key : scratch_)
        if (is_live(key)) append(b, key);
    }
    std::vector<uint64_t>().swap(scratch_);
    settle();
  }

 private:
  static constexpr int kBuckets = 65;                  // bit_width of a 64-bit difference: 0 .. 64
  static constexpr size_t kWindowKeys = 1024;          // a bucket at most this large moves into the window whole
  static constexpr size_t kWindowReserve = 1 << 16;    // window entries reserved up front (512 KB)
  static constexpr size_t kSpillAt = 8 * kWindowKeys;  // a window this large gives its upper keys back
  static constexpr uint32_t kNoChunk = ~uint32_t(0);
  static constexpr uint32_t kChunkKeys = 255;
  static constexpr uint32_t kBlockChunks = 1024;       // chunks are allocated 2 MiB at a time
  struct alignas(64) Chunk {
    uint32_t next;  // the older chunk of the same bucket
    uint32_t count;
    uint64_t keys[kChunkKeys];
  };
  static_assert(sizeof(Chunk) == 2048);

  bool from_run() const { return !run_.empty() && (window_.empty() || run_.front() < window_.top()); }
  int bucket_of(uint64_t key) const { return int(std::bit_width(key ^ base_)); }  // key >= base_
  Chunk& chunk(uint32_t c) { return blocks_[c / kBlockChunks][c % kBlockChunks]; }
  uint32_t new_chunk() {
    if (!free_chunks_.empty()) {
      const uint32_t c = free_chunks_.back();
      free_chunks_.pop_back();
      return c;
    }
    if (chunks_made_ == blocks_.size() * kBlockChunks) blocks_.emplace_back(new Chunk[kBlockChunks]);  // untouched until used
    return chunks_made_++;
  }
  void append(int b, uint64_t key) {
    uint32_t h = head_[b];
    if (h == kNoChunk || chunk(h).count == kChunkKeys) {
      const uint32_t c = new_chunk();
      chunk(c).next = h;
      chunk(c).count = 0;
      head_[b] = h = c;
    }
    Chunk& ch = chunk(h);
    ch.keys[ch.count++] = key;
    ++count_[b];
    ++bucketed_;
  }
  // Empties bucket b: its chain, detached, and how many keys it held.
  uint32_t detach(int b) {
    const uint32_t c = head_[b];
    head_[b] = kNoChunk;
    bucketed_ -= count_[b];
    count_[b] = 0;
    return c;
  }
  void drain(int b, std::vector<uint64_t>& out) {
    for (uint32_t c = detach(b); c != kNoChunk;) {
      Chunk& ch = chunk(c);
      out.insert(out.end(), ch.keys, ch.keys + ch.count);
      const uint32_t next = ch.next;
      free_chunks_.push_back(c);
      c = next;
    }
  }
  // A window that grew large (hi_ was set far above the least key by a sparse, wide bucket, and
  // later keys filled the gap) keeps its kWindowKeys least keys and returns the rest to the
  // buckets: hi_ comes down to the cut. Keys below base_ cannot go back (buckets hold keys >=
  // base_), so the cut is at least base_; when that leaves the window large, the next try waits
  // until it has doubled (amortised O(1) per push either way).
  void spill() {
    scratch_.assign(window_.begin(), window_.end());
    std::nth_element(scratch_.begin(), scratch_.begin() + kWindowKeys, scratch_.end());
    const uint64_t cut = std::max(scratch_[kWindowKeys], base_);
    if (cut < hi_) {
      window_.filter([&](uint64_t k) { return k < cut; }, [&](uint64_t k) { append(bucket_of(k), k); });
      hi_ = cut;
      ++spills_;
    }
    spill_at_ = std::max(kSpillAt, 2 * window_.size());
    settle();  // (the window keeps >= kWindowKeys keys, so this is only for the invariant's sake)
  }
  // Restores the invariant: the window holds two keys, or no bucket holds any.
  void settle() {
    while (window_.size() < 2 && bucketed_ > 0) {
      int b = 0;
      while (count_[b] == 0) ++b;
      if (b == 0 || count_[b] <= kWindowKeys) {
        // Every key of bucket b is above the window's (at most one) key and below every other
        // bucket's: sorted, they extend the window as a valid heap. (Bucket 0 holds copies of
        // one key: never split.)
        scratch_.clear();
        drain(b, scratch_);
        std::sort(scratch_.begin(), scratch_.end());
        window_.append_sorted(scratch_.begin(), scratch_.end());
        ++window_moves_;
        // Just above the largest moved key (not the end of b's range, which for a high bucket
        // spans most of the key space): later keys above it go to the buckets again.
        hi_ = scratch_.back() + 1;
      } else {
        // Split: its least key becomes the base, and its keys fall into buckets below b (they
        // agree with the new base above bit b − 1). The buckets above b keep their meaning.
        ++splits_;
        const uint32_t first = detach(b);
        uint64_t least = kNoKey;
        for (uint32_t c = first; c != kNoChunk; c = chunk(c).next) {
          const Chunk& ch = chunk(c);
          for (uint32_t k = 0; k < ch.count; ++k) least = std::min(least, ch.keys[k]);
        }
        base_ = hi_ = least;  // the window's key, if any, is below hi_ already
        for (uint32_t c = first; c != kNoChunk;) {
          Chunk& ch = chunk(c);
          for (uint32_t k = 0; k < ch.count; ++k) append(bucket_of(ch.keys[k]), ch.keys[k]);
          const uint32_t next = ch.next;
          free_chunks_.push_back(c);  // after its keys are read: append may reuse it from here on
          c = next;
        }
      }
    }
  }

  SortedRun run_;
  OctaryHeap window_;
  uint32_t head_[kBuckets];
  size_t count_[kBuckets];
  size_t bucketed_ = 0;
  uint64_t base_ = 0;  // every bucketed key is >= base_
  uint64_t hi_ = 0;    // every window key is below hi_, every bucketed key at or above it
  std::vector<std::unique_ptr<Chunk[]>> blocks_;
  uint32_t chunks_made_ = 0;
  std::vector<uint32_t> free_chunks_;
  std::vector<uint64_t> scratch_;
  size_t splits_ = 0, window_moves_ = 0, spills_ = 0;
  size_t spill_at_ = kSpillAt;
};

}  // namespace facerad
