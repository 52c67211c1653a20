// `facerad bench scaling` end to end on two tiny museums: every (size, method) row present and
// numeric, the plots decodable PNGs of the documented size, projection-based skipping marked.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "render/image_io.h"
#include "render/scaling_study.h"
#include "test_support.h"

namespace facerad::test {
namespace {

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') quoted = !quoted;
    else if (c == ',' && !quoted) fields.push_back(field), field.clear();
    else field += c;
  }
  fields.push_back(field);
  return fields;
}

// The sanitizer stage of scripts/test.sh (kSanitizedBuild, test_support.h) runs
// the same study smaller: 1k and 2k triangles (1k is the smallest round size the generator hits
// within its 5%: 500 gives 380) at --error 5e-2 (progressive threshold 0.5). Progressive's shots
// are nearly all of the cost (Release, a23c900 binary: 2k,4k at 1e-2 took 21.8 CPU-s, progressive
// 20 of them; 1k,2k at 5e-2 3.2 CPU-s, 21 and 33 shots), so every method, row, column and plot
// is still produced and checked, ~7x cheaper (the 2k,4k run took 209 s under the sanitizers).
// Relative RMSE at 1k,2k, 5e-2 (same Release run): fcr 0.40/0.41, volume 0.78/0.77, progressive
// 0.33/0.33, all under the 0.9 bound below.

TEST(BenchScaling, TwoTinySizesAllMethodsWriteCsvAndPlots) {
  const auto dir = scratch_dir() / "scaling";
  const size_t small = kSanitizedBuild ? 1000 : 2000, large = kSanitizedBuild ? 2000 : 4000;
  const std::string sizes = kSanitizedBuild ? "1k,2k" : "2k,4k", error = kSanitizedBuild ? "5e-2" : "1e-2";
  const auto r = run_facerad("bench scaling --scene museum --sizes " + sizes + " --methods fcr,volume,progressive "
                             "--budget 600 --ref-spp 4 --ref-size 40x30 --error " + error + " --out '" +
                             dir.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("bench scaling: fcr at"), std::string::npos) << "progress on stderr";

  std::ifstream csv(dir / "scaling.csv");
  ASSERT_TRUE(csv) << "no scaling.csv";
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  EXPECT_EQ(line, scaling_csv_header());
  const std::vector<std::string> header = split_csv_line(line);
  std::vector<std::vector<std::string>> rows;
  while (std::getline(csv, line))
    if (!line.empty()) rows.push_back(split_csv_line(line));
  ASSERT_EQ(rows.size(), 6u) << "one row per size x method";
  const char* methods[] = {"fcr", "volume", "progressive"};
  for (size_t i = 0; i < rows.size(); ++i) {
    const auto& row = rows[i];
    ASSERT_EQ(row.size(), header.size()) << "row " << i;
    EXPECT_EQ(row[2], methods[i % 3]);
    EXPECT_EQ(row[3], "ok") << row[2] << " at " << row[0] << ": " << row[3];
    const size_t target = std::stoul(row[0]), triangles = std::stoul(row[1]);
    EXPECT_EQ(target, i < 3 ? small : large);
    // The generator's documented tolerance: within 5% of the target.
    EXPECT_NEAR(double(triangles), double(target), 0.05 * double(target));
    for (size_t c = 4; c < row.size(); ++c) {
      size_t used = 0;
      const double v = std::stod(row[c], &used);
      EXPECT_EQ(used, row[c].size()) << header[c] << " = '" << row[c] << "'";
      EXPECT_TRUE(std::isfinite(v) && v >= 0.0) << header[c] << " = " << row[c];
    }
    const double elements = std::stod(row[14]), rays = std::stod(row[16]), rmse = std::stod(row[17]);
    EXPECT_GT(elements, 0.0);
    EXPECT_GT(rays, 0.0);
    // A flat render of a lit room against a 4-spp reference: noisy, but far below 1 (a black or
    // wildly wrong image has relative RMSE ≥ 1).
    EXPECT_LT(rmse, 0.9) << row[2];
  }
  for (const char* name : {"time_vs_triangles.png", "cluster_time_vs_faces.png"}) {
    const Image plot = read_image(dir / name);
    EXPECT_EQ(plot.width, 640) << name;
    EXPECT_EQ(plot.height, 480) << name;
  }
}

TEST(BenchScaling, ProjectionExtrapolatesLogLogFromTheLastTwoSizes) {
  // t = n²: from (1000, 1 s) and (2000, 4 s) the projection at 8000 is 64 s.
  EXPECT_NEAR(project_seconds({{1000, 1.0}, {2000, 4.0}}, 8000), 64.0, 1e-9);
  // One point: linear in size.
  EXPECT_NEAR(project_seconds({{1000, 2.0}}, 3000), 6.0, 1e-9);
  // Time falling with size is never extrapolated downwards (slope clamped at 0).
  EXPECT_NEAR(project_seconds({{1000, 2.0}, {2000, 1.0}}, 4000), 1.0, 1e-9);
}

TEST(BenchScaling, OverBudgetMethodIsSkippedAndMarked) {
  const auto dir = scratch_dir() / "skip";
  // A 1e-3 s budget: the first size runs (nothing to project from), the second is projected over
  // budget and must appear as skipped, not vanish.
  const auto r = run_facerad("bench scaling --sizes 2k,3k --methods volume --budget 0.001 --ref-spp 1 "
                             "--ref-size 16x12 --error 1e-2 --out '" + dir.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream csv(dir / "scaling.csv");
  std::string line;
  std::vector<std::vector<std::string>> rows;
  std::getline(csv, line);
  while (std::getline(csv, line))
    if (!line.empty()) rows.push_back(split_csv_line(line));
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0][3], "ok");
  EXPECT_EQ(rows[1][3].rfind("skipped (projected ", 0), 0u) << rows[1][3];
  EXPECT_NE(rows[1][3].find("s > budget)"), std::string::npos) << rows[1][3];
  EXPECT_EQ(rows[1][4], "nan");
}

TEST(BenchScaling, BadArgumentsFailWithAMessage) {
  const auto dir = scratch_dir() / "bad";
  auto r = run_facerad("bench scaling --methods fcr,bogus --out '" + dir.string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("bogus"), std::string::npos) << r.output;
  r = run_facerad("bench scaling --ref-size 40 --out '" + dir.string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("--ref-size"), std::string::npos) << r.output;
  r = run_facerad("bench scaling --sizes 2x --out '" + dir.string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("--sizes"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace facerad::test
