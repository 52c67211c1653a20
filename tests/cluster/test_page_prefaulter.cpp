// The contraction's page prefaulter (cluster/page_prefaulter.h): it must fault in what was asked,
// no more, never change a byte, and leave the hierarchy bit for bit as without it.
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <thread>

#include "cluster/page_prefaulter.h"
#include "cluster_checks.h"
#include "test_meshes.h"

namespace facerad {
namespace {

// Resident pages among [first, first + count) of the mapping at base (mincore).
size_t resident_pages(const char* base, size_t first, size_t count) {
  const size_t page = size_t(sysconf(_SC_PAGESIZE));
  std::vector<unsigned char> in(count);
  if (mincore(const_cast<char*>(base) + first * page, count * page, in.data()) != 0) return size_t(-1);
  size_t resident = 0;
  for (unsigned char c : in) resident += c & 1;
  return resident;
}

TEST(PagePrefaulter, FaultsInWhatWasAskedAndKeepsTheContents) {
  const size_t page = size_t(sysconf(_SC_PAGESIZE));
  const size_t pages = 1024;  // 4 MiB (of 4 KiB pages) in a mapping of its own
  char* base = static_cast<char*>(mmap(nullptr, pages * page, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0));
  ASSERT_NE(base, MAP_FAILED);
  madvise(base, pages * page, MADV_NOHUGEPAGE);  // so a fault maps one page, whatever the THP mode
#ifdef MADV_POPULATE_WRITE
  if (madvise(base + (pages - 1) * page, page, MADV_POPULATE_WRITE) != 0) {
    munmap(base, pages * page);
    GTEST_SKIP() << "the kernel has no MADV_POPULATE_WRITE (Linux < 5.14): the contraction takes its own faults";
  }
#else
  munmap(base, pages * page);
  GTEST_SKIP() << "built without MADV_POPULATE_WRITE";
#endif
  // Data the prefaulter must not touch: a pattern on page 3, inside the requested range, written
  // before the request (and the last page, populated by the probe above, stays zero).
  std::memset(base + 3 * page, 0x5a, page);
  ASSERT_EQ(resident_pages(base, 0, 512), 1u);
  {
    PagePrefaulter prefaulter(base, pages * page);
    prefaulter.request(base + 256 * page);
    // The thread populates asynchronously: wait (at most 10 s, far beyond a 1 MiB populate) until
    // the first 256 pages are resident.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (resident_pages(base, 0, 256) != 256 && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    EXPECT_EQ(resident_pages(base, 0, 256), 256u);
    // A shorter request changes nothing; what was not asked for stays out.
    prefaulter.request(base + 10 * page);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    EXPECT_EQ(resident_pages(base, 256, pages - 257), 0u);
  }  // joins the thread
  for (size_t i = 0; i < page; ++i) ASSERT_EQ(base[3 * page + i], 0x5a) << "byte " << i;
  for (size_t p = 0; p < 256; ++p)
    if (p != 3) ASSERT_EQ(base[p * page + p % page], 0) << "page " << p;
  munmap(base, pages * page);
}

TEST(PagePrefaulter, TheHierarchyIsTheSameWithAndWithoutIt) {
  // 81,920 triangles: about 39k merged clusters alive at the most, so the pool grows through
  // several prefault chunks (8192 records each) while the contraction writes it.
  TriangleMesh sphere = test::make_sphere(6);
  ClusterOptions off;
  off.prefault_pages = false;
  ClusterStats stats_on, stats_off;
  ClusterTree a = test::cluster(sphere, {}, &stats_on), b = test::cluster(sphere, off, &stats_off);
  ASSERT_EQ(stats_on.contractions, sphere.triangle_count() - 1);
  EXPECT_EQ(a.children, b.children);
  EXPECT_EQ(a.cost, b.cost);
  EXPECT_EQ(a.perimeter, b.perimeter);
}

}  // namespace
}  // namespace facerad
