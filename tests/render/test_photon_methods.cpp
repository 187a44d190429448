// The photon-map estimators against the path-traced reference
// (method.md section 7): the standard method at BDD 0, 1, 2 on the Cornell
// box and on a glass sphere (caustics), the quasi-specular method (both
// variants, BDD 0, 1, 2) on the paper's modified box; and the identities:
// without quasi-specular parts `qs` (its quasi-specular code compiled in)
// equals `standard` bit for bit; each layer against the path tracer's light
// split by the same rules; the progressive radius' bias against a fixed one.
#include <cmath>
#include <map>

#include "render_harness.h"

namespace quasar::test {

namespace {

// The path-traced reference of a scene at test resolution, rendered once per
// scene, size, pass and sample count (render_harness.h).
const PassSet& reference(const std::string& name, int w, int passes, int spp) {
  ReferenceSpec r;
  r.scene = name;
  r.w = r.h = w;
  r.passes = passes;
  r.spp = spp;
  r.seed = render_seed(1000);
  return reference_render(r).reflected;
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

// Progressive photon mapping (Knaus & Zwicker 2011): the radius shrinks from
// pass to pass, so the density-estimation bias of the late passes falls;
// with --alpha 1 (fixed radius) it stays. A large first radius (0.05 m, ten
// times the fixed default) makes the bias measurable at the box's corners
// and edges (4x4-pixel blocks at 32 x 32). Both runs use the same seed and passes (pass 0 is the same
// image). The region is the blocks whose bias the fixed run's first passes
// show against the path tracer (|z| > 3, sign s_b); over it the statistic of
// a pass is X = sum_b s_b block_b, and the bias of a run's late passes is
// mean X - the same sum over the reference, with the pass-to-pass variance of
// X (photons are shared by all blocks of a pass, so the blocks are not
// independent; X is). The difference of the two runs' biases needs no
// reference at all.
TEST(StandardMethod, BiasFallsWithShrinkingRadiusNotWithFixed) {
  const int w = 32;
  const PassSet& ref = reference("cornell_box.json", w, 16, 64);
  Scene scene = load_scene(scene_path("cornell_box.json"));
  RenderOptions fixed = photon_options(Method::Standard, 0, 20000);
  fixed.radius = 0.05;
  fixed.alpha = 1.0;
  RenderOptions shrinking = fixed;
  shrinking.alpha = kDefaultAlpha;
  const int passes = 32, early = 4, late_from = 16;
  PassSet f = render_passes(scene, fixed, passes, w, w, kReflected);
  PassSet sh = render_passes(scene, shrinking, passes, w, w, kReflected);
  expect_finite(f);
  expect_finite(sh);
  const int block = 4;
  auto fb = block_means(f, block), sb = block_means(sh, block), rb = block_means(ref, block);
  const size_t nb = rb[0].size();
  auto mean_var = [](const std::vector<double>& x) {
    double m = 0, v = 0;
    for (double a : x) m += a / x.size();
    for (double a : x) v += (a - m) * (a - m) / (x.size() - 1);
    return std::make_pair(m, v / x.size());  // the mean and the variance of the mean
  };
  // The region: blocks the fixed radius biases, from its first passes.
  std::vector<double> sign(nb, 0.0);
  int region = 0;
  for (size_t b = 0; b < nb; ++b) {
    std::vector<double> e, r;
    for (int p = 0; p < early; ++p) e.push_back(fb[p][b]);
    for (auto& q : rb) r.push_back(q[b]);
    auto [me, ve] = mean_var(e);
    auto [mr, vr] = mean_var(r);
    double z = (me - mr) / std::sqrt(ve + vr + 1e-30);
    if (std::fabs(z) > 3) sign[b] = z > 0 ? 1 : -1, ++region;
  }
  ASSERT_GT(region, 0) << "no block shows the bias of a 0.03 radius: the test cannot see bias";
  auto statistic = [&](const std::vector<std::vector<double>>& blocks, int from, int to) {
    std::vector<double> x;
    for (int p = from; p < to; ++p) {
      double sum = 0;
      for (size_t b = 0; b < nb; ++b) sum += sign[b] * blocks[p][b];
      x.push_back(sum);
    }
    return mean_var(x);
  };
  auto [xr, vr] = statistic(rb, 0, (int)rb.size());
  auto [xf, vf] = statistic(fb, late_from, passes);
  auto [xs, vs] = statistic(sb, late_from, passes);
  const double bias_f = xf - xr, bias_s = xs - xr;
  const double z_fixed = bias_f / std::sqrt(vf + vr), z_fall = (bias_f - bias_s) / std::sqrt(vf + vs);
  std::printf("radius %g, %d biased blocks; passes %d..%d: bias (sum over the region) fixed %.4f (z %.1f), "
              "alpha %.2f %.4f (%.2f of fixed), fall z %.1f\n",
              fixed.radius, region, late_from, passes - 1, bias_f, z_fixed, kDefaultAlpha, bias_s, bias_s / bias_f,
              z_fall);
  EXPECT_GT(z_fixed, 3.0) << "the fixed radius should stay biased in the late passes";
  EXPECT_GT(z_fall, 3.0) << "the shrinking radius' bias should fall below the fixed radius' one";
  // Over passes 16..31 the radius is 0.68 to 0.62 of the first (r^2 0.47 to 0.39); the bias, between
  // ~r (edges) and ~r^2 (smooth parts), falls at least 15 %.
  EXPECT_LT(bias_s, 0.85 * bias_f);
  EXPECT_EQ(f.passes[0], sh.passes[0]) << "pass 0 has the same radius in both runs";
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

// Without quasi-specular parts the quasi-specular method is the standard
// method (method.md section 3, "with Fs = 0 everywhere both variants reduce
// exactly to the standard method"). The scene's feature mask is forced to
// include FEAT_QS, so that the qs program is compiled with the quasi-specular
// code (material_fs_parts reads every qs_mask, all 0 here) and run; without
// the forcing the renderer would compile the standard program twice. The
// comparison is bit for bit: with every mask 0 both programs take the same
// branches and draw the same random numbers in the same order, and PoCL
// builds without fast maths, so any difference is a change of the estimator.
TEST(QuasiSpecular, SameAsStandardWithoutSplit) {
  Scene scene = load_scene(scene_path("cornell_box.json"));
  ASSERT_EQ(scene.features & FEAT_QS, 0u) << "cornell_box.json has a quasi-specular part";
  Scene forced = scene;
  forced.features |= FEAT_QS;
  {
    RenderOptions o = photon_options(Method::QuasiSpecular, 0, 1000);
    forced.camera.width = forced.camera.height = 8;
    Renderer r(forced, test_context(), o);
    ASSERT_FALSE(r.builds().empty());
    for (const BuildReport& b : r.builds()) {
      unsigned mask = 0;
      size_t at = b.options.find("-DQUASAR_FEATURES=");
      ASSERT_NE(at, std::string::npos) << b.options;
      mask = (unsigned)std::stoul(b.options.substr(at + 18), nullptr, 16);
      EXPECT_NE(mask & FEAT_QS, 0u) << "the qs program was built without the quasi-specular code: " << b.options;
    }
  }
  for (int bdd : {0, 1}) {
    PassSet a = render_passes(scene, photon_options(Method::Standard, bdd, 20000), 2, 32, 32);
    for (Variant v : {Variant::Main, Variant::Alt}) {
      RenderOptions o = photon_options(Method::QuasiSpecular, bdd, 20000);
      o.variant = v;
      PassSet b = render_passes(forced, o, 2, 32, 32);
      size_t differ = 0;
      double worst = 0;
      for (size_t p = 0; p < a.passes.size(); ++p)
        for (size_t i = 0; i < a.passes[p].size(); ++i)
          if (a.passes[p][i] != b.passes[p][i]) {
            ++differ;
            worst = std::max(worst, std::fabs(a.passes[p][i] - b.passes[p][i]) / std::max(1e-6, a.passes[p][i]));
          }
      EXPECT_EQ(differ, 0u) << "bdd " << bdd << (v == Variant::Main ? " main" : " alt") << ": " << differ
                            << " values differ, largest relative difference " << worst;
    }
  }
}

// Each layer of the standard method against an independent estimate: the
// path tracer's light split by the same camera rules (path_integrator.h,
// pt_split_class: direct light and caustics at vertices with nd <= BDD, the
// rest is Ed; the path tracer writes them to LAYER_DIRECT, LAYER_E0 and
// LAYER_ED). The scene: a glass sphere on a floor before a wall, under a lamp
// large enough for the path tracer to find the sphere's caustic (E0) by BSDF
// sampling. (The layers summing to the image is true by construction.)
static Scene caustic_scene() {
  return load_scene_from_string(R"({
    "camera": {"position": [0, 1.2, -2.2], "look_at": [0, 0.35, 0], "fov": 45, "resolution": [32, 32]},
    "materials": {"floor": {"diffuse": [0.7, 0.7, 0.7]}, "wall": {"diffuse": [0.6, 0.5, 0.4]},
                  "glass": {"dielectric": {"ior": 1.5}}, "lamp": {}},
    "objects": [
      {"shape": "quad", "center": [0, 0, 0], "u": [1.5, 0, 0], "v": [0, 0, 1.5], "material": "floor"},
      {"shape": "quad", "center": [0, 0.75, 1.5], "u": [1.5, 0, 0], "v": [0, 0.75, 0], "material": "wall"},
      {"shape": "sphere", "center": [0, 0.4, 0], "radius": 0.35, "subdivisions": 4, "material": "glass"},
      {"shape": "quad", "center": [0, 2.2, 0], "u": [0.8, 0, 0], "v": [0, 0, 0.8], "material": "lamp",
       "emission": {"radiance": [4, 4, 4], "two_sided": true}}
    ]
  })", "caustic_layers.json", ".");
}

//
// The statistics: 64 passes (variances with 63 degrees of freedom) and 4 x 4
// blocks (64 blocks at 32 x 32), each block as noisy as an 8 x 8 block of the
// first version (16 passes, 16 blocks): with 16 blocks the relMSE bound (1.5
// times the noise's, as in every render test) is a chi-square of at most 16
// degrees of freedom over 16, above 1.5 with probability 0.09 or more for each
// caustic and diffuse layer, and z had 15-degree-of-freedom variances of
// heavy-tailed caustic passes: that version failed at 10 of 20 seeds with the
// albedo roulette and 9 of 20 with the throughput roulette
// (docs/performance.md, "Throughput roulette on").
TEST(StandardMethod, LayersMatchPathTracerSplit) {
  Scene scene = caustic_scene();
  // 128 passes, not 64: at 64 the relMSE bound of the heavy-tailed E0 and Ed
  // layers failed at 1 of 4 seeds with independent camera samples (seed 11:
  // E0 bdd 1 relMSE 0.406 against noise 0.204) and at 2 of 4 with the path
  // tracer's QMC samples (the default seed: 0.361 against 0.218); at 128 all
  // eight pass, largest relMSE / noise 1.52 (docs/performance.md,
  // "Quasi-Monte Carlo camera samples").
  const int w = 32, passes = 128, block = 4;
  for (int bdd : {0, 1}) {
    RenderOptions pt;
    pt.method = Method::PathTrace;
    pt.seed = render_seed(1000);
    pt.spp_per_pass = 16;
    pt.bdd = bdd;  // the split follows this BDD
    std::vector<PassSet> ref;
    render_passes(scene, pt, passes, w, w, LAYER_BEAUTY, &ref);
    RenderOptions o = photon_options(Method::Standard, bdd, 100000);
    o.radius = 0.01;
    std::vector<PassSet> layers;
    render_passes(scene, o, passes, w, w, LAYER_BEAUTY, &layers);
    const struct {
      int layer;
      const char* name;
    } kLayers[] = {{LAYER_DIRECT, "direct"}, {LAYER_E0, "E0"}, {LAYER_ED, "Ed"}};
    for (const auto& l : kLayers) {
      expect_finite(layers[l.layer]);
      BlockComparison c = compare_blocks(layers[l.layer], ref[l.layer], block);
      std::string what = std::string("caustic scene layer ") + l.name + ", bdd " + std::to_string(bdd);
      report(what.c_str(), c);
      EXPECT_GT(c.blocks, 0) << what << ": no block has signal";
      EXPECT_LT(c.max_abs_z, z_bound(c.blocks)) << what;
      EXPECT_LT(c.rel_mse, 1.5 * c.noise_rel_mse + 3e-4) << what;
    }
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
    // 16 camera samples a pixel a pass, not 4: the estimate's direct layer
    // (camera paths that reach the ceiling patch over the lamp through glossy
    // chains) is heavy-tailed. At 4, six seeds gave image means of 0.937-1.026
    // of the path tracer's (whose four seeds agree to 0.23 %), at 16 0.989-1.014,
    // for 1.8 s a render (docs/performance.md, "The spherical rectangle's 1.031").
    o.spp_per_pass = 16;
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

namespace quasar::test {

// A floor with a diffuse and a mirror part under a lamp: the lamp seen in the
// mirror part is emission after a purely specular event, added by the photon
// methods' camera paths as by the path tracer (method.md section 3: "every
// event before it was purely specular", an event, not a vertex: the floor is
// a non-purely-specular vertex whose mirror part was sampled). Found by a
// helper session: counted only before the first such vertex, the image read
// 0.58 of the path tracer's.
TEST(PhotonMethods, LampSeenInTheMirrorPartOfAMixedSurface) {
  const char* json = R"({
    "camera": {"position": [0, 1, -2], "look_at": [0, 0, -0.3], "fov": 60, "resolution": [32, 32]},
    "materials": {"floor": {"diffuse": [0.3, 0.3, 0.3], "mirror": [0.5, 0.5, 0.5]}},
    "objects": [
      {"shape": "quad", "center": [0, 0, 0], "u": [2, 0, 0], "v": [0, 0, -2], "material": "floor"},
      {"shape": "quad", "center": [0, 1.5, 1.5], "u": [0.5, 0, 0], "v": [0, 0, 0.5], "material": "floor",
       "emission": {"radiance": [4, 4, 4]}}
    ]
  })";
  Scene scene = load_scene_from_string(json, "mixed_mirror.json", ".");
  RenderOptions pt;
  pt.method = Method::PathTrace;
  pt.seed = render_seed(31);
  pt.spp_per_pass = 16;
  PassSet ref = render_passes(scene, pt, 48, 32, 32);
  for (Method m : {Method::Standard, Method::QuasiSpecular}) {
    for (int bdd : {0, 1}) {
      RenderOptions o = photon_options(m, bdd, 100000);
      o.radius = 0.005;
      o.spp_per_pass = 16;
      PassSet got = render_passes(scene, o, 48, 32, 32);
      expect_finite(got);
      BlockComparison c = compare_blocks(got, ref, 4);
      std::string what = std::string(method_name(m)) + " bdd " + std::to_string(bdd);
      report(what.c_str(), c);
      EXPECT_LT(c.max_abs_z, z_bound(c.blocks)) << what;
      EXPECT_NEAR(c.mean_ratio, 1.0, 0.03) << what;
    }
  }
}

}  // namespace quasar::test
