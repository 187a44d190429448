// Participating media (method.md section 5) against analytic answers: the
// medium furnace.
#include <cmath>

#include "plate_scene.h"
#include "render_harness.h"

namespace quasar::test {

namespace {

// A closed sphere of albedo a, radius 1, whose inside emits Le = 1, holding a
// non-absorbing HG medium (sigma_s, g) inside an index-matched sphere of
// radius `mr` at `mc`. The isotropic uniform field L = Le / (1 - a) solves
// the transport equation in the medium (in-scattering equals out-scattering
// for any phase function) and at the walls (L = Le + a L), so every pixel
// sees it, whether the camera (at the origin) is inside the medium or not.
Scene medium_furnace(double albedo, double sigma_s, double g, double mr, const double mc[3]) {
  char json[2048];
  std::snprintf(json, sizeof json, R"({
    "camera": {"position": [0, 0, 0], "look_at": [0, 0, 1], "fov": 90, "resolution": [16, 16]},
    "materials": {"grey": {"diffuse": [%g, %g, %g]}, "boundary": {"index_matched": true}},
    "objects": [{"shape": "sphere", "center": [0, 0, 0], "radius": 1, "subdivisions": 3, "material": "grey",
                 "emission": {"radiance": [1, 1, 1], "two_sided": true}},
                {"shape": "sphere", "center": [%g, %g, %g], "radius": %g, "subdivisions": 3,
                 "material": "boundary", "medium": {"sigma_s": [%g, %g, %g], "g": %g}}]
  })", albedo, albedo, albedo, mc[0], mc[1], mc[2], mr, sigma_s, sigma_s, sigma_s, g);
  return load_scene_from_string(json, "medium_furnace.json", ".");
}

double furnace_mean(const Scene& scene, uint32_t seed) {
  RenderOptions opt;
  opt.method = Method::PathTrace;
  opt.seed = render_seed(seed);
  opt.spp_per_pass = 64;
  PassSet s = render_passes(scene, opt, 8, 16, 16);
  expect_finite(s);
  auto m = s.mean();
  double mean = 0;
  for (double v : m) mean += v / m.size();
  return mean;
}

}  // namespace

TEST(Media, FurnaceCameraInsideMedium) {
  const double centre[3] = {0, 0, 0};
  for (double g : {0.0, 0.9}) {
    Scene scene = medium_furnace(0.5, 2.0, g, 0.9, centre);
    ASSERT_EQ(scene.media.size(), 1u);
    EXPECT_TRUE(scene.features & FEAT_MEDIA);
    double mean = furnace_mean(scene, 21), expect = 2.0;
    std::printf("medium furnace (camera inside), g = %.1f: L = %.5f, expected %.5f, error %.3f %%\n", g, mean,
                expect, 100.0 * (mean / expect - 1.0));
    EXPECT_NEAR(mean / expect, 1.0, 0.01) << "g " << g;
  }
}

TEST(Media, FurnaceCameraOutsideMedium) {
  const double centre[3] = {0, 0, 0.5};
  for (double g : {0.0, 0.9}) {
    Scene scene = medium_furnace(0.5, 4.0, g, 0.45, centre);
    double mean = furnace_mean(scene, 22), expect = 2.0;
    std::printf("medium furnace (camera outside), g = %.1f: L = %.5f, expected %.5f, error %.3f %%\n", g, mean,
                expect, 100.0 * (mean / expect - 1.0));
    EXPECT_NEAR(mean / expect, 1.0, 0.01) << "g " << g;
  }
}

}  // namespace quasar::test

namespace quasar::test {

// Beer-Lambert through a chromatic absorbing box (sigma_s = 0) in front of a
// large emitter: the camera sees Le exp(-sigma_a l) per channel, l the path
// length in the box (1 or 0.75 along the axis; the 2-degree field of view
// lengthens it by < 2e-4). Tests the spectral free-flight weights, the
// boundary crossings and the camera's medium (inside the box in one case).
TEST(Media, AbsorbingBoxTransmittance) {
  const double sigma_a[3] = {0.5, 1.0, 2.0};
  for (double cam_z : {-1.0, 0.25}) {
    char json[2048];
    std::snprintf(json, sizeof json, R"({
      "camera": {"position": [0, 0, %g], "look_at": [0, 0, 3], "fov": 2, "resolution": [16, 16]},
      "materials": {"black": {}, "boundary": {"index_matched": true}},
      "objects": [{"shape": "quad", "center": [0, 0, 3], "u": [0, 5, 0], "v": [5, 0, 0], "material": "black",
                   "emission": {"radiance": [1, 1, 1]}},
                  {"shape": "box", "min": [-1, -1, 0], "max": [1, 1, 1], "material": "boundary",
                   "medium": {"sigma_s": [0, 0, 0], "sigma_a": [%g, %g, %g]}}]
    })", cam_z, sigma_a[0], sigma_a[1], sigma_a[2]);
    Scene scene = load_scene_from_string(json, "absorbing_box.json", ".");
    RenderOptions opt;
    opt.method = Method::PathTrace;
    opt.seed = render_seed(23);
    opt.spp_per_pass = 64;
    const int passes = 16;
    PassSet s = render_passes(scene, opt, passes, 16, 16);
    expect_finite(s);
    double len = cam_z < 0 ? 1.0 : 0.75;
    for (int c = 0; c < 3; ++c) {
      std::vector<double> per_pass;
      for (auto& p : s.passes) {
        double m = 0;
        for (size_t i = c; i < p.size(); i += 3) m += p[i] * 3.0 / p.size();
        per_pass.push_back(m);
      }
      double mean = 0, var = 0;
      for (double v : per_pass) mean += v / passes;
      for (double v : per_pass) var += (v - mean) * (v - mean) / ((passes - 1.0) * passes);
      double want = std::exp(-sigma_a[c] * len), z = (mean - want) / std::sqrt(std::max(var, 1e-30));
      std::printf("absorbing box, camera z %.2f, channel %d: %.5f vs %.5f (z %.2f)\n", cam_z, c, mean, want, z);
      // Six simultaneous tests at family level 1e-3 (t(15) quantile ~ 5).
      EXPECT_LT(std::fabs(z), 5.0) << "camera z " << cam_z << " channel " << c;
      EXPECT_NEAR(mean / want, 1.0, 0.01) << "camera z " << cam_z << " channel " << c;
    }
  }
}

}  // namespace quasar::test

namespace quasar::test {

namespace {

// A diffuse floor under a small downward lamp, with a slab of scattering
// medium (index-matched, optical thickness 1.2 across, g = 0.5) between them:
// light reaches the floor directly, through the slab, and scattered in it.
// `boundary`: the slab's material (JSON), index-matched unless given.
Scene slab_scene(const char* phase, const char* boundary = R"({"index_matched": true})") {
  char json[2048];
  std::snprintf(json, sizeof json, R"({
    "camera": {"position": [0, 0.9, -1.5], "look_at": [0, 0.25, 0], "fov": 45, "resolution": [32, 32]},
    "materials": {"white": {"diffuse": [0.6, 0.6, 0.6]}, "black": {}, "boundary": %s},
    "objects": [{"shape": "quad", "center": [0, 0, 0], "u": [1, 0, 0], "v": [0, 0, -1], "material": "white"},
                {"shape": "quad", "center": [0, 1.2, 0], "u": [0.2, 0, 0], "v": [0, 0, 0.2], "material": "black",
                 "emission": {"radiance": [20, 20, 20]}},
                {"shape": "box", "min": [-0.5, 0.15, -0.5], "max": [0.5, 0.55, 0.5], "material": "boundary",
                 "medium": {"sigma_s": [3, 3, 3], "sigma_a": [0.3, 0.6, 1.2], "g": 0.5, "phase": "%s"}}]
  })", boundary, phase);
  return load_scene_from_string(json, "slab.json", ".");
}

const PassSet& slab_reference() {
  static PassSet ref = [] {
    RenderOptions opt;
    opt.method = Method::PathTrace;
    opt.seed = render_seed(1000);
    opt.spp_per_pass = 256;
    PassSet s = render_passes(slab_scene("diffuse"), opt, 16, 32, 32, kReflected);
    expect_finite(s);
    return s;
  }();
  return ref;
}

// `got` against the path-traced `ref` in 4 x 4 blocks: z-test, relMSE within
// its noise expectation, and the mean within `mean_tol`.
void expect_matches_reference(const PassSet& got, const PassSet& ref, double mean_tol, const char* what) {
  expect_finite(got);
  BlockComparison c = compare_blocks(got, ref, 4);
  std::printf("%-30s relMSE %.2e (noise %.2e)  max|z| %.2f over %d blocks  mean ratio %.4f\n  largest:%s\n", what,
              c.rel_mse, c.noise_rel_mse, c.max_abs_z, c.blocks, c.mean_ratio, c.worst.c_str());
  EXPECT_LT(c.max_abs_z, z_bound(c.blocks)) << what;
  EXPECT_LT(c.rel_mse, 1.5 * c.noise_rel_mse + 3e-4) << what;
  EXPECT_NEAR(c.mean_ratio, 1.0, mean_tol) << what;
}

void expect_slab_matches(const PassSet& got, const char* what) {
  expect_matches_reference(got, slab_reference(), 0.02, what);
}

RenderOptions slab_photon_options(Method m, int bdd) {
  RenderOptions o;
  o.method = m;
  o.bdd = bdd;
  o.photons = 200000;
  o.seed = render_seed(77);
  o.spp_per_pass = 16;
  // Small against the slab (0.4 thick): the gather ball's overlap with the
  // outside of the slab near its faces, a bias ~ r / thickness, stays small.
  o.radius = 0.006;
  return o;
}

}  // namespace

// The slab bounded by rough glass (GGX alpha 0.3: Fd) instead of an
// index-matched boundary: camera paths, shadow rays (next-event estimation
// from the floor and from inside the medium stops at the glass: light enters
// only by sampled refraction, photons and the sampled ray's MIS share) and
// photons refract through a rough interface into and out of the medium.
TEST(Media, RoughGlassBoundingAMediumMatchesPathTracer) {
  Scene scene = slab_scene("diffuse", R"({"dielectric": {"ior": 1.5, "alpha": 0.3}})");
  RenderOptions pt;
  pt.method = Method::PathTrace;
  pt.seed = render_seed(1000);
  pt.spp_per_pass = 256;
  const PassSet ref = render_passes(scene, pt, 16, 32, 32, kReflected);
  expect_finite(ref);
  expect_matches_reference(render_passes(scene, slab_photon_options(Method::Standard, 1), 16, 32, 32, kReflected),
                           ref, 0.02, "rough-glass slab standard bdd 1");
  expect_matches_reference(
      render_passes(scene, slab_photon_options(Method::QuasiSpecular, 2), 16, 32, 32, kReflected), ref, 0.02,
      "rough-glass slab qs bdd 2");
}

// The standard method treats volume scattering as truly diffuse; BDD 0 ends
// camera paths at their first volume or surface vertex, BDD 1 one later.
TEST(Media, StandardMethodSlabMatchesPathTracer) {
  Scene scene = slab_scene("diffuse");
  for (int bdd : {0, 1}) {
    PassSet s = render_passes(scene, slab_photon_options(Method::Standard, bdd), 16, 32, 32, kReflected);
    std::string what = "slab standard bdd " + std::to_string(bdd);
    expect_slab_matches(s, what.c_str());
  }
}

// A quasi-specular medium: volume scattering does not spend BDD, photons
// scattered in it carry Eqc; both variants (main: only the first volume
// vertex gathers; alt: E0 at every volume vertex).
TEST(Media, QuasiSpecularMediumSlabMatchesPathTracer) {
  Scene scene = slab_scene("quasi_specular");
  for (Variant v : {Variant::Main, Variant::Alt})
    for (int bdd : {0, 1}) {
      RenderOptions o = slab_photon_options(Method::QuasiSpecular, bdd);
      o.variant = v;
      PassSet s = render_passes(scene, o, 16, 32, 32, kReflected);
      std::string what = std::string("slab qs ") + (v == Variant::Main ? "main" : "alt") + " bdd " +
                         std::to_string(bdd);
      expect_slab_matches(s, what.c_str());
    }
}

}  // namespace quasar::test

namespace quasar::test {

namespace {

// The plate of figure 2 (plate_scene.h), seen from closer so the plate fills
// most of a small image, with a larger lamp than the scene's.
Scene plate_scene() {
  return plate_test_scene(
      R"({"position": [0, 0.09, -0.07], "look_at": [0, 0, 0.005], "fov": 40, "resolution": [24, 16]})",
      R"({"shape": "sphere", "center": [0.03, 0.12, 0.05], "radius": 0.06, "subdivisions": 3, "material": "lamp",
          "emission": {"radiance": [2, 2, 2]}})",
      "plate_small.json");
}

const PassSet& plate_reference() {
  static PassSet ref = [] {
    RenderOptions opt;
    opt.method = Method::PathTrace;
    opt.seed = render_seed(4000);
    opt.spp_per_pass = 128;
    PassSet s = render_passes(plate_scene(), opt, 16, 24, 16, kReflected);
    expect_finite(s);
    return s;
  }();
  return ref;
}

RenderOptions plate_photon_options(Method m) {
  RenderOptions o;
  o.method = m;
  o.bdd = 1;  // figure 2's setting
  o.photons = 100000;
  o.seed = render_seed(88);
  o.spp_per_pass = 8;
  // 0.5 mm: well below the plate's thickness (3 mm) and the transport mean
  // free path (1.3 mm), where the radiance in the plate varies; the part of
  // the ball above the plate's top face is corrected for (volume_gather.h).
  // At 1 mm, on untruncated transport, the quasi-specular medium reads 2.1 %
  // dark against a 60 s path-traced reference of this scene (the bias
  // indicator, render/error_budget.h, said -3.7 %), the standard method 1.0 %
  // (indicator -1.7 %); at 0.5 mm the quasi-specular medium reads 0.997
  // (indicator -0.2 %). Until paths were uncapped both the reference and the
  // estimators lost ~10 % here at max_depth 256, which hid this bias.
  o.radius = 0.0005;
  return o;
}

void expect_plate_matches(const PassSet& got, const char* what) {
  expect_matches_reference(got, plate_reference(), 0.03, what);
}

}  // namespace

// Issue 6: the standard volume method and the quasi-specular medium, both at
// BDD 1 as in figure 2, converge to the path-traced plate.
TEST(Media, PlateStandardAndQuasiSpecularMatchPathTracer) {
  Scene scene = plate_scene();
  PassSet s = render_passes(scene, plate_photon_options(Method::Standard), 16, 24, 16, kReflected);
  expect_plate_matches(s, "plate standard bdd 1");
  RenderOptions q = plate_photon_options(Method::QuasiSpecular);
  q.variant = Variant::Main;
  s = render_passes(scene, q, 16, 24, 16, kReflected);
  expect_plate_matches(s, "plate qs medium main bdd 1");
}

}  // namespace quasar::test
