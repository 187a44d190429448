// Renders of imported glTF files (host/scene/import_gltf.cpp):
// - the Blender 3.4 export tests/data/gltf/room.glb against the same scene
//   written by hand in Quasar's format (room_twin.json): units (candela,
//   emissive strength), axes (Blender's +z up to glTF's +y up), the camera's
//   orientation, the node hierarchy, by block z-test of two path-traced renders,
//   and the orientation against Blender's own (its red wall on the left);
// - tests/data/gltf/twin.gltf (scripts/make-gltf-twin.py, the glTF twin of
//   tests/data/mitsuba/twin.xml) against Mitsuba 3's reference twin_ref.exr
//   (its batches read as passes, as in the Mitsuba import tests). It needs
//   the rough plastic material. It found that the rough coat's table held 1 -
//   reflectance instead of the transmittance: max|z| 7.83 over 48 blocks
//   (bound 4.26), the icosphere's floor-facing facets 10-20 % bright; with
//   the transmittance (host/scene/plastic_tables.cpp) max|z| 2.36.
#include <cmath>
#include <cstdio>

#include "image/image_io.h"
#include "render_harness.h"

namespace quasar::test {
namespace {

std::string data_path(const std::string& file) { return std::string(QUASAR_SOURCE_DIR) + "/tests/data/" + file; }

void report(const std::string& what, const BlockComparison& c) {
  std::printf("%-30s relMSE %.2e (noise %.2e)  max|z| %.2f over %d blocks (bound %.2f)  mean ratio %.4f\n  largest:%s\n",
              what.c_str(), c.rel_mse, c.noise_rel_mse, c.max_abs_z, c.blocks, z_bound(c.blocks), c.mean_ratio,
              c.worst.c_str());
}

// Every block within the Bonferroni z bound, the relMSE explained by noise
// (at most 1.5 x its expectation plus 3e-4), the image means within 2 %.
void expect_same(const PassSet& got, const PassSet& ref, const std::string& what) {
  expect_finite(got);
  BlockComparison c = compare_blocks(got, ref, 8);
  report(what, c);
  EXPECT_GT(c.blocks, 20) << what << ": too few lit blocks to compare";
  EXPECT_LT(c.max_abs_z, z_bound(c.blocks)) << what << c.worst;
  EXPECT_LT(c.rel_mse, 1.5 * c.noise_rel_mse + 3e-4) << what;
  EXPECT_NEAR(c.mean_ratio, 1.0, 0.02) << what;
}

RenderOptions pt_options(uint32_t seed, int spp_per_pass) {
  RenderOptions o;
  o.method = Method::PathTrace;
  o.seed = seed;
  o.spp_per_pass = spp_per_pass;
  return o;
}


}  // namespace

TEST(GltfRender, BlenderRoomMatchesHandWrittenTwin) {
  // Independent seeds: the two renders' noise must be independent for the z-test.
  PassSet got = render_passes(load_scene(data_path("gltf/room.glb")), pt_options(render_seed(601), 4), 16, 64, 64, kReflected);
  PassSet ref = render_passes(load_scene(data_path("gltf/room_twin.json")), pt_options(render_seed(601) + 1, 4), 16, 64,
                              64, kReflected);
  expect_finite(ref);
  expect_same(got, ref, "room.glb vs room_twin.json");
  // The orientation, independently of the hand-written twin: Blender's camera
  // looks along its +y with +x to the right, so its red wall (x = -2) is on
  // the image's left and the green one (x = +2) on the right.
  const std::vector<double> m = got.mean();
  double left = 0, right = 0;  // red minus green, in the outer eighths of the image
  for (int y = 0; y < got.h; ++y)
    for (int x = 0; x < got.w / 8; ++x) {
      const size_t l = (size_t(y) * got.w + x) * 3, r = (size_t(y) * got.w + (got.w - 1 - x)) * 3;
      left += m[l] - m[l + 1];
      right += m[r] - m[r + 1];
    }
  EXPECT_GT(left, 0) << "the red wall is not on the image's left";
  EXPECT_LT(right, 0) << "the green wall is not on the image's right";
}

TEST(GltfRender, TwinMatchesMitsuba) {
  Scene scene;
  try {
    scene = load_scene(data_path("gltf/twin.gltf"));
  } catch (const SceneError& e) {
    if (std::string(e.what()).find("unknown key \"plastic\"") != std::string::npos)
      GTEST_SKIP() << "needs the plastic material (issue 16 item 1, branch microfacet): " << e.what();
    throw;
  }
  PassSet ref = mitsuba_batches(data_path("mitsuba/twin_ref.exr"));
  ASSERT_GE(ref.passes.size(), 4u) << "twin_ref.exr has too few batches";
  PassSet got = render_passes(std::move(scene), pt_options(render_seed(603), 16), 16, ref.w, ref.h, LAYER_BEAUTY);
  expect_same(got, ref, "twin.gltf vs Mitsuba");
}

}  // namespace quasar::test
