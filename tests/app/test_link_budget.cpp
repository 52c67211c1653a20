// --max-memory against the fcr LINK structure (radiosity/link_budget.h): a limit large enough for
// the ray-tracing structure but too small for the links stops the solve while it refines, with
// exit status 1, one error line saying how large the link structure would be, and no image.
#include <gtest/gtest.h>

#include <cstdlib>

#include "radiosity/link_budget.h"
#include "test_support.h"

namespace facerad {
namespace {

namespace fs = std::filesystem;

TEST(LinkBudget, BytesGrowWithLinksAndElements) {
  // A Link is at least its two ids, kind, transfer vector, gain and visibility (30 bytes); the
  // per-link figure counts it three times while refining (previous, accepted, final lists).
  EXPECT_GE(link_bytes_while_refining(), 3u * 30u);
  EXPECT_GT(element_bytes(), 100u) << "moments alone hold ~50 floats";
  EXPECT_EQ(link_structure_bytes(10, 0), 10 * link_bytes_while_refining());
  EXPECT_EQ(link_structure_bytes(0, 7), 7 * element_bytes());
  MemoryBudget budget(link_structure_bytes(100, 100));
  EXPECT_NO_THROW(check_link_budget(&budget, 100, 100));
  EXPECT_THROW(check_link_budget(&budget, 101, 100), std::runtime_error);
  EXPECT_NO_THROW(check_link_budget(nullptr, size_t(1) << 40, size_t(1) << 40)) << "no budget: unlimited";
}

TEST(LinkBudget, FcrRenderFailsWithTheLinkStructuresSizeUnderATinyLimit) {
  const fs::path dir = test::scratch_dir();
  const std::string scene = "'" + (test::source_dir() / "scenes/cornell-box/cornell-box.json").string() + "'";
  const std::string out = "'" + (dir / "out.exr").string() + "'";
  const std::string args = "render " + scene + " -o " + out + " --method fcr --display flat --width 8 --height 8 -q";
  // The Cornell box's 38 triangles and an 8x8 image need ~8 KB for rays; 64 KB passes that check,
  // but fcr's hierarchy (a few hundred elements of ~0.4 KB) and its thousands of links do not fit.
  test::CommandResult r = test::run_facerad(args + " --max-memory 64k");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("facerad: error: the link structure ("), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("would need ~"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("more than --max-memory 64 KB"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("ray-tracing structure"), std::string::npos) << "stopped by the link check: " << r.output;
  EXPECT_FALSE(fs::exists(dir / "out.exr"));
  // The same render within a sufficient limit works: the limit, not the scene, stopped it.
  test::CommandResult ok = test::run_facerad(args + " --max-memory 1G");
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_TRUE(fs::exists(dir / "out.exr"));
}

}  // namespace
}  // namespace facerad
