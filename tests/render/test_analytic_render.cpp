// Exact spheres (FEAT_ANALYTIC) in whole renders: a room lit by a sphere lamp
// of exact geometry (one primitive, cone-sampled, photons uniform by area)
// against the same room lit by the icosphere lamp of level 6 (81 920
// triangles), for the path tracer, the standard method and the quasi-specular
// method; the balls in the room are exact spheres in both (a diffuse one and a
// mirror). Block z-tests on the device.
//
// The icosphere is inscribed in the sphere: its area A_ico is below 4 pi r^2
// (by 3.3e-5 at level 6), and a lamp of radiance L emits pi A L, so with equal
// radiance the icosphere would be dimmer by that share, a bias. The icosphere
// lamp's radiance is scaled by 4 pi r^2 / A_ico (A_ico from the loaded
// triangles), which makes the two lamps' powers equal; what remains is the
// difference of their shapes seen from the room, below 1e-4 of the light
// (the facets' largest distance from the sphere is 2e-5 r), far below the
// noise of these renders.
#include <cmath>
#include <cstdio>

#include "render_harness.h"

namespace quasar::test {

namespace {

std::string room(const std::string& lamp, const char* split) {
  return R"({
    "camera": {"position": [0, 1.0, -2.6], "look_at": [0, 0.45, 0], "fov": 40, "resolution": [32, 32]},
    "materials": {"white": {"diffuse": [0.7, 0.7, 0.7])" + std::string(split) + R"(},
                  "red": {"diffuse": [0.7, 0.2, 0.15]},
                  "mirror": {"mirror": [0.9, 0.9, 0.9]},
                  "lamp": {}},
    "objects": [
      {"shape": "quad", "center": [0, 0, 0], "u": [1.2, 0, 0], "v": [0, 0, -1.2], "material": "white"},
      {"shape": "quad", "center": [0, 1.2, 1.2], "u": [1.2, 0, 0], "v": [0, 1.2, 0], "material": "white"},
      {"shape": "quad", "center": [-1.2, 1.2, 0], "u": [0, 0, 1.2], "v": [0, 1.2, 0], "material": "red"},
      {"shape": "sphere", "exact": true, "center": [-0.35, 0.3, 0.2], "radius": 0.3, "material": "white"},
      {"shape": "sphere", "exact": true, "center": [0.45, 0.25, -0.1], "radius": 0.25, "material": "mirror"},
      )" + lamp + R"(
    ]
  })";
}

struct MethodCase {
  const char* name;
  Method method;
  int bdd;
  const char* split;
};

const MethodCase kCases[] = {
    {"pt", Method::PathTrace, 0, ""},
    {"standard bdd 0", Method::Standard, 0, ""},
    {"qs bdd 0 (diffuse Fs)", Method::QuasiSpecular, 0, R"(, "split": {"diffuse": "Fs"})"},
};

}  // namespace

TEST(AnalyticRender, ExactLampMatchesIcosphereLamp) {
  const double r = 0.12;
  const char* at = R"("center": [0.2, 1.55, -0.3], "radius": 0.12)";
  // The icosphere's area, from the triangles the loader makes.
  Scene probe = load_scene_from_string(
      room(std::string(R"({"shape": "sphere", )") + at + R"(, "subdivisions": 6, "material": "lamp",
                         "emission": {"radiance": [8, 8, 8]}})",
           ""),
      "lamp_probe.json", ".");
  ASSERT_EQ(probe.lights.size(), 1u);
  const double a_ico = probe.lights[0].area, a_exact = 4.0 * M_PI * r * r;
  const double scale = a_exact / a_ico;
  std::printf("icosphere level 6: area %.7g, exact %.7g: ratio %.6f (radiance scaled by %.6f)\n", a_ico, a_exact,
              a_ico / a_exact, scale);
  ASSERT_GT(scale, 1.0);
  ASSERT_LT(scale, 1.001);
  char ico_rad[64];
  std::snprintf(ico_rad, sizeof ico_rad, "%.9g", 8.0 * scale);
  const std::string exact_lamp = std::string(R"({"shape": "sphere", "exact": true, )") + at +
                                 R"(, "material": "lamp", "emission": {"radiance": [8, 8, 8]}})";
  const std::string ico_lamp = std::string(R"({"shape": "sphere", )") + at + R"(, "subdivisions": 6, "material": "lamp",
                                "emission": {"radiance": [)" + ico_rad + ", " + ico_rad + ", " + ico_rad + "]}}";
  for (const MethodCase& c : kCases) {
    Scene exact = load_scene_from_string(room(exact_lamp, c.split), "lamp_exact.json", ".");
    Scene ico = load_scene_from_string(room(ico_lamp, c.split), "lamp_ico.json", ".");
    ASSERT_TRUE(exact.features & FEAT_ANALYTIC);
    ASSERT_EQ(exact.lights[0].kind, LIGHT_SPHERE);
    ASSERT_EQ(ico.lights[0].kind, LIGHT_AREA);
    RenderOptions o;
    o.method = c.method;
    o.bdd = c.bdd;
    o.photons = 20000;
    o.spp_per_pass = 2;
    o.radius = 0.05;
    o.seed = render_seed(171);
    std::vector<PassSet> la, lb;
    PassSet a = render_passes(exact, o, 24, 32, 32, kReflected, &la);
    o.seed = render_seed(172);
    PassSet b = render_passes(ico, o, 24, 32, 32, kReflected, &lb);
    std::printf("  layer means exact / icosphere:");
    for (int l = 1; l < LAYER_SUMMED; ++l) {
      double sa = 0, sb = 0;
      for (double v : la[l].mean()) sa += v;
      for (double v : lb[l].mean()) sb += v;
      std::printf(" [%d] %.4g / %.4g", l, sa, sb);
    }
    std::printf("\n");
    expect_finite(a);
    expect_finite(b);
    BlockComparison cmp = compare_blocks(a, b, 4);
    std::printf("exact vs icosphere lamp, %-22s max|z| %.2f over %d blocks (bound %.2f), mean ratio %.4f, relMSE %.2e "
                "(noise %.2e)\n",
                c.name, cmp.max_abs_z, cmp.blocks, z_bound(cmp.blocks), cmp.mean_ratio, cmp.rel_mse, cmp.noise_rel_mse);
    EXPECT_GT(cmp.blocks, 40);
    EXPECT_LT(cmp.max_abs_z, z_bound(cmp.blocks)) << c.name << cmp.worst;
    EXPECT_LT(cmp.rel_mse, 1.5 * cmp.noise_rel_mse + 1e-4) << c.name;
  }
}

}  // namespace quasar::test
