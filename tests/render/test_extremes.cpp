// Numerical stability at the extremes: scene scale from 1e-3 to 1e4, albedo
// close to 1 in a closed scene (long paths), a gather radius of 1e-6 of the
// scene size, optically thin and thick media; the photon methods are compared
// with the path tracer (statistically) in each. (Grazing and axis-parallel rays: tests/cpu/test_bvh.cpp; Phong
// exponents to 1e6 and HG g = +-0.999: tests/cpu/test_bsdf.cpp, test_hg.cpp;
// accumulation over 1e9 samples and NaN handling: tests/cpu/test_film.cpp.)
#include <cmath>

#include "render_harness.h"

namespace quasar::test {

static Scene furnace(double radius, double albedo) {
  char json[1024];
  std::snprintf(json, sizeof json, R"({
    "camera": {"position": [0, 0, 0], "look_at": [0, 0, %g], "fov": 90, "resolution": [16, 16]},
    "materials": {"grey": {"diffuse": [%g, %g, %g]}},
    "objects": [{"shape": "sphere", "center": [0, 0, 0], "radius": %g, "subdivisions": 3, "material": "grey",
                 "emission": {"radiance": [1, 1, 1], "two_sided": true}}]
  })", radius, albedo, albedo, albedo, radius);
  return load_scene_from_string(json, "furnace.json", ".");
}

static double image_mean(const PassSet& s) {
  auto m = s.mean();
  double sum = 0;
  for (double v : m) sum += v;
  return sum / m.size();
}

// A photon method's render against the path tracer's, statistically: every
// block with signal by a z-test (Bonferroni over the blocks at family level
// 1e-3), and the image mean by a z-test from the pass-to-pass variance (it
// also covers images too dark for blocks with signal). `what` names the case.
static void expect_same_image(const PassSet& got, const PassSet& ref, int block, const std::string& what) {
  expect_finite(got);
  BlockComparison c = compare_blocks(got, ref, block);
  auto mean_var = [](const PassSet& s) {
    std::vector<double> x;
    for (const auto& p : s.passes) {
      double sum = 0;
      for (double v : p) sum += v;
      x.push_back(sum / p.size());
    }
    double m = 0, v = 0;
    for (double a : x) m += a / x.size();
    for (double a : x) v += (a - m) * (a - m) / (x.size() - 1);
    return std::make_pair(m, v / x.size());
  };
  auto [mg, vg] = mean_var(got);
  auto [mr, vr] = mean_var(ref);
  const double se = std::sqrt(vg + vr), z = se > 0 ? (mg - mr) / se : (mg == mr ? 0.0 : INFINITY);
  std::printf("%s: mean %.6g vs path tracer %.6g (z %.2f); %d blocks, max|z| %.2f (bound %.2f)\n", what.c_str(), mg,
              mr, z, c.blocks, c.max_abs_z, z_bound(c.blocks));
  EXPECT_LT(std::fabs(z), z_bound(1)) << what << ": the image mean differs from the path tracer's";
  if (c.blocks > 0) EXPECT_LT(c.max_abs_z, z_bound(c.blocks)) << what << ":" << c.worst;
}

// The furnace L = Le / (1 - a) must hold at every scale: ray offsets,
// epsilons and the gather radius all scale with the scene.
TEST(Extremes, FurnaceAtEveryScale) {
  for (double scale : {1e-3, 1.0, 1e4}) {
    RenderOptions pt;
    pt.method = Method::PathTrace;
    pt.seed = render_seed(21);
    pt.spp_per_pass = 16;
    PassSet s = render_passes(furnace(scale, 0.5), pt, 16, 16, 16);
    expect_finite(s);
    EXPECT_NEAR(image_mean(s) / 2.0, 1.0, 0.01) << "path tracer, scale " << scale;
    RenderOptions st;
    st.method = Method::Standard;
    st.bdd = 1;
    st.photons = 50000;
    st.seed = render_seed(22);
    st.spp_per_pass = 4;
    PassSet p = render_passes(furnace(scale, 0.5), st, 16, 16, 16);
    expect_finite(p);
    std::printf("furnace scale %g: path tracer %.4f, standard bdd 1 %.4f (expected 2)\n", scale, image_mean(s),
                image_mean(p));
    EXPECT_NEAR(image_mean(p) / 2.0, 1.0, 0.02) << "standard method, scale " << scale;
    expect_same_image(p, s, 4, "furnace standard bdd 1 vs path tracer, scale " + std::to_string(scale));
  }
}

// Albedo 0.99 in a closed scene: paths of ~100 bounces on average, L = 100 Le.
// A box, not the icosphere: interpolated shading normals do not conserve
// energy exactly (samples below the geometric surface are lost, about 0.07 %
// a bounce on the icosphere), which 100 bounces would turn into 7 %.
TEST(Extremes, AlbedoNearOneLongPaths) {
  const char* json = R"({
    "camera": {"position": [0.1, 0.2, 0.3], "look_at": [0, 0, 1], "fov": 90, "resolution": [16, 16]},
    "materials": {"grey": {"diffuse": [0.99, 0.99, 0.99]}},
    "objects": [{"shape": "box", "min": [-1, -1, -1], "max": [1, 1, 1], "material": "grey",
                 "emission": {"radiance": [1, 1, 1], "two_sided": true}}]
  })";
  RenderOptions pt;
  pt.method = Method::PathTrace;
  pt.seed = render_seed(23);
  pt.spp_per_pass = 64;
  PassSet s = render_passes(load_scene_from_string(json, "box_furnace.json", "."), pt, 4, 16, 16);
  expect_finite(s);
  double m = image_mean(s);
  std::printf("albedo 0.99 furnace: %.3f (expected 100)\n", m);
  EXPECT_NEAR(m / 100.0, 1.0, 0.02);
}

// A gather radius of 1e-6 of the scene size finds almost no photons (about
// 1e-8 expected per gather): the photon layers E0 and Ed are then empty and
// the image is the direct light and the emission seen, which must match the
// path tracer's direct layer (its light split by the camera rules at BDD 0,
// path_integrator.h) statistically. A radius that stops following the
// option (a floor, a scene-scaled minimum) brings photons back and fails.
TEST(Extremes, TinyGatherRadius) {
  Scene scene = load_scene(scene_path("cornell_box.json"));
  ReferenceSpec rs;
  rs.scene = "cornell_box.json";
  rs.w = rs.h = 32;
  rs.passes = 16;
  rs.spp = 16;
  rs.seed = render_seed(24);
  const Reference& ref = reference_render(rs);
  double ref_ed = image_mean(ref.layers[LAYER_ED]);
  RenderOptions o;
  o.method = Method::Standard;
  o.bdd = 0;
  o.photons = 20000;
  o.spp_per_pass = 4;
  o.seed = render_seed(25);
  o.radius = 1e-6 * 0.48;
  for (int knn : {0, 8}) {
    o.knn = knn;
    std::vector<PassSet> layers;
    PassSet s = render_passes(scene, o, 16, 32, 32, LAYER_BEAUTY, &layers);
    expect_finite(s);
    const std::string what = "tiny radius, knn " + std::to_string(knn);
    double photon_light = image_mean(layers[LAYER_E0]) + image_mean(layers[LAYER_ED]);
    std::printf("%s: E0 + Ed %.3g (path tracer's Ed %.3g)\n", what.c_str(), photon_light, ref_ed);
    EXPECT_LT(photon_light, 1e-3 * ref_ed) << what << ": the gathers found photons";
    expect_same_image(layers[LAYER_DIRECT], ref.layers[LAYER_DIRECT], 8, what + ", direct layer");
    expect_same_image(layers[LAYER_EMIT], ref.layers[LAYER_EMIT], 8, what + ", emit layer");
  }
}

}  // namespace quasar::test

namespace quasar::test {

// Media at optical depth 1e-4 and 1e4, absorbing and scattering (g = +-0.999):
// transmittance exp(-tau) where it is defined, and both photon methods
// against the path tracer (statistical, expect_same_image) in every case.
static Scene medium_box(double sigma_s, double sigma_a, double g) {
  char json[2048];
  std::snprintf(json, sizeof json, R"({
    "camera": {"position": [0, 0, -1], "look_at": [0, 0, 3], "fov": 2, "resolution": [8, 8]},
    "materials": {"black": {}, "boundary": {"index_matched": true}},
    "objects": [{"shape": "quad", "center": [0, 0, 3], "u": [0, 5, 0], "v": [5, 0, 0], "material": "black",
                 "emission": {"radiance": [1, 1, 1]}},
                {"shape": "box", "min": [-1, -1, 0], "max": [1, 1, 1], "material": "boundary",
                 "medium": {"sigma_s": [%g, %g, %g], "sigma_a": [%g, %g, %g], "g": %g}}]
  })", sigma_s, sigma_s, sigma_s, sigma_a, sigma_a, sigma_a, g);
  return load_scene_from_string(json, "medium_box.json", ".");
}

// Two passes: at these depths the images are (to the printed digits) exactly
// exp(-tau) for every method, with no pass-to-pass variance, so the
// comparison is one of values; the thick media with paths capped at 256
// events are costly (a photon deposits at each of its events).
constexpr int kMediumPasses = 2;

TEST(Extremes, OpticallyThinAndThickMedia) {
  RenderOptions pt;
  pt.method = Method::PathTrace;
  pt.seed = render_seed(41);
  pt.spp_per_pass = 16;
  // Absorbing only: the camera sees exp(-tau) of the lamp through 1 m.
  auto photon_methods_match = [&](const Scene& scene, const PassSet& ref, const RenderOptions& base,
                                  const std::string& what) {
    for (Method m : {Method::Standard, Method::QuasiSpecular}) {
      RenderOptions o = base;
      o.method = m;
      o.bdd = 1;
      o.photons = 20000;
      o.spp_per_pass = 4;
      o.seed = base.seed + 1;  // independent of the path tracer's render
      PassSet p = render_passes(scene, o, (int)ref.passes.size(), 8, 8);
      expect_same_image(p, ref, 2, what + ", " + method_name(m) + " bdd 1");
    }
  };
  for (double tau : {1e-4, 1e4}) {
    Scene scene = medium_box(0.0, tau, 0.0);
    PassSet s = render_passes(scene, pt, kMediumPasses, 8, 8);
    expect_finite(s);
    double m = image_mean(s), want = std::exp(-tau);
    std::printf("absorbing medium, optical depth %g: %.6g (expected %.6g)\n", tau, m, want);
    EXPECT_NEAR(m, want, 1e-3);
    photon_methods_match(scene, s, pt, "absorbing medium, optical depth " + std::to_string(tau));
  }
  // Scattering, albedo 1, strongly forward and backward: finite for every
  // method; the thin one transmits exp(-1e-4) unscattered plus what scatters forward.
  // The thick one, 1e4 mean free paths of a medium that never absorbs, needs
  // ~1e8 scattering events a path to let light out: far beyond the safety
  // bound (kernels/shared/path_depth.h). This test is about the extremes,
  // not about that transport, so it caps paths explicitly (metered), the
  // same cap for every method.
  pt.max_depth = 256;
  for (double g : {0.999, -0.999}) {
    for (double tau : {1e-4, 1e4}) {
      Scene scene = medium_box(tau, 0.0, g);
      PassSet s = render_passes(scene, pt, kMediumPasses, 8, 8);
      expect_finite(s);
      if (tau < 1) EXPECT_NEAR(image_mean(s), 1.0, 2e-3) << "g " << g;
      photon_methods_match(scene, s, pt,
                           "scattering medium, optical depth " + std::to_string(tau) + ", g " + std::to_string(g));
    }
  }
}

}  // namespace quasar::test

namespace quasar::test {

// A 1 m sphere on a ground quad of half-size `half` (flat along y), lit by a
// point light: the sphere's shadow falls on the quad beside it.
static Scene ground_and_sphere(const char* half) {
  char json[1024];
  std::snprintf(json, sizeof json, R"({
    "camera": {"position": [0, 4, -6], "look_at": [-0.8, 0.3, 0], "fov": 45, "resolution": [32, 32]},
    "materials": {"grey": {"diffuse": [0.5, 0.5, 0.5]}},
    "objects": [{"shape": "quad", "center": [0, 0, 0], "u": [%s, 0, 0], "v": [0, 0, %s], "material": "grey"},
                {"shape": "sphere", "center": [0, 1, 0], "radius": 1, "subdivisions": 3, "material": "grey"}],
    "lights": [{"type": "point", "position": [3, 5, -1], "intensity": [40, 40, 40]}]
  })", half, half);
  return load_scene_from_string(json, std::string("ground_") + half + ".json", ".");
}

// Issue 14, item 4: a huge ground plane under a small object renders like a
// small one. The view (the sphere, its shadow and the ground to 27 m) is the
// same for half-sizes 1e2, 1e7 and 1e9 m; the ground beyond 100 m adds under
// 1e-4 of the light. With the kernels before the fix, max |z| was 86.9 at
// 1e7 m (hit points interpolated from vertices 1e7 m away were ~1 m off, and
// about 1 in 7 shadow rays leaving the quad hit it again) and 1266 at 1e9 m
// (camera rays missed the quad); now both are about 3.6 (bound 4.3).
TEST(Extremes, HugeGroundPlaneKeepsTheShadow) {
  RenderOptions pt;
  pt.method = Method::PathTrace;
  pt.seed = render_seed(51);
  pt.spp_per_pass = 16;
  PassSet ref = render_passes(ground_and_sphere("1e2"), pt, 8, 32, 32);
  expect_finite(ref);
  for (const char* half : {"1e7", "1e9"}) {
    pt.seed = render_seed(51) + 1;  // independent of the reference
    PassSet big = render_passes(ground_and_sphere(half), pt, 8, 32, 32);
    expect_finite(big);
    BlockComparison c = compare_blocks(big, ref, 4);
    std::printf("ground half-size %s against 1e2: max|z| %.2f over %d blocks (bound %.2f), relMSE %.2e (noise %.2e), "
                "mean ratio %.4f\n  largest:%s\n",
                half, c.max_abs_z, c.blocks, z_bound(c.blocks), c.rel_mse, c.noise_rel_mse, c.mean_ratio,
                c.worst.c_str());
    EXPECT_LT(c.max_abs_z, z_bound(c.blocks)) << half;
    EXPECT_LT(c.rel_mse, 1.5 * c.noise_rel_mse + 3e-4) << half;
    EXPECT_NEAR(c.mean_ratio, 1.0, 0.02) << half;
  }
}

}  // namespace quasar::test
