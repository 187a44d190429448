// The photon-map estimators against the path-traced reference
// (method.md section 7): the standard method at BDD 0, 1, 2 on the Cornell
// box and on a glass sphere (caustics), the quasi-specular method (both
// variants, BDD 0, 1, 2) on the paper's modified box; and the identities:
// without quasi-specular parts `qs` equals `standard` bit for bit; the layers
// sum to the beauty image.
#include <cmath>
#include <map>

#include "render_harness.h"

namespace quasar::test {

namespace {

// The path-traced reference of a scene at test resolution, rendered once per
// scene and kept for all tests of this file.
const PassSet& reference(const std::string& name, int w, int passes, int spp) {
  static std::map<std::string, PassSet> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second;
  RenderOptions opt;
  opt.method = Method::PathTrace;
  opt.seed = render_seed(1000);
  opt.spp_per_pass = spp;
  PassSet s = render_passes(load_scene(scene_path(name)), opt, passes, w, w, kReflected);
  expect_finite(s);
  return cache[name] = s;
}

RenderOptions photon_options(Method m, int bdd, long long photons) {
  RenderOptions o;
  o.method = m;
  o.bdd = bdd;
  o.photons = photons;
  o.seed = render_seed(77);
  o.spp_per_pass = 4;
  // Half the default radius (scene radius / 100 = 4.8 mm in the boxes): the
  // density-estimation bias (blur at corners, edges and caustics, ~r^2) then
  // stays below the noise of 8x8-pixel blocks at 64 x 64.
  o.radius = 0.0024;
  return o;
}

void report(const char* what, const BlockComparison& c) {
  std::printf("%-34s relMSE %.2e (noise %.2e)  max|z| %.2f over %d blocks  mean ratio %.4f\n  largest:%s\n", what,
              c.rel_mse, c.noise_rel_mse, c.max_abs_z, c.blocks, c.mean_ratio, c.worst.c_str());
}

}  // namespace

// With a small fixed radius the density-estimation bias is below the noise
// of 8x8-pixel blocks, so every block must pass a z-test against the
// reference (Bonferroni over the blocks at family level 1e-3), and the
// relMSE must be explained by noise: at most 1.5 x its expectation for
// unbiased estimates, plus 3e-4 (a 1.7 % rms systematic error per block; the
// Eqc layer alone is 25 % of the glossy box, a wrong tag rule fails this).
static void expect_matches_reference(const PassSet& got, const PassSet& ref, const char* what) {
  expect_finite(got);
  BlockComparison c = compare_blocks(got, ref, 8);
  report(what, c);
  EXPECT_LT(c.max_abs_z, z_bound(c.blocks)) << what;
  EXPECT_LT(c.rel_mse, 1.5 * c.noise_rel_mse + 3e-4) << what;
  EXPECT_NEAR(c.mean_ratio, 1.0, 0.02) << what;
}

TEST(StandardMethod, CornellBoxMatchesPathTracer) {
  const PassSet& ref = reference("cornell_box.json", 64, 16, 64);
  Scene scene = load_scene(scene_path("cornell_box.json"));
  for (int bdd : {0, 1, 2}) {
    RenderOptions o = photon_options(Method::Standard, bdd, 200000);
    PassSet s = render_passes(scene, o, 16, 64, 64, kReflected);
    std::string what = "cornell_box standard bdd " + std::to_string(bdd);
    expect_matches_reference(s, ref, what.c_str());
  }
}

TEST(StandardMethod, GlassSphereCausticsMatchPathTracer) {
  const PassSet& ref = reference("glass_sphere.json", 64, 16, 64);
  Scene scene = load_scene(scene_path("glass_sphere.json"));
  for (int bdd : {0, 1, 2}) {
    // A caustic is sharp: a smaller radius (a quarter of the default) and
    // more photons keep the density-estimation blur below the block noise.
    RenderOptions o = photon_options(Method::Standard, bdd, 400000);
    o.radius = 0.0012;
    PassSet s = render_passes(scene, o, 16, 64, 64, kReflected);
    std::string what = "glass_sphere standard bdd " + std::to_string(bdd);
    expect_matches_reference(s, ref, what.c_str());
  }
}

// Progressive photon mapping: with radius shrinking (alpha = 0.7) and more
// passes the error against the reference falls.
TEST(StandardMethod, ErrorFallsWithPassesAndShrinkingRadius) {
  const PassSet& ref = reference("cornell_box.json", 64, 16, 64);
  Scene scene = load_scene(scene_path("cornell_box.json"));
  RenderOptions o = photon_options(Method::Standard, 0, 20000);
  o.alpha = 0.7;
  o.radius = 0.03;  // large at first: the bias is visible and must shrink
  PassSet s = render_passes(scene, o, 32, 64, 64, kReflected);
  auto mse_of_first = [&](int n) {
    PassSet part = s;
    part.passes.resize(n);
    PassSet one = part;
    one.passes = {part.mean(), part.mean()};  // relMSE of the mean image; z unused
    return compare_blocks(one, ref, 4).rel_mse;
  };
  double e2 = mse_of_first(2), e8 = mse_of_first(8), e32 = mse_of_first(32);
  std::printf("standard bdd 0, alpha 0.7: relMSE after 2, 8, 32 passes: %.3e %.3e %.3e\n", e2, e8, e32);
  EXPECT_LT(e8, e2);
  EXPECT_LT(e32, e8);
}

// The defaults are consistent: unless the user fixes the radius, it shrinks
// from scene radius / 50 (render_options.h); --radius alone fixes it, and so
// does --alpha 1 alone, at scene radius / 100.
TEST(StandardMethod, RadiusShrinksByDefaultUnlessFixed) {
  Scene scene = load_scene(scene_path("cornell_box.json"));
  scene.camera.width = scene.camera.height = 8;
  RenderOptions o;
  o.method = Method::Standard;
  o.photons = 1000;
  Renderer by_default(scene, test_context(), o);
  const double r0 = by_default.radius_for_pass(0);
  EXPECT_GT(r0, 0.0);
  EXPECT_LT(by_default.radius_for_pass(100), 0.6 * r0) << "the default radius should shrink";
  // r_n^2 = r_0^2 prod_{j<=n} (j + alpha) / (j + 1) ~ r_0^2 n^(alpha - 1) / Gamma(1 + alpha)
  // -> 0: the estimate is consistent (alpha 0.7: r_n / r_0 = 0.187 at n = 1e5).
  const double n = 1e5, want = std::pow(n, (kDefaultAlpha - 1.0) / 2.0) / std::sqrt(std::tgamma(1.0 + kDefaultAlpha));
  EXPECT_NEAR(by_default.radius_for_pass((long long)n) / r0, want, 0.01 * want);
  RenderOptions fixed = o;
  fixed.radius = 0.01;
  Renderer f(scene, test_context(), fixed);
  EXPECT_EQ(f.radius_for_pass(0), 0.01);
  EXPECT_EQ(f.radius_for_pass(1000), 0.01);
  RenderOptions alpha1 = o;
  alpha1.alpha = 1.0;
  Renderer a(scene, test_context(), alpha1);
  EXPECT_NEAR(a.radius_for_pass(1000) / r0, 0.5, 1e-12) << "alpha 1: fixed at scene radius / 100";
}

TEST(QuasiSpecular, SameAsStandardWithoutSplit) {
  Scene scene = load_scene(scene_path("cornell_box.json"));  // no material has a quasi-specular part
  for (int bdd : {0, 1}) {
    PassSet a = render_passes(scene, photon_options(Method::Standard, bdd, 20000), 2, 32, 32);
    for (Variant v : {Variant::Main, Variant::Alt}) {
      RenderOptions o = photon_options(Method::QuasiSpecular, bdd, 20000);
      o.variant = v;
      PassSet b = render_passes(scene, o, 2, 32, 32);
      for (size_t p = 0; p < a.passes.size(); ++p) EXPECT_EQ(a.passes[p], b.passes[p]) << "bdd " << bdd;
    }
  }
}

TEST(QuasiSpecular, LayersSumToBeauty) {
  Scene scene = load_scene(scene_path("cornell_qs.json"));
  for (Method m : {Method::Standard, Method::QuasiSpecular}) {
    std::vector<PassSet> layers;
    render_passes(scene, photon_options(m, 1, 20000), 2, 32, 32, LAYER_BEAUTY, &layers);
    double total = 0, nonzero_layers = 0;
    for (int l = 1; l < LAYER_SUMMED; ++l) {
      double s = 0;
      for (double v : layers[l].passes[0]) s += v;
      nonzero_layers += s > 0;
    }
    for (size_t i = 0; i < layers[0].passes[0].size(); ++i) {
      double sum = 0;
      for (int l = 1; l < LAYER_SUMMED; ++l) sum += layers[l].passes[0][i];
      double b = layers[LAYER_BEAUTY].passes[0][i];
      total += b;
      ASSERT_NEAR(sum, b, 1e-5 * std::max(1.0, std::fabs(b))) << "pixel value " << i;
    }
    EXPECT_GT(total, 0);
    EXPECT_GE(nonzero_layers, 2);  // the direct and Ed layers at least carry light
  }
}

// Both variants at BDD 0, 1, 2 on a box where all three components are
// present (the ceiling lamp lights the quasi-specular lobes of the blocks, so
// Eqc is not empty and the variants differ).
TEST(QuasiSpecular, GlossyCornellBoxMatchesPathTracer) {
  const PassSet& ref = reference("cornell_glossy.json", 64, 16, 64);
  Scene scene = load_scene(scene_path("cornell_glossy.json"));
  for (Variant v : {Variant::Main, Variant::Alt})
    for (int bdd : {0, 1, 2}) {
      RenderOptions o = photon_options(Method::QuasiSpecular, bdd, 200000);
      o.variant = v;
      PassSet s = render_passes(scene, o, 16, 64, 64, kReflected);
      std::string what = std::string("cornell_glossy qs ") + (v == Variant::Main ? "main" : "alt") + " bdd " +
                         std::to_string(bdd);
      expect_matches_reference(s, ref, what.c_str());
    }
}

// The paper's scene at BDD 0, where camera paths end at their first truly
// diffuse vertex. It is hard for the path tracer (the light is reached only
// through a small ceiling patch), so the reference takes many samples at a
// low resolution. (At BDD >= 1 this scene is the paper's example of noise
// that the standard method cannot remove; the glossy box above tests them.)
TEST(QuasiSpecular, ModifiedCornellBoxMatchesPathTracer) {
  const PassSet& ref = reference("cornell_qs.json", 32, 32, 1024);
  Scene scene = load_scene(scene_path("cornell_qs.json"));
  for (Variant v : {Variant::Main, Variant::Alt}) {
    RenderOptions o = photon_options(Method::QuasiSpecular, 0, 100000);
    o.variant = v;
    PassSet s = render_passes(scene, o, 16, 32, 32, kReflected);
    std::string what = std::string("cornell_qs qs ") + (v == Variant::Main ? "main" : "alt") + " bdd 0";
    expect_matches_reference(s, ref, what.c_str());
  }
}

}  // namespace quasar::test

namespace quasar::test {

// The same seed on the same device gives the same image, bit for bit, for
// the path tracer and for the photon methods (whose photon buffer is filled
// in thread order and then put in canonical order).
TEST(Determinism, SameSeedSameImage) {
  Scene scene = load_scene(scene_path("cornell_qs.json"));
  for (Method m : {Method::PathTrace, Method::Standard, Method::QuasiSpecular}) {
    RenderOptions o;
    o.method = m;
    o.photons = 20000;
    o.seed = 5;
    PassSet a = render_passes(scene, o, 2, 32, 32), b = render_passes(scene, o, 2, 32, 32);
    EXPECT_EQ(a.passes, b.passes) << method_name(m);
    o.seed = 6;
    PassSet c = render_passes(scene, o, 1, 32, 32);
    EXPECT_NE(a.passes[0], c.passes[0]) << method_name(m) << ": the seed must change the image";
  }
}

}  // namespace quasar::test

namespace quasar::test {

// Direct light by next-event estimation (E0 = caustics only) and direct light
// from photons (--photon-direct, E0 photons include the first hits) estimate
// the same image.
TEST(StandardMethod, PhotonDirectAgreesWithNextEvent) {
  Scene scene = load_scene(scene_path("cornell_box.json"));
  RenderOptions nee = photon_options(Method::Standard, 1, 200000);
  RenderOptions pd = nee;
  pd.photon_direct = true;
  pd.seed = render_seed(78);
  PassSet a = render_passes(scene, nee, 16, 64, 64, kReflected);
  PassSet b = render_passes(scene, pd, 16, 64, 64, kReflected);
  expect_finite(b);
  BlockComparison c = compare_blocks(b, a, 8);
  report("photon-direct vs next-event, bdd 1", c);
  EXPECT_LT(c.max_abs_z, z_bound(c.blocks));
  EXPECT_LT(c.rel_mse, 1.5 * c.noise_rel_mse + 3e-4);
}

}  // namespace quasar::test
