// Spot and environment lights in every integrator, against analytic answers:
//
// - the white furnace: a convex diffuse object of albedo a inside a constant
//   environment of radiance L. A convex surface sees none of itself, so every
//   point receives irradiance pi L from the environment alone and reflects
//   a L (no interreflection: not L a / (1 - a), which is the answer inside a
//   closed emitting sphere). At a = 1 every pixel, object or background, is L.
//   A box, not the icosphere: the sphere's smooth normals lose some light
//   below the facets (path_walk.h's wrong-side test; not measured here), a
//   bias of shading normals, not of the lights;
// - a spot light over a Lambertian plane: L = kd / pi * I f(theta) cos / r^2;
// - the photons of a spot (on the device) into a black sensor sphere: the
//   flux per triangle is I times the falloff integrated over the triangle's
//   solid angle (quadrature here), in total the spot's power;
// - a concave scene under the environment (floor and box: interreflections,
//   environment photons in Ed and Eqc): the photon methods against the path
//   tracer, block z-tests.
// Each for the path tracer, the standard method and the quasi-specular method.
#include <cmath>

#include "render_harness.h"

namespace quasar::test {

namespace {

struct MethodCase {
  const char* name;
  Method method;
  int bdd;
  const char* split;  // the material's "split" member ("" none)
};

const MethodCase kCases[] = {
    {"pt", Method::PathTrace, 0, ""},
    {"standard bdd 0", Method::Standard, 0, ""},
    {"standard bdd 1", Method::Standard, 1, ""},
    {"qs bdd 0 (diffuse Fs)", Method::QuasiSpecular, 0, R"(, "split": {"diffuse": "Fs"})"},
};

RenderOptions options_for(const MethodCase& c, uint32_t seed, int spp) {
  RenderOptions o;
  o.method = c.method;
  o.bdd = c.bdd;
  o.photons = 20000;
  o.seed = render_seed(seed);
  o.spp_per_pass = spp;
  return o;
}

// The two-sided quantile of Student's t with nu degrees of freedom at
// tail probability alpha (both tails together): the density integrated by
// Simpson's rule from x outward, the quantile by bisection.
double t_quantile(double alpha, int nu) {
  const double c = std::exp(std::lgamma(0.5 * (nu + 1)) - std::lgamma(0.5 * nu)) / std::sqrt(nu * M_PI);
  auto tail = [&](double x) {
    const int n = 20000;
    const double h = 400.0 / n;
    double s = 0;
    for (int i = 0; i <= n; ++i) {
      double t = x + i * h, w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
      s += w * c * std::pow(1.0 + t * t / nu, -0.5 * (nu + 1));
    }
    return 2.0 * s * h / 3.0;
  };
  double lo = 0, hi = 100;
  for (int it = 0; it < 60; ++it) {
    double mid = 0.5 * (lo + hi);
    (tail(mid) > alpha ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Per-pixel z-tests of the mean image (channels averaged) against `want`
// (w*h*3), Bonferroni over the pixels at family level 1e-3 with the t
// quantile for the pass-to-pass variance estimate, and the image mean's
// ratio. The standard error is floored at 1e-6 of the expected value: a
// background pixel sees exactly L in every sample.
void expect_pixels(const PassSet& s, const std::vector<double>& want, const std::string& what) {
  expect_finite(s);
  const int passes = (int)s.passes.size(), pixels = s.w * s.h;
  double worst = 0, got_sum = 0, want_sum = 0;
  int failures = 0;
  const double bound = t_quantile(1e-3 / pixels, passes - 1);
  for (int k = 0; k < pixels; ++k) {
    auto avg = [&](const std::vector<double>& v) { return (v[3 * k] + v[3 * k + 1] + v[3 * k + 2]) / 3.0; };
    double m = 0, var = 0, w = avg(want);
    for (auto& p : s.passes) m += avg(p) / passes;
    for (auto& p : s.passes) var += (avg(p) - m) * (avg(p) - m);
    double se = std::max(std::sqrt(var / (passes - 1.0) / passes), std::max(1e-6 * std::fabs(w), 1e-12));
    double z = (m - w) / se;
    worst = std::max(worst, std::fabs(z));
    got_sum += m;
    want_sum += w;
    if (!(std::fabs(z) < bound) && failures++ < 5)
      ADD_FAILURE() << what << ": pixel " << k << " " << m << " vs " << w << ", z " << z;
  }
  // The image mean, a z-test of its own (a bias of the whole image that no pixel shows).
  std::vector<double> means;
  for (auto& p : s.passes) {
    double t = 0;
    for (double v : p) t += v / 3.0;
    means.push_back(t);
  }
  double mm = 0, mv = 0;
  for (double v : means) mm += v / passes;
  for (double v : means) mv += (v - mm) * (v - mm);
  double mse = std::max(std::sqrt(mv / (passes - 1.0) / passes), 1e-6 * want_sum);
  double mz = (mm - want_sum) / mse;
  std::printf("%-40s worst pixel |z| %.2f (bound %.2f), image mean ratio %.5f (z %.2f)\n", what.c_str(), worst,
              bound, got_sum / want_sum, mz);
  EXPECT_EQ(failures, 0) << what;
  EXPECT_LT(std::fabs(mz), t_quantile(1e-3, passes - 1)) << what << ": image mean " << mm << " vs " << want_sum;
}

}  // namespace

TEST(EnvironmentLight, WhiteFurnaceBox) {
  const double L[3] = {0.5, 1.0, 2.0};
  for (const MethodCase& c : kCases) {
    for (double a : {1.0, 0.5}) {
      // a = 1: a rotated box, three faces and background in view, every pixel L.
      // a = 0.5: the camera faces one side, which fills the view: 0.5 L.
      char json[2048];
      const char* camera = a == 1.0 ? R"("position": [1.6, 1.3, -2.2], "look_at": [0, 0, 0], "fov": 60)"
                                    : R"("position": [0, 0, -2.5], "look_at": [0, 0, 0], "fov": 40)";
      std::snprintf(json, sizeof json, R"({
        "camera": {%s, "resolution": [16, 16]},
        "materials": {"m": {"diffuse": [%g, %g, %g]%s}},
        "objects": [{"shape": "box", "min": [-1, -1, -1], "max": [1, 1, 1], "material": "m"}],
        "lights": [{"type": "environment", "radiance": [0.5, 1, 2]}]
      })", camera, a, a, a, c.split);
      Scene scene = load_scene_from_string(json, "furnace_env.json", ".");
      PassSet s = render_passes(scene, options_for(c, 21, 4), 32, 16, 16);
      std::vector<double> want(16 * 16 * 3);
      for (size_t k = 0; k < want.size(); ++k) want[k] = a * L[k % 3];
      char what[128];
      std::snprintf(what, sizeof what, "environment furnace a=%.1f %s", a, c.name);
      expect_pixels(s, want, what);
    }
  }
}

TEST(SpotLight, OverLambertianPlane) {
  const double kd = 0.6, I = 2.0;
  const vec3 pos = v3(0.3f, 0.5f, 0.2f), at = v3(0.1f, 0.0f, 0.1f);
  // The cone (cutoff 85 degrees) covers the whole view, so that every pixel
  // gets light: a pixel that the cone's edge crosses in a sliver may see no
  // lit sample in a whole render, and its zero variance makes a z-test
  // meaningless. (The zero beyond the cutoff is checked by the sensor sphere
  // below and by tests/cpu/test_lights.cpp.)
  const double cutoff = 85 * M_PI / 180, beam = 25 * M_PI / 180;
  const vec3 axis = vnormalize(vsub(at, pos));
  auto falloff = [&](double th) { return th >= cutoff ? 0.0 : th <= beam ? 1.0 : (cutoff - th) / (cutoff - beam); };
  // Camera at (0,2,0) looking along -y with up +z: right = (-1,0,0).
  double max_theta = 0;
  auto analytic = [&](double x, double y) {
    double th = std::tan(20.0 * M_PI / 180.0);
    double X = -x * th * 2.0, Z = y * th * 2.0;
    double lx = X - pos.x, ly = -pos.y, lz = Z - pos.z;
    double d = std::sqrt(lx * lx + ly * ly + lz * lz);
    double ca = (lx * axis.x + ly * axis.y + lz * axis.z) / d;
    double theta = std::acos(std::min(1.0, std::max(-1.0, ca)));
    max_theta = std::max(max_theta, theta);
    return kd / M_PI * I * falloff(theta) * pos.y / (d * d * d);
  };
  const int W = 32;
  std::vector<double> want(W * W * 3);
  for (int py = 0; py < W; ++py)
    for (int px = 0; px < W; ++px) {
      // The radiance over the pixel's footprint (16 x 16 points): the renderer jitters in the pixel.
      double v = 0;
      for (int j = 0; j < 16; ++j)
        for (int i = 0; i < 16; ++i)
          v += analytic(2.0 * (px + (i + 0.5) / 16) / W - 1.0, 1.0 - 2.0 * (py + (j + 0.5) / 16) / W) / 256.0;
      for (int ch = 0; ch < 3; ++ch) want[((size_t)py * W + px) * 3 + ch] = v;
    }
  ASSERT_LT(max_theta, cutoff - 0.05) << "the cone's edge is in view";
  ASSERT_GT(max_theta, beam + 0.3) << "the ramp is not in view";
  for (const MethodCase& c : kCases) {
    std::string json = R"({
      "camera": {"position": [0, 2, 0], "look_at": [0, 0, 0], "up": [0, 0, 1], "fov": 40, "resolution": [32, 32]},
      "materials": {"m": {"diffuse": [0.6, 0.6, 0.6])" + std::string(c.split) + R"(}},
      "objects": [{"shape": "quad", "center": [0, 0, 0], "u": [3, 0, 0], "v": [0, 0, -3], "material": "m"}],
      "lights": [{"type": "spot", "position": [0.3, 0.5, 0.2], "look_at": [0.1, 0, 0.1], "intensity": [2, 2, 2],
                  "cutoff_angle": 85, "beam_width": 25}]
    })";
    Scene scene = load_scene_from_string(json, "spot_plane.json", ".");
    PassSet s = render_passes(scene, options_for(c, 5, 2), 32, W, W);
    // Pixels outside the cone are exactly 0 (no light reaches them): the
    // floor on the standard error then demands exactly 0.
    expect_pixels(s, want, std::string("spot over a plane ") + c.name);
  }
}

// The photons of a spot light on the device: a black sensor sphere (radius 2,
// 1280 triangles) around the spot records, per triangle, the flux of the
// photons that hit it. Expected per triangle: I int_tri f dw (quadrature);
// its variance over N photons, I^2 Omega int_tri f^2 dw / N (uniform cone
// sampling, Omega its solid angle, each photon weighted by the falloff).
TEST(SpotLight, PhotonsIntoSensorSphere) {
  const char* json = R"({
    "camera": {"position": [0, 0, 0], "look_at": [0, 0, 1], "fov": 60, "resolution": [8, 8]},
    "materials": {"black": {"diffuse": [0, 0, 0]}},
    "objects": [{"shape": "sphere", "name": "dome", "center": [0, 0, 0], "radius": 2, "subdivisions": 3,
                 "material": "black", "sensor": true}],
    "lights": [{"type": "spot", "position": [0.3, -0.2, 0.1], "direction": [0.2, 1, 0.4], "intensity": [3, 3, 3],
                "cutoff_angle": 35, "beam_width": 10}]
  })";
  Scene scene = load_scene_from_string(json, "spot_dome.json", ".");
  ASSERT_EQ(scene.sensors.size(), 1u);
  RenderOptions o;
  o.method = Method::Standard;
  o.photons = 200000;
  o.seed = render_seed(41);
  Renderer r(scene, test_context(), o);
  const int passes = 2;
  for (int k = 0; k < passes; ++k) r.run_pass(k, k + 1 < passes ? k + 1 : -1);  // the next announced (photon pipeline)
  auto rows = r.illuminance()->rows(0);
  const double I = 3.0, c = 35 * M_PI / 180, b = 10 * M_PI / 180;
  const vec3 P = v3(0.3f, -0.2f, 0.1f), axis = vnormalize(v3(0.2f, 1.0f, 0.4f));
  const double omega = 2 * M_PI * (1 - std::cos(c));
  const double N = double(o.photons) * passes;
  auto falloff = [&](vec3 w) {
    double th = std::atan2((double)vlen(vcross(axis, w)), (double)vdot(axis, w));
    return th >= c ? 0.0 : th <= b ? 1.0 : (c - th) / (c - b);
  };
  double total = 0, want_total = 0, var_total = 0, worst = 0;
  int tested = 0;
  for (auto& row : rows) {
    int t = scene.sensors[0].first_prim + row.triangle;
    const float* q = &scene.tri_pos[(size_t)t * 9];
    vec3 p0 = v3a(q), e1 = vsub(v3a(q + 3), p0), e2 = vsub(v3a(q + 6), p0);
    vec3 n = vcross(e1, e2);
    double area = 0.5 * vlen(n);
    n = vnormalize(n);
    // Midpoint rule on 48 x 48 x 2 sub-triangles: int f dw = int f |cos| / d^2 dA.
    const int m = 48;
    double f1 = 0, f2 = 0;
    for (int i = 0; i < m; ++i)
      for (int j = 0; i + j < m; ++j)
        for (int up = 0; up < (i + j + 1 < m ? 2 : 1); ++up) {
          double u = (i + (up ? 2.0 : 1.0) / 3.0) / m, v = (j + (up ? 2.0 : 1.0) / 3.0) / m;
          vec3 x = vadd(p0, vadd(vscale(e1, float(u)), vscale(e2, float(v))));
          vec3 d = vsub(x, P);
          double d2 = vlen2(d);
          vec3 w = vscale(d, float(1.0 / std::sqrt(d2)));
          double dw = std::fabs((double)vdot(w, n)) / d2 * (area / (m * m));
          double f = falloff(w);
          f1 += f * dw;
          f2 += f * f * dw;
        }
    double want = I * f1 / row.area, sd = std::sqrt(I * I * omega * f2 / N) / row.area;
    total += row.e[1] * row.area;
    want_total += I * f1;
    var_total += I * I * omega * f2 / N;
    if (want <= 0.0) {
      EXPECT_EQ(row.e[1], 0.0) << "triangle " << row.triangle << " is outside the cone";
      continue;
    }
    if (sd > 0.1 * want) continue;  // a sliver of the cone's edge: too few photons for a z-test
    ++tested;
    double z = (row.e[1] - want) / sd;
    worst = std::max(worst, std::fabs(z));
    EXPECT_LT(std::fabs(z), z_bound(200)) << "triangle " << row.triangle << ": " << row.e[1] << " vs " << want;
  }
  // The spot's power, I 2 pi int_0^c f(theta) sin(theta) dtheta (Simpson).
  double power = 0;
  {
    const int n = 20000;
    const double h = c / n;
    for (int i = 0; i <= n; ++i) {
      double t = i * h, w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
      power += w * (t <= b ? 1.0 : (c - t) / (c - b)) * std::sin(t);
    }
    power *= I * 2 * M_PI * h / 3.0;
  }
  std::printf("spot photons into a sensor sphere: %d triangles z-tested, worst |z| %.2f; flux %.5f +- %.5f, "
              "expected %.5f (quadrature over the triangles %.5f)\n",
              tested, worst, total, std::sqrt(var_total), power, want_total);
  EXPECT_GT(tested, 20);
  EXPECT_LT(std::fabs(total - power), 4.0 * std::sqrt(var_total));
  EXPECT_NEAR(want_total / power, 1.0, 1e-3) << "the triangle quadrature itself";
}

// A concave scene under the environment: a floor and a box on it
// (interreflection between them, environment photons in Ed; the box's lobe
// is declared Fs, so in the quasi-specular method they are in Eqc too). The
// photon methods against the path tracer, 8 x 8-pixel blocks. (A narrow lobe
// would make the photon methods' next-event estimation, uniform on the
// sphere and without MIS, too noisy for a test of seconds.)
TEST(EnvironmentLight, ConcaveSceneMatchesPathTracer) {
  const char* json = R"({
    "camera": {"position": [1.5, 1.6, -2.4], "look_at": [0, 0.2, 0], "fov": 45, "resolution": [32, 32]},
    "materials": {"floor": {"diffuse": [0.7, 0.7, 0.7]},
                  "box": {"diffuse": [0.6, 0.3, 0.2], "lobe": {"albedo": [0.1, 0.3, 0.1], "exponent": 20},
                          "split": {"lobe": "Fs"}}},
    "objects": [{"shape": "quad", "center": [0, 0, 0], "u": [1.5, 0, 0], "v": [0, 0, -1.5], "material": "floor"},
                {"shape": "box", "min": [-0.4, 0, -0.4], "max": [0.4, 0.8, 0.4], "material": "box",
                 "transform": {"rotate": [{"axis": [0, 1, 0], "deg": 25}]}}],
    "lights": [{"type": "environment", "radiance": [1, 1, 1]}]
  })";
  Scene scene = load_scene_from_string(json, "env_concave.json", ".");
  RenderOptions ref_opt;
  ref_opt.method = Method::PathTrace;
  ref_opt.seed = render_seed(61);
  ref_opt.spp_per_pass = 32;
  PassSet ref = render_passes(scene, ref_opt, 16, 32, 32, kReflected);
  expect_finite(ref);
  struct Case {
    const char* what;
    Method m;
    int bdd;
  } cases[] = {{"env concave standard bdd 0", Method::Standard, 0},
               {"env concave standard bdd 1", Method::Standard, 1},
               {"env concave qs bdd 0", Method::QuasiSpecular, 0},
               {"env concave qs bdd 1", Method::QuasiSpecular, 1}};
  for (const Case& c : cases) {
    RenderOptions o;
    o.method = c.m;
    o.bdd = c.bdd;
    o.photons = 100000;
    o.seed = render_seed(62);
    o.spp_per_pass = 4;
    o.radius = 0.02;
    PassSet s = render_passes(scene, o, 16, 32, 32, kReflected);
    expect_finite(s);
    BlockComparison cmp = compare_blocks(s, ref, 8);
    std::printf("%-30s relMSE %.2e (noise %.2e)  max|z| %.2f over %d blocks  mean ratio %.4f\n", c.what,
                cmp.rel_mse, cmp.noise_rel_mse, cmp.max_abs_z, cmp.blocks, cmp.mean_ratio);
    EXPECT_LT(cmp.max_abs_z, z_bound(cmp.blocks)) << c.what << cmp.worst;
    EXPECT_LT(cmp.rel_mse, 1.5 * cmp.noise_rel_mse + 3e-4) << c.what;
    EXPECT_NEAR(cmp.mean_ratio, 1.0, 0.02) << c.what;
  }
}

}  // namespace quasar::test
