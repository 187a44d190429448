// Quasar's import of Mitsuba 3 XML scenes against Mitsuba 3's own renders of
// the same files (issue 16 item 4). Each tests/data/mitsuba/NAME.xml has a
// reference NAME_ref.exr rendered once by scripts/mitsuba-refs.sh (Mitsuba
// 3.9.1, llvm_ad_rgb, `path` with max_depth -1, box filter): its R, G, B are
// the mean and its batch<k>.R/G/B channels independent batches of the
// samples, read here as the passes of a PassSet so that the block z-test
// (check/block_compare.h) includes the reference's own noise. Mitsuba is not
// needed to run these tests.
//
// Running: cornell (pt and photons), specular, plastic (smooth and rough
// alpha 0.1), twin (rough plastic alpha 0.25), roughconductor, environment, spot,
// thindielectric. The twin
// found that the rough coat's table held 1 - reflectance instead of the
// transmittance (3-4 % bright, max|z| 9.6; host/scene/plastic_tables.cpp).
// roughdielectric (a rough glass cube and a thin pane) and
// roughdielectric_box (the cube alone).
// The conversions of all of them are checked in tests/cpu/test_mitsuba_import.cpp.
#include <cmath>
#include <cstdio>

#include "image/image_io.h"
#include "render_harness.h"

namespace quasar::test {
namespace {

std::string mitsuba_path(const std::string& file) { return std::string(QUASAR_SOURCE_DIR) + "/tests/data/mitsuba/" + file; }

// The batches of NAME_ref.exr as the passes of a PassSet.
PassSet mitsuba_reference(const std::string& name) { return mitsuba_batches(mitsuba_path(name + "_ref.exr")); }

void report(const std::string& what, const BlockComparison& c) {
  std::printf("%-30s relMSE %.2e (noise %.2e)  max|z| %.2f over %d blocks (bound %.2f)  mean ratio %.4f\n  largest:%s\n",
              what.c_str(), c.rel_mse, c.noise_rel_mse, c.max_abs_z, c.blocks, z_bound(c.blocks), c.mean_ratio,
              c.worst.c_str());
}

// Renders the import of NAME.xml with `opt` (passes x opt.spp_per_pass) at
// the reference's size and compares it block by block (8 x 8 pixels) with
// the reference, as the other render tests compare estimators: every block
// within the Bonferroni z bound, the relMSE explained by noise (at most 1.5 x
// its expectation plus 3e-4: a 1.7 % rms systematic error per block), the
// image means within 2 %.
void expect_matches_mitsuba(const std::string& name, RenderOptions opt, int passes) {
  PassSet ref = mitsuba_reference(name);
  ASSERT_GE(ref.passes.size(), 4u) << name << ": the reference has too few batches";
  Scene scene = load_scene(mitsuba_path(name + ".xml"));
  PassSet got = render_passes(scene, opt, passes, ref.w, ref.h, LAYER_BEAUTY);
  expect_finite(got);
  BlockComparison c = compare_blocks(got, ref, 8);
  report(name + " (" + (opt.method == Method::PathTrace ? "pt" : "photons") + ")", c);
  EXPECT_GT(c.blocks, 20) << name << ": too few lit blocks to compare";
  EXPECT_LT(c.max_abs_z, z_bound(c.blocks)) << name << c.worst;
  EXPECT_LT(c.rel_mse, 1.5 * c.noise_rel_mse + 3e-4) << name;
  EXPECT_NEAR(c.mean_ratio, 1.0, 0.02) << name;
}

// 32 passes of 16 spp (512 spp) for the path tracer: with 16 passes of 16
// the pass-to-pass variance of a block near the cornell point light was
// estimated badly enough that 1 seed in 7 gave |z| > 4.26 (5.2) without a
// bias (the same block was within 3.2 sigma at 4096 spp); at 32 x 16, ten
// seeds gave max |z| 2.1-3.3.
RenderOptions pt_options(uint32_t seed, int spp_per_pass) {
  RenderOptions o;
  o.method = Method::PathTrace;
  o.seed = render_seed(seed);
  o.spp_per_pass = spp_per_pass;
  return o;
}

}  // namespace

// Today's features, and the conventions: the camera (Mitsuba looks along +z
// with +x on the left, as Quasar; the red wall and the point light are on
// the left), fov_axis x, $parameters, twosided, a matrix transform, a disk,
// Mitsuba's max_depth -1 as Quasar's uncapped default.
TEST(MitsubaImport, CornellMatchesMitsuba) { expect_matches_mitsuba("cornell", pt_options(501, 16), 32); }

// The same scene by the standard photon method (BDD 1) at a small radius.
TEST(MitsubaImport, CornellPhotonsMatchMitsuba) {
  RenderOptions o;
  o.method = Method::Standard;
  o.bdd = 1;
  o.photons = 100000;
  o.seed = render_seed(502);
  o.spp_per_pass = 4;
  o.radius = 0.01;  // scene radius / 170: the density-estimation blur stays below the noise of 8x8 blocks
  expect_matches_mitsuba("cornell", o, 16);
}

// Smooth dielectric (Mitsuba's default bk7 / air) and a perfect mirror.
TEST(MitsubaImport, SpecularMatchesMitsuba) { expect_matches_mitsuba("specular", pt_options(503, 16), 32); }

// The glTF twin: rough plastic at alpha 0.25.
TEST(MitsubaImport, TwinMatchesMitsuba) { expect_matches_mitsuba("twin", pt_options(504, 16), 32); }

// Rough conductors: isotropic gold and anisotropic copper on Mitsuba's cube,
// whose face parametrisation (dp/du) the importer now copies: it read max|z|
// 31 on the cube with Quasar's own.
TEST(MitsubaImport, RoughConductorMatchesMitsuba) {
  expect_matches_mitsuba("roughconductor", pt_options(505, 16), 32);
}
// Rough dielectrics: a GGX alpha 0.2 glass cube beside a thin dielectric pane
// (the pane needs the thin dielectric, "dielectric": {"thin": true}), and the
// same room without the pane (roughdielectric_box.xml, its own reference).
TEST(MitsubaImport, RoughDielectricMatchesMitsuba) {
  expect_matches_mitsuba("roughdielectric", pt_options(506, 16), 32);
}
TEST(MitsubaImport, RoughDielectricBoxMatchesMitsuba) {
  expect_matches_mitsuba("roughdielectric_box", pt_options(510, 16), 32);
}
TEST(MitsubaImport, PlasticMatchesMitsuba) { expect_matches_mitsuba("plastic", pt_options(507, 16), 32); }

// The constant environment and a spot light.
TEST(MitsubaImport, EnvironmentMatchesMitsuba) {
  expect_matches_mitsuba("environment", pt_options(508, 16), 32);
}
TEST(MitsubaImport, SpotMatchesMitsuba) { expect_matches_mitsuba("spot", pt_options(509, 16), 32); }

// A thindielectric pane (int_ior 1.9) in front of a diffuse sphere: seen
// through, reflecting, and lighting the floor behind it.
TEST(MitsubaImport, ThinDielectricMatchesMitsuba) {
  expect_matches_mitsuba("thindielectric", pt_options(510, 16), 32);
}

}  // namespace quasar::test
