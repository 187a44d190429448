// The reference path tracer against analytic answers: the white furnace and
// a point light over a Lambertian plane.
#include <cmath>

#include "render_harness.h"

namespace quasar::test {

// A closed sphere of albedo a whose inside emits Le: every point sees
// L = Le + a L, so L = Le / (1 - a) everywhere.
static Scene furnace_scene(double albedo, const std::string& method_extra = "") {
  char json[1024];
  std::snprintf(json, sizeof json, R"({
    "camera": {"position": [0, 0, 0], "look_at": [0, 0, 1], "fov": 90, "resolution": [16, 16]},
    "materials": {"grey": {"diffuse": [%g, %g, %g]}},
    "objects": [{"shape": "sphere", "center": [0, 0, 0], "radius": 1, "subdivisions": 3, "material": "grey",
                 "emission": {"radiance": [1, 1, 1], "two_sided": true}}]
  })", albedo, albedo, albedo);
  (void)method_extra;
  return load_scene_from_string(json, "furnace.json", ".");
}

TEST(PathTracer, WhiteFurnace) {
  for (double a : {0.5, 0.8}) {
    RenderOptions opt;
    opt.method = Method::PathTrace;
    opt.seed = render_seed(11);
    opt.spp_per_pass = 64;
    PassSet s = render_passes(furnace_scene(a), opt, 8, 16, 16);
    expect_finite(s);
    auto m = s.mean();
    double mean = 0;
    for (double v : m) mean += v / m.size();
    double expect = 1.0 / (1.0 - a);
    std::printf("furnace a=%.1f: L = %.5f, expected %.5f, error %.3f %%\n", a, mean, expect,
                100.0 * (mean / expect - 1.0));
    EXPECT_NEAR(mean / expect, 1.0, 0.01) << "albedo " << a;
  }
}

// A point light of intensity I at height hgt over the plane y = 0 of albedo
// kd: the plane's radiance is L(x) = kd/pi * I * hgt / d^3 (cos / d^2 with
// cos = hgt / d). The camera looks straight down from above the light's side.
TEST(PathTracer, PointLightOverPlane) {
  const double kd = 0.6, I = 2.0, hgt = 0.5;
  const char* json = R"({
    "camera": {"position": [0, 2, 0], "look_at": [0, 0, 0], "up": [0, 0, 1], "fov": 60, "resolution": [32, 32]},
    "materials": {"m": {"diffuse": [0.6, 0.6, 0.6]}},
    "objects": [{"shape": "quad", "center": [0, 0, 0], "u": [3, 0, 0], "v": [0, 0, -3], "material": "m"}],
    "lights": [{"type": "point", "position": [0.3, 0.5, 0.2], "intensity": [2, 2, 2]}]
  })";
  Scene scene = load_scene_from_string(json, "pointlight.json", ".");
  RenderOptions opt;
  opt.method = Method::PathTrace;
  opt.seed = render_seed(3);
  opt.spp_per_pass = 8;
  const int passes = 32, W = 32;
  PassSet s = render_passes(scene, opt, passes, W, W);
  expect_finite(s);
  auto m = s.mean();
  // The analytic radiance integrated over each pixel's footprint (16 x 16
  // sub-pixel points), since the renderer jitters within the pixel.
  auto analytic = [&](double x, double y) {
    double th = std::tan(30.0 * M_PI / 180.0);
    // Camera at (0,2,0) looking along -y with up +z: right = fwd x up = (-1,0,0).
    double X = -x * th * 2.0, Z = y * th * 2.0;
    double lx = X - 0.3, lz = Z - 0.2;
    double d = std::sqrt(lx * lx + hgt * hgt + lz * lz);
    return kd / M_PI * I * hgt / (d * d * d);
  };
  double worst_z = 0, sum_got = 0, sum_want = 0;
  for (int py = 0; py < W; ++py)
    for (int px = 0; px < W; ++px) {
      double want = 0;
      for (int j = 0; j < 16; ++j)
        for (int i = 0; i < 16; ++i)
          want += analytic(2.0 * (px + (i + 0.5) / 16) / W - 1.0, 1.0 - 2.0 * (py + (j + 0.5) / 16) / W) / 256.0;
      size_t k = ((size_t)py * W + px) * 3 + 1;
      double var = 0;
      for (auto& p : s.passes) var += (p[k] - m[k]) * (p[k] - m[k]);
      double se = std::sqrt(var / (passes - 1.0) / passes);
      double z = (m[k] - want) / std::max(se, 1e-12);
      worst_z = std::max(worst_z, std::fabs(z));
      sum_got += m[k];
      sum_want += want;
      // Bonferroni over 1024 pixels at family level 1e-3 with a t(31)
      // variance estimate: the two-sided quantile is about 5.8.
      EXPECT_LT(std::fabs(z), 5.8) << "pixel " << px << "," << py << ": " << m[k] << " vs " << want;
    }
  double ratio = sum_got / sum_want;
  std::printf("point light over a plane: worst |z| %.2f, image mean ratio %.5f\n", worst_z, ratio);
  // A bias test on the whole image: its noise is about 0.1 %.
  EXPECT_NEAR(ratio, 1.0, 0.005);
}

}  // namespace quasar::test
