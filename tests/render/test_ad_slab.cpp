// Plane-parallel Henyey-Greenstein slabs against Prahl's adding-doubling
// table (issue 13, item 6): tests/data/ad_slab.csv, a copy of
// ../shared/data/ad_slab.csv (its header says what every column means).
// Lengths are in mean free paths: sigma_t = 1, sigma_s = a, sigma_a = 1 - a,
// the slab is y in [0, b]. n = 1 is an index-matched boundary, otherwise the
// slab box is a smooth dielectric of index n with the medium inside (as in
// scenes/plate_hg.json); the table's slab has the same boundary on both faces
// and vacuum on both sides.
//
// Photon side (the method of tests/render/test_slab.cpp): two transparent
// sensor quads, 56 x 56 mfp, 0.05 above and below the centre of an 80 x 80 mfp
// slab, record the photons crossing them by side. The flux crossing the upper
// one upward over the flux crossing it downward is the reflectance, the flux
// crossing the lower one downward over the same incident flux is the
// transmittance, by translation invariance, up to what the finite slab loses
// through its sides (12 mfp of margin; test_slab.cpp measured that margin).
//   - Collimated incidence at theta: the directional light, travelling along
//     (sin theta, -cos theta, 0), irradiance 1 across the beam, so cos theta
//     on the sensor. UR1 counts all the light going up: for n != 1 that
//     includes the specular reflection off the top face, which crosses the
//     upper sensor upward like the scattered light and is recorded with it
//     on its back side. UT1 counts the unscattered beam too.
//   - Diffuse incidence (URU, UTU): a black quad as wide as the slab, 0.2 mfp
//     above its top face, emitting radiance 1/pi downward (one-sided
//     Lambertian), so irradiance 1 from a uniform radiance. It misses the
//     hemisphere's directions beyond its edges, a cosine-weighted fraction of
//     h^2 / (4 d^2) per edge at distance d from the edge and height h; averaged
//     over the sensor that is < 1e-4 in all (h = 0.15, d >= 12), and the
//     ratio to the measured incident flux cancels it to first order. The
//     reflected light goes up to the black emitter and is absorbed there, as
//     the table's slab has nothing above it.
// Each pass is an independent estimate; a ratio of means gets its standard
// error from the per-pass residuals (delta method), each reading is z-tested
// against the table.
//
// Camera side (reciprocity): the slab (half-width 30 mfp) lies 0.05 above a
// black floor inside a closed box whose walls and ceiling, above the plane of
// the slab's top face, emit radiance Le = 1 inward and reflect nothing; the
// strips of wall below that plane and the floor are black. A point x on the
// top face then receives L = 1 from every direction of its upper hemisphere
// (the walls above its plane fill it, up to the horizon) and nothing from
// below (the floor is black and emits nothing, and the slab's own bottom face
// sees only the floor). The radiance leaving x toward the camera, along wo at
// theta from the normal, is
//   L(wo) = int_{H+} f(wi -> wo) * 1 * cos(theta_i) dwi ,
// f the slab's BRDF: its BSSRDF integrated over the entry points, specular
// Fresnel reflection included as a delta term. Light reflected by the slab
// goes to the black walls and never comes back, so L = 1 exactly is the
// incident field, not an approximation. The slab in vacuum is reciprocal,
// f(wi -> wo) = f(wo -> wi) (both directions in vacuum, no radiance scaling
// between them), so
//   L(wo) = int_{H+} f(wo -> wi) cos(theta_i) dwi = rho(wo) ,
// the fraction of a collimated beam arriving along -wo that leaves through the
// upper face: UR1(theta), specular part included. Transmitted light (down)
// reaches the black floor and does not come back, as the table's slab has
// nothing below it. The finite slab differs only by what enters through its
// side faces or more than 30 mfp away, which the centre cannot see. The
// camera looks at the centre from 10 mfp away along wo with a 1-degree field
// of view (the view angle varies by +-0.5 degrees over the image: a
// second-order change, < 1e-5 here), so every pixel reads UR1(theta). The
// path tracer (Method::PathTrace) renders it; pass means are independent.
//
// Bounds, set before any result was seen and not to be loosened: |z| < 4 for
// every value, with at least 30 passes (|t_29| > 4 has probability 4e-4). The
// standard errors must also be small enough to mean something (stated per
// test). Seeds fixed; QUASAR_TEST_SEED overrides. Paths are uncapped
// (the default, kernels/shared/path_depth.h), as the table's transport is.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "render_harness.h"

namespace quasar::test {

namespace {

constexpr double kPi = 3.14159265358979323846;

// One row of the adding-doubling table.
struct AdRow {
  double a, b, g, n, theta_deg;
  double ur1, ut1, uru, utu;
};

AdRow ad_row(double a, double b, double g, double n, double theta_deg) {
  const std::string path = std::string(QUASAR_SOURCE_DIR) + "/tests/data/ad_slab.csv";
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path << ": cannot read";
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 'a') continue;  // comments, header
    std::istringstream ss(line);
    AdRow r{};
    double* f[] = {&r.a, &r.b, &r.g, &r.n, &r.theta_deg, &r.ur1, &r.ut1, &r.uru, &r.utu};
    bool ok = true;
    for (double* v : f) {
      std::string cell;
      ok = ok && std::getline(ss, cell, ',');
      if (ok) *v = std::stod(cell);
    }
    EXPECT_TRUE(ok) << path << ": bad row " << line;
    auto same = [](double x, double y) { return std::fabs(x - y) < 1e-9; };
    if (ok && same(r.a, a) && same(r.b, b) && same(r.g, g) && same(r.n, n) && same(r.theta_deg, theta_deg)) return r;
  }
  ADD_FAILURE() << path << ": no row a " << a << " b " << b << " g " << g << " n " << n << " theta " << theta_deg;
  return AdRow{a, b, g, n, theta_deg, NAN, NAN, NAN, NAN};
}

std::string boundary_material(double n) {
  if (n == 1.0) return R"({"index_matched": true})";
  char m[64];
  std::snprintf(m, sizeof m, R"({"dielectric": {"ior": %g}})", n);
  return m;
}

std::string medium_json(const AdRow& r) {
  char m[160];
  std::snprintf(m, sizeof m, R"({"sigma_s": [%g, %g, %g], "sigma_a": [%g, %g, %g], "g": %g})", r.a, r.a, r.a,
                1.0 - r.a, 1.0 - r.a, 1.0 - r.a, r.g);
  return m;
}

// ---- Photon side --------------------------------------------------------------

constexpr double kSlabHalf = 40.0, kSensorHalf = 28.0;

// The slab of row r with the two sensors; `diffuse` selects the emitting
// quad instead of the directional light at r.theta_deg.
Scene photon_slab(const AdRow& r, bool diffuse) {
  const double b = r.b, w = kSlabHalf, s = kSensorHalf;
  const double th = r.theta_deg * kPi / 180.0;
  char light[512];
  if (diffuse)
    std::snprintf(light, sizeof light, R"(,
      {"name": "sky", "shape": "quad", "center": [0, %g, 0], "u": [%g, 0, 0], "v": [0, 0, %g], "material": "black",
       "emission": {"radiance": [%.9g, %.9g, %.9g]}}], "lights": [)",
                  b + 0.2, w, w, 1.0 / kPi, 1.0 / kPi, 1.0 / kPi);
  else
    std::snprintf(light, sizeof light, R"(], "lights": [{"type": "directional", "direction": [%.9g, %.9g, 0], "irradiance": [1, 1, 1]})",
                  std::sin(th), -std::cos(th));
  std::string json = R"({
    "camera": {"position": [0, 60, -60], "look_at": [0, 1, 0], "fov": 40, "resolution": [4, 4]},
    "materials": {"boundary": )" + boundary_material(r.n) + R"(, "black": {}},
    "objects": [)";
  char objs[1536];
  std::snprintf(objs, sizeof objs, R"(
      {"name": "slab", "shape": "box", "min": [%g, 0, %g], "max": [%g, %g, %g], "material": "boundary",
       "medium": %s},
      {"name": "above", "shape": "quad", "center": [0, %g, 0], "u": [%g, 0, 0], "v": [0, 0, %g],
       "sensor": {"transparent": true}},
      {"name": "below", "shape": "quad", "center": [0, -0.05, 0], "u": [%g, 0, 0], "v": [0, 0, %g],
       "sensor": {"transparent": true}})",
                -w, -w, w, b, w, medium_json(r).c_str(), b + 0.05, s, -s, s, -s);
  json += objs;
  json += light;
  json += "]}";
  return load_scene_from_string(json, "ad_slab_photons.json", ".");
}

// Per-pass luminance-weighted flux densities crossing the sensors (W/m^2):
// down and up through the upper sensor, down through the lower one.
struct Crossings {
  std::vector<double> down_above, up_above, down_below, up_below;
  double seconds = 0;
};

Crossings trace_slab(const Scene& scene, long long photons, int passes, uint32_t seed) {
  RenderOptions o;
  o.method = Method::Standard;
  o.bdd = 0;
  o.photons = photons;
  o.spp_per_pass = 1;
  o.seed = render_seed(seed);
  auto t0 = std::chrono::steady_clock::now();
  Renderer r(scene, test_context(), o);
  const IlluminanceMaps* im = r.illuminance();
  Crossings c;
  EXPECT_NE(im, nullptr);
  if (!im) return c;
  // The maps keep means over passes; a pass's own value is k m_k - (k-1) m_(k-1).
  double prev[4] = {0, 0, 0, 0};
  for (int k = 1; k <= passes; ++k) {
    r.run_pass();
    // Both sensors face up: light going down arrives on the front, going up on the back.
    double now[4] = {im->mean_luminance(0, IlluminanceMaps::kFront) * k,
                     im->mean_luminance(0, IlluminanceMaps::kBack) * k,
                     im->mean_luminance(1, IlluminanceMaps::kFront) * k,
                     im->mean_luminance(1, IlluminanceMaps::kBack) * k};
    c.down_above.push_back(now[0] - prev[0]);
    c.up_above.push_back(now[1] - prev[1]);
    c.down_below.push_back(now[2] - prev[2]);
    c.up_below.push_back(now[3] - prev[3]);
    std::copy(now, now + 4, prev);
  }
  EXPECT_EQ(im->passes(), passes);
  c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return c;
}

struct Estimate {
  double value, se;
};

double mean_of(const std::vector<double>& x) {
  double s = 0;
  for (double v : x) s += v;
  return x.empty() ? NAN : s / x.size();
}

// The mean of per-pass values and its standard error.
Estimate mean_estimate(const std::vector<double>& x) {
  const double m = mean_of(x), n = (double)x.size();
  double ss = 0;
  for (double v : x) ss += (v - m) * (v - m);
  return {m, std::sqrt(ss / (n - 1.0) / n)};
}

// mean(x) / mean(y) and its standard error by the delta method: the spread
// of the per-pass residuals x_i - R y_i, over mean(y).
Estimate ratio_estimate(const std::vector<double>& x, const std::vector<double>& y) {
  const double mx = mean_of(x), my = mean_of(y), R = mx / my, n = (double)x.size();
  double ss = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    double e = x[i] - R * y[i] - (mx - R * my);
    ss += e * e;
  }
  return {R, std::sqrt(ss / (n - 1.0) / n) / my};
}

constexpr double kZBound = 4.0;

// Prints and z-tests `e` against `want`; a non-finite value or error, or no
// spread at all, fails. Returns |z|.
double check(const char* what, Estimate e, double want) {
  EXPECT_TRUE(std::isfinite(e.value) && std::isfinite(e.se)) << what;
  EXPECT_GT(e.se, 0.0) << what << ": no spread between passes (a test that cannot fail)";
  double z = (e.value - want) / e.se;
  std::printf("  %-34s %.5f +- %.5f   table %.5f   z %+.2f\n", what, e.value, e.se, want, z);
  EXPECT_LT(std::fabs(z), kZBound) << what << ": " << e.value << " +- " << e.se << ", table " << want;
  return std::fabs(z);
}

// Collimated incidence: the incident flux density on the sensor (cos theta),
// UR1 and UT1. The relative standard errors must stay below `max_rel_se`.
void check_collimated(const AdRow& r, long long photons, int passes, uint32_t seed, double max_rel_se) {
  Scene scene = photon_slab(r, false);
  ASSERT_EQ(scene.sensors.size(), 2u);
  ASSERT_EQ(scene.media.size(), 1u);
  Crossings c = trace_slab(scene, photons, passes, seed);
  ASSERT_EQ((int)c.down_above.size(), passes);
  std::printf("a %.3g, b %.3g, g %.3g, n %.3g, theta %.0f, collimated: %d passes x %lld photons in %.1f s\n", r.a,
              r.b, r.g, r.n, r.theta_deg, passes, photons, c.seconds);
  check("incident flux density (cos theta)", mean_estimate(c.down_above), std::cos(r.theta_deg * kPi / 180.0));
  Estimate ur1 = ratio_estimate(c.up_above, c.down_above);
  Estimate ut1 = ratio_estimate(c.down_below, c.down_above);
  check("UR1 (up above / incident)", ur1, r.ur1);
  check("UT1 (down below / incident)", ut1, r.ut1);
  EXPECT_EQ(mean_of(c.up_below), 0.0) << "nothing lies below the lower sensor";
  EXPECT_LT(ur1.se, max_rel_se * r.ur1);
  EXPECT_LT(ut1.se, max_rel_se * r.ut1);
}

// ---- Camera side ----------------------------------------------------------------

constexpr double kBoxSlabHalf = 30.0;

// The slab of row r in the box of emitting walls (see the header), the
// camera 10 mfp from the centre of the top face at r.theta_deg.
Scene camera_slab(const AdRow& r, int res) {
  const double b = r.b, w = kBoxSlabHalf, X = w + 0.05, f = -0.05, H = b + 15.0;
  const double th = r.theta_deg * kPi / 180.0, D = 10.0;
  const double yl = 0.5 * (f + b), hl = 0.5 * (b - f);  // black strips, floor to top face
  const double yu = 0.5 * (b + H), hu = 0.5 * (H - b);  // emitting walls, top face to ceiling
  char json[6144];
  std::snprintf(json, sizeof json, R"({
    "camera": {"position": [%.9g, %.9g, 0], "look_at": [0, %g, 0], "up": [0, 0, 1], "fov": 1, "resolution": [%d, %d]},
    "materials": {"boundary": %s, "black": {}},
    "objects": [
      {"name": "slab", "shape": "box", "min": [%g, 0, %g], "max": [%g, %g, %g], "material": "boundary",
       "medium": %s},
      {"name": "floor", "shape": "quad", "center": [0, %g, 0], "u": [%g, 0, 0], "v": [0, 0, %g], "material": "black"},
      {"name": "strip+x", "shape": "quad", "center": [%g, %g, 0], "u": [0, 0, %g], "v": [0, %g, 0], "material": "black"},
      {"name": "strip-x", "shape": "quad", "center": [%g, %g, 0], "u": [0, %g, 0], "v": [0, 0, %g], "material": "black"},
      {"name": "strip+z", "shape": "quad", "center": [0, %g, %g], "u": [0, %g, 0], "v": [%g, 0, 0], "material": "black"},
      {"name": "strip-z", "shape": "quad", "center": [0, %g, %g], "u": [%g, 0, 0], "v": [0, %g, 0], "material": "black"},
      {"name": "wall+x", "shape": "quad", "center": [%g, %g, 0], "u": [0, 0, %g], "v": [0, %g, 0], "material": "black",
       "emission": {"radiance": [1, 1, 1]}},
      {"name": "wall-x", "shape": "quad", "center": [%g, %g, 0], "u": [0, %g, 0], "v": [0, 0, %g], "material": "black",
       "emission": {"radiance": [1, 1, 1]}},
      {"name": "wall+z", "shape": "quad", "center": [0, %g, %g], "u": [0, %g, 0], "v": [%g, 0, 0], "material": "black",
       "emission": {"radiance": [1, 1, 1]}},
      {"name": "wall-z", "shape": "quad", "center": [0, %g, %g], "u": [%g, 0, 0], "v": [0, %g, 0], "material": "black",
       "emission": {"radiance": [1, 1, 1]}},
      {"name": "ceiling", "shape": "quad", "center": [0, %g, 0], "u": [%g, 0, 0], "v": [0, 0, %g], "material": "black",
       "emission": {"radiance": [1, 1, 1]}}
    ]
  })",
                D * std::sin(th), b + D * std::cos(th), b, res, res, boundary_material(r.n).c_str(), -w, -w, w, b, w,
                medium_json(r).c_str(),
                f, X, -X,                   // floor, facing up
                X, yl, X, hl,               // strip at +x, facing -x
                -X, yl, hl, X,              // strip at -x, facing +x
                yl, X, hl, X,               // strip at +z, facing -z
                yl, -X, X, hl,              // strip at -z, facing +z
                X, yu, X, hu,               // wall at +x, facing -x
                -X, yu, hu, X,              // wall at -x, facing +x
                yu, X, hu, X,               // wall at +z, facing -z
                yu, -X, X, hu,              // wall at -z, facing +z
                H, X, X);                   // ceiling, facing down
  return load_scene_from_string(json, "ad_slab_camera.json", ".");
}

// The path-traced radiance of the centre of the slab at r.theta_deg, z-tested
// against UR1(theta); its relative standard error must stay below max_rel_se.
void check_reciprocity(const AdRow& r, int spp_per_pass, int passes, uint32_t seed, double max_rel_se) {
  const int res = 8;
  Scene scene = camera_slab(r, res);
  ASSERT_EQ(scene.media.size(), 1u);
  RenderOptions o;
  o.method = Method::PathTrace;
  o.spp_per_pass = spp_per_pass;
  o.seed = render_seed(seed);
  auto t0 = std::chrono::steady_clock::now();
  PassSet s = render_passes(scene, o, passes, res, res);
  double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  expect_finite(s);
  ASSERT_EQ((int)s.passes.size(), passes);
  std::vector<double> per_pass;
  for (auto& p : s.passes) per_pass.push_back(mean_of(p));  // all pixels and channels (grey)
  std::printf("a %.3g, b %.3g, g %.3g, n %.3g, theta %.0f, path traced in the emitting box: %d passes x %d spp x "
              "%dx%d in %.1f s\n",
              r.a, r.b, r.g, r.n, r.theta_deg, passes, spp_per_pass, res, res, secs);
  Estimate L = mean_estimate(per_pass);
  check("radiance at theta = UR1(theta)", L, r.ur1);
  EXPECT_LT(L.se, max_rel_se * r.ur1);
}

}  // namespace

// Collimated normal incidence, index-matched, anisotropic scattering.
TEST(AdSlab, CollimatedNormalIndexMatched) {
  check_collimated(ad_row(0.9, 4, 0.5, 1.0, 0), 100000, 30, 1301, 0.01);
}

// Collimated normal incidence through a smooth n = 1.5 boundary (specular
// reflection part of UR1).
TEST(AdSlab, CollimatedNormalDielectric) {
  check_collimated(ad_row(0.9, 1, 0.0, 1.5, 0), 100000, 30, 1302, 0.01);
}

// Oblique collimated incidence, 60 degrees: index-matched, and n = 1.33 with
// backward scattering at albedo 0.999.
TEST(AdSlab, CollimatedObliqueIndexMatched) {
  check_collimated(ad_row(0.9, 1, 0.0, 1.0, 60), 200000, 30, 1303, 0.01);
}

TEST(AdSlab, CollimatedObliqueDielectric) {
  check_collimated(ad_row(0.999, 2, -0.5, 1.33, 60), 200000, 30, 1304, 0.01);
}

// Diffuse incidence (URU, UTU) through a smooth n = 1.5 boundary, from the
// emitting quad. The table gives URU and UTU on every row of a slab; the
// theta = 0 row's are used (the rows agree to 3e-4 for n != 1, the program's
// accuracy there).
TEST(AdSlab, DiffuseIncidenceDielectric) {
  AdRow r = ad_row(0.9, 1, 0.0, 1.5, 0);
  Scene scene = photon_slab(r, true);
  ASSERT_EQ(scene.sensors.size(), 2u);
  const int passes = 30;
  const long long photons = 100000;
  Crossings c = trace_slab(scene, photons, passes, 1305);
  ASSERT_EQ((int)c.down_above.size(), passes);
  std::printf("a %.3g, b %.3g, g %.3g, n %.3g, diffuse incidence: %d passes x %lld photons in %.1f s\n", r.a, r.b,
              r.g, r.n, passes, photons, c.seconds);
  check("incident flux density (1)", mean_estimate(c.down_above), 1.0);
  Estimate uru = ratio_estimate(c.up_above, c.down_above);
  Estimate utu = ratio_estimate(c.down_below, c.down_above);
  check("URU (up above / incident)", uru, r.uru);
  check("UTU (down below / incident)", utu, r.utu);
  EXPECT_EQ(mean_of(c.up_below), 0.0) << "nothing lies below the lower sensor";
  EXPECT_LT(uru.se, 0.01 * r.uru);
  EXPECT_LT(utu.se, 0.01 * r.utu);
}

// The camera side: path-traced radiance in the box of emitting walls equals
// UR1 at the view angle (reciprocity, see the header).
TEST(AdSlab, PathTracedRadianceIsReflectanceIndexMatched) {
  check_reciprocity(ad_row(0.9, 4, 0.5, 1.0, 30), 256, 30, 1306, 0.01);
}

TEST(AdSlab, PathTracedRadianceIsReflectanceDielectric) {
  check_reciprocity(ad_row(0.9, 1, 0.0, 1.5, 60), 256, 30, 1307, 0.01);
}

}  // namespace quasar::test
