// First-touch page faults taken off a sequential loop, on another core.
//
// The greedy contraction is one thread, and the machine's second core idles while it runs. Yet the
// contraction's working arrays that grow as it goes (the merged clusters' sums pool, the formation
// list) are reserved untouched, so the loop itself took their first-touch faults: the kernel
// zeroing each fresh (huge) page on the contraction's critical path (perf, cpu-clock, 1M-triangle
// geodesic sphere: clear_page_erms was 12.6% of the contraction's samples). A PagePrefaulter is a
// thread that faults in a region's pages ahead of the loop's writes with madvise(MADV_POPULATE_WRITE)
// (Linux >= 5.14): the kernel maps them writable without touching their contents, so it is safe
// while the loop writes the same region (no store of ours can overwrite one of the loop's), and
// with the region advised MADV_HUGEPAGE it populates huge pages. Nothing else changes: where the
// kernel refuses (older kernel, EINVAL) the loop simply takes its faults as before.
//
// request(end) asks for the region up to address `end`; the thread populates in order, each
// request past the last, and sleeps (futex wait) in between. The caller decides how far ahead to
// ask: only what it will write, so the resident memory stays what the loop would have touched
// anyway (plus its look-ahead).
#pragma once
#include <sys/mman.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <thread>

namespace facerad {

class PagePrefaulter {
 public:
  // Populates within [begin, begin + capacity), whole pages from the one holding `begin` (that
  // page holds the region's start, so it is in use by the caller as well).
  PagePrefaulter(const void* begin, size_t capacity)
      : base_(reinterpret_cast<uintptr_t>(begin) & ~uintptr_t(kPage - 1)),
        limit_(reinterpret_cast<uintptr_t>(begin) + capacity),
        thread_([this] { run(); }) {}
  ~PagePrefaulter() {
    wanted_.store(kStop, std::memory_order_release);
    wanted_.notify_one();
    thread_.join();
  }
  PagePrefaulter(const PagePrefaulter&) = delete;
  PagePrefaulter& operator=(const PagePrefaulter&) = delete;

  // Populate the region up to `end` (clamped to its capacity); a request short of an earlier one
  // changes nothing. Called from one thread (the loop's).
  void request(const void* end) {
    const uintptr_t e = std::min(limit_, reinterpret_cast<uintptr_t>(end));
    if (e <= requested_) return;
    requested_ = e;
    wanted_.store(e, std::memory_order_release);
    wanted_.notify_one();
  }

 private:
  static constexpr size_t kPage = 4096;
  static constexpr uintptr_t kStop = ~uintptr_t(0);
  void run() {
    uintptr_t done = base_;
    for (;;) {
      const uintptr_t want = wanted_.load(std::memory_order_acquire);
      if (want == kStop) return;
      // Whole pages; a partial last page waits for a request that covers it (or the capacity's end).
      const uintptr_t end = want >= limit_ ? (limit_ + kPage - 1) & ~uintptr_t(kPage - 1) : want & ~uintptr_t(kPage - 1);
      if (end > done) {
#ifdef MADV_POPULATE_WRITE
        madvise(reinterpret_cast<void*>(done), end - done, MADV_POPULATE_WRITE);
#endif
        done = end;
        continue;
      }
      wanted_.wait(want, std::memory_order_acquire);  // until a request (or the stop) changes it
    }
  }

  const uintptr_t base_, limit_;
  uintptr_t requested_ = 0;  // the loop's thread only
  std::atomic<uintptr_t> wanted_{0};
  std::thread thread_;  // last: starts after the members it reads are set
};

}  // namespace facerad
