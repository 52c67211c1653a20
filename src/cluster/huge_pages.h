// Large working arrays of clustering on transparent huge pages.
//
// On this project's machines (a paravirtualised VM) a 4 KiB page fault costs several
// microseconds: the ~600 MB a 1.3M-triangle hierarchy touches used to spend >1 s in the kernel
// (measured with perf: 12% of the run in the page-fault path). With THP in "madvise" mode (the
// Debian default) a region advised MADV_HUGEPAGE before its first touch is backed by 2 MiB pages,
// 512x fewer faults. Advice only: the kernel may ignore it, nothing else changes.
#pragma once
#include <sys/mman.h>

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

// v (empty, freshly made) gets n elements equal to value, on huge pages where the kernel agrees.
template <class T, class A>
void assign_on_huge_pages(std::vector<T, A>& v, size_t n, const T& value = T()) {
  std::vector<T, A> fresh;
  fresh.reserve(n);  // large blocks come straight from mmap, untouched until the fill below
  advise_huge_pages(fresh.data(), n * sizeof(T));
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
