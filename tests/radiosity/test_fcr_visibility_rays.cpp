// What fcr's visibility rays are traced for (FcrResult::visibility_rays): the links' own V
// samples, the near-contact probes that are not kept as a V, and the probes' near-end tests.
#include <gtest/gtest.h>

#include <cstdio>

#include "fcr_test_trees.h"
#include "radiosity/face_cluster_radiosity.h"
#include "radiosity_test_scenes.h"

namespace facerad::test {
namespace {

// The near-contact probe (face_cluster_radiosity.cpp, decide) traces a sample for every link it
// may split, and the samples that come out all open on 16 informative pairs become the link's V
// (kMinKeptProbePairs). At c998c10 every probed link traced a second, fresh sample instead: the
// rays that decide nothing but the split, (probe + near_end) / link, were 2.11M / 2.07M = 1.02 on
// the app's Cornell box (bench_fcr --scene, 4.19M rays; counted with the same counters on a copy
// of c998c10), where this test measures 0.37 (0.76M / 2.08M of 2.84M rays; the rest is the probes
// of links that split, that re-examine an earlier round's link, or that are not all open, and the
// near-end tests of blocked pairs). The bound 0.5 leaves room for what depends on the scene and
// the seeds and fails before the rays double again. The near-contact rule must still fire (probes
// and near-end tests above zero), or the ratio would pass by switching it off.
TEST(FcrVisibilityRays, TheNearContactProbeAddsLittleToTheCornellBoxsOwnSamples) {
  const Scene scene = cornell_box();
  RayScene rays(scene.mesh);
  const ClusterTree tree = balanced_cluster_tree(scene);
  const FcrResult r = solve_face_cluster_radiosity_detailed(scene, tree, rays, FcrOptions{});
  const FcrVisibilityRays& v = r.visibility_rays;
  std::printf("rays %zu: links' own V %zu, probes not kept %zu, near-end tests %zu; (probe + near_end) / link %.3f\n",
              r.solution.stats.rays, v.link, v.probe, v.near_end, double(v.probe + v.near_end) / double(v.link));
  EXPECT_EQ(v.total(), r.solution.stats.rays);
  ASSERT_GT(v.link, 0u);
  EXPECT_GT(v.probe, 0u);
  EXPECT_GT(v.near_end, 0u);
  EXPECT_LE(double(v.probe + v.near_end), 0.5 * double(v.link));
}

}  // namespace
}  // namespace facerad::test
