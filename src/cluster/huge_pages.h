// Large working arrays of clustering on transparent huge pages.
//
// On this project's machines (a paravirtualised VM) a 4 KiB page fault costs several
// microseconds: the ~600 MB a 1.3M-triangle hierarchy touches used to spend >1 s in the kernel
// (measured with perf: 12% of the run in the page-fault path). With THP in "madvise" mode (the
// Debian default) a region advised MADV_HUGEPAGE before its first touch is backed by 2 MiB pages,
// 512x fewer faults. Advice only: the kernel may ignore it, nothing else changes.
#pragma once
#include <sys/mman.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <new>
#include <vector>

namespace facerad {

inline void advise_huge_pages(const void* data, size_t bytes) {
  constexpr uintptr_t kHuge = uintptr_t(2) << 20;
  if (bytes < 2 * kHuge) return;
  uintptr_t begin = (reinterpret_cast<uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
  uintptr_t end = (reinterpret_cast<uintptr_t>(data) + bytes) & ~(kHuge - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}

// Faults [data, data + bytes) in on every core (TBB), 2 MiB blocks at a time, without changing a
// byte (madvise MADV_POPULATE_WRITE, Linux >= 5.14; where refused the later writes fault as
// before). Why: the fill that follows is one thread, and the kernel zeroing the fresh pages was
// a good part of its time. Measured on the 1M geodesic sphere (wall, load 8-11, 3-4 runs): the
// node geometry's seven arrays (152 MB) 0.108-0.135 -> 0.081-0.093 s, the tree's four link arrays
// 0.045-0.057 -> 0.021-0.031 s. (Filling the arrays side by side as well, parallel_invoke, gained
// nothing more: 0.086-0.089 s.)
inline void populate_in_parallel(const void* data, size_t bytes) {
#ifdef MADV_POPULATE_WRITE
  constexpr uintptr_t kHuge = uintptr_t(2) << 20, kPage = 4096;
  if (bytes < 2 * kHuge) return;
  // Blocks on 2 MiB boundaries (one huge page each), the first and last clamped to the region.
  const uintptr_t begin = reinterpret_cast<uintptr_t>(data) & ~(kPage - 1);
  const uintptr_t end = reinterpret_cast<uintptr_t>(data) + bytes;
  const uintptr_t first = begin & ~(kHuge - 1);
  const uintptr_t blocks = (end - first + kHuge - 1) / kHuge;
  tbb::parallel_for(uintptr_t(0), blocks, [&](uintptr_t b) {
    const uintptr_t from = std::max(begin, first + b * kHuge), to = std::min(end, first + (b + 1) * kHuge);
    madvise(reinterpret_cast<void*>(from), to - from, MADV_POPULATE_WRITE);
  });
#else
  (void)data;
  (void)bytes;
#endif
}

// v (empty, freshly made) gets n elements equal to value, on huge pages where the kernel agrees,
// its pages faulted in on every core before the (one-thread) fill.
template <class T, class A>
void assign_on_huge_pages(std::vector<T, A>& v, size_t n, const T& value = T()) {
  std::vector<T, A> fresh;
  fresh.reserve(n);  // large blocks come straight from mmap, untouched until the fill below
  advise_huge_pages(fresh.data(), n * sizeof(T));
  populate_in_parallel(fresh.data(), n * sizeof(T));
  fresh.assign(n, value);
  v.swap(fresh);
}

// Cache-line aligned storage for std::vector (the heap's 8-entry child blocks are one line each).
template <class T, size_t kAlign = 64>
struct AlignedAllocator {
  using value_type = T;
  AlignedAllocator() = default;
  template <class U>
  AlignedAllocator(const AlignedAllocator<U, kAlign>&) {}
  template <class U>
  struct rebind {
    using other = AlignedAllocator<U, kAlign>;
  };
  T* allocate(size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t(kAlign))); }
  void deallocate(T* p, size_t) { ::operator delete(p, std::align_val_t(kAlign)); }
  friend bool operator==(const AlignedAllocator&, const AlignedAllocator&) { return true; }
};

}  // namespace facerad
