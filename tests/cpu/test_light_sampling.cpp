// Next-event sampling of area lights and the light choice
// (kernels/shared/lights.h, spherical_rectangle.h; host/scene/lights.cpp):
// - the alias table picks each light with exactly its power fraction, and
//   the part of the number it leaves is uniform for each light (exact
//   frequencies over a stratified grid of numbers);
// - the rule that picks area sampling bounds the solid angle from above, and
//   next-event estimates of the irradiance at points 2 mm from a quad
//   light's plane (cornell_qs's ceiling), above it and beside it, match
//   Lambert's formula with a per-sample spread of at most 3 times the mean;
// - a quad light (LIGHT_QUAD) sampled by its spherical rectangle, and by
//   area where it subtends little, and a single emitter triangle sampled by
//   its spherical triangle, or by area (LIGHT_AREA_BELOW_SR's rule): every sample lands on the emitter, the
//   chi-square test of the points against the pdf in the emitter's own
//   coordinates, and the MIS pdf (light_pdf) equal to the sampler's.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "chi2.h"
#include "d3.h"
#include "kernels/shared/lights.h"
#include "scene/lights.h"

using namespace quasar;

namespace {

using namespace d3;

// Solid angle of triangle a b c (relative to the point), Van Oosterom-Strackee, in double.
double solid_angle_vos(D3 a, D3 b, D3 c) {
  double la = len(a), lb = len(b), lc = len(c);
  double num = std::fabs(dot(a, cross(b, c)));
  double den = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
  double w = 2.0 * std::atan2(num, den);
  return w < 0 ? w + 2 * M_PI : w;
}

void set3(float* d, vec3 v) { d[0] = v.x, d[1] = v.y, d[2] = v.z; }

// One area light of triangles (p0, p1, p2), as the loader builds it, with
// the TriVerts / TriShade light_pdf reads (prim i = triangle i).
struct AreaScene {
  Light light;
  std::vector<EmitTri> emit;
  std::vector<TriVerts> tris;
  std::vector<TriShade> shade;
  RenderParams params;
  SceneView view;
  AreaScene(const std::vector<vec3>& v, bool quad) {
    std::memset(&light, 0, sizeof light);
    light.kind = LIGHT_AREA;
    light.tri_count = int(v.size() / 3);
    light.flags = quad ? LIGHT_QUAD : 0;
    set3(light.value, v3(1, 1, 1));
    double total = 0;
    for (size_t i = 0; i + 2 < v.size(); i += 3) {
      EmitTri e;
      std::memset(&e, 0, sizeof e);
      set3(e.p0, v[i]);
      set3(e.e1, vsub(v[i + 1], v[i]));
      set3(e.e2, vsub(v[i + 2], v[i]));
      e.area = 0.5f * vlen(vcross(vsub(v[i + 1], v[i]), vsub(v[i + 2], v[i])));
      total += e.area;
      emit.push_back(e);
      TriVerts t;
      std::memset(&t, 0, sizeof t);
      set3(t.p0, v[i]), set3(t.p1, v[i + 1]), set3(t.p2, v[i + 2]);
      t.prim = int(tris.size());
      tris.push_back(t);
      TriShade sh;
      std::memset(&sh, 0, sizeof sh);
      sh.area = e.area;
      sh.light = 0;
      shade.push_back(sh);
    }
    double run = 0;
    for (size_t i = 0; i < emit.size(); ++i) emit[i].cdf = i + 1 == emit.size() ? 1.0f : float((run += emit[i].area) / total);
    light.area = float(total);
    light.select_pdf = 1.0f;
    light.alias_q = 1.0f;
    std::memset(&params, 0, sizeof params);
    params.light_count = 1;
    params.scene_radius = 10.0f;
    std::memset(&view, 0, sizeof view);
    view.lights = &light;
    view.emit = emit.data();
    view.tris = tris.data();
    view.shade = shade.data();
    view.p = &params;
  }
};

// The rectangle c + s ex + t ey, (s, t) in [0, 1]^2, sampled from p by
// light_sample: chi-square of (s, t) against the pdf the sampler claims
// (solid angle: cos_l |ex| |ey| / (d^2 Omega), Omega in double; area: 1), and
// light_pdf at each sampled point equal to the sample's pdf.
void check_quad(vec3 p, vec3 c, vec3 ex, vec3 ey, bool expect_solid_angle, unsigned seed, const char* name) {
  vec3 p2 = vadd(c, vadd(ex, ey)), p3 = vadd(c, ey), p1 = vadd(c, ex);
  AreaScene sc({c, p1, p2, c, p2, p3}, true);
  SphRect sr;
  const bool rect = light_quad_rect(&sc.view, &sc.light, p, &sr);
  ASSERT_EQ(rect, expect_solid_angle) << name;
  const D3 P = dd(p), C = dd(c), EX = dd(ex), EY = dd(ey), N = cross(EX, EY);
  const double lx = len(EX), ly = len(EY), ln = len(N);
  const double omega = solid_angle_vos(dd(c) - P, dd(p1) - P, dd(p2) - P) + solid_angle_vos(dd(c) - P, dd(p2) - P, dd(p3) - P);
  if (rect) EXPECT_NEAR(sr.solid_angle / omega, 1.0, 2e-4) << name;
  auto pdf_st = [&](double s, double t) {
    if (!expect_solid_angle) return 1.0;
    D3 y = {C.x + s * EX.x + t * EY.x - P.x, C.y + s * EX.y + t * EY.y - P.y, C.z + s * EX.z + t * EY.z - P.z};
    double d2 = dot(y, y);
    return std::fabs(dot(y, N)) / (ln * std::sqrt(d2)) * lx * ly / (d2 * omega);
  };
  std::mt19937 g(chi2::seed(seed));
  std::uniform_real_distribution<float> u01(0.0f, 1.0f);
  chi2::Grid grid(16, 16, 0.0, 1.0, 0.0, 1.0);
  const int n = 200000;
  double worst_pdf = 0.0;
  for (int i = 0; i < n; ++i) {
    LightSample ls;
    ASSERT_TRUE(light_sample(&sc.view, p, u01(g), u01(g), u01(g), &ls)) << name;
    ASSERT_TRUE(std::isfinite(ls.pdf) && ls.pdf > 0.0f && std::isfinite(ls.li.x)) << name;
    vec3 yf = vmadd(p, ls.wi, ls.dist);
    D3 y = dd(yf) - C;
    double s = dot(y, EX) / (lx * lx), t = dot(y, EY) / (ly * ly);
    ASSERT_LT(std::fabs(dot(y, N)) / ln, 1e-4 * (lx + ly)) << name << ": off the plane";
    ASSERT_TRUE(s > -1e-4 && s < 1 + 1e-4 && t > -1e-4 && t < 1 + 1e-4) << name << ": off the rectangle " << s << " " << t;
    grid.add(1, std::min(std::max(s, 0.0), 1.0), std::min(std::max(t, 0.0), 1.0));
    vec3 ny = vnormalize(vcross(ex, ey));
    float lp = light_pdf(&sc.view, 0, s + t > 1 ? 1 : 0, p, yf, ny);
    worst_pdf = std::max(worst_pdf, std::fabs(double(lp) / ls.pdf - 1.0));
  }
  std::printf("  %s: Omega %.4g sr, worst |light_pdf / sample pdf - 1| %.3g\n", name, omega, worst_pdf);
  EXPECT_LT(worst_pdf, 1e-5) << name << ": the MIS pdf is not the sampler's";
  chi2::Result res = grid.run(pdf_st, 4, name);
  EXPECT_TRUE(res.error.empty()) << res.error;
  EXPECT_GT(res.p, chi2::sidak_level()) << name;
}

TEST(QuadLight, SphericalRectangleChiSquareAndMisPdf) {
  if (!LIGHT_SPH_RECT) GTEST_SKIP() << "LIGHT_SPH_RECT 0: quad lights are sampled as two spherical triangles (lights.h)";
  // The Cornell light (0.13 x 0.105 m, facing down) seen from 2 mm below,
  // from the floor under a corner, and a rectangle seen obliquely.
  const vec3 c = v3(0.343f, 0.5487f, 0.227f), ex = v3(0.0f, 0.0f, 0.105f), ey = v3(-0.13f, 0.0f, 0.0f);
  check_quad(v3(0.30f, 0.5467f, 0.26f), c, ex, ey, true, 101, "quad 2 mm below");
  check_quad(v3(0.25f, 0.45f, 0.30f), c, ex, ey, true, 103, "quad 0.1 m below");
  check_quad(v3(0.6f, 0.2f, 0.35f), v3(0, 0, 0), v3(0.4f, 0.3f, 0), v3(-0.3f, 0.4f, 0.2f), true, 107, "quad oblique");
  // In the lamp's plane's neighbourhood, beside it (cornell_qs's ceiling is 2 mm from its lamp's plane):
  // 1.3 cm beside (0.23 sr) by the rectangle, 15 cm beside by area.
  check_quad(v3(0.20f, 0.5467f, 0.26f), c, ex, ey, true, 137, "quad 2 mm off its plane, 1.3 cm beside");
  check_quad(v3(0.05f, 0.5467f, 0.26f), c, ex, ey, false, 139, "quad 2 mm off its plane, 15 cm beside, by area");
  // From the floor (0.03 sr): area sampling by the rule (LIGHT_AREA_BELOW_SR).
  check_quad(v3(0.05f, 0.0f, 0.05f), c, ex, ey, false, 131, "quad from the floor, by area");
  // 40 m away: under SPH_TRI_MIN_SOLID_ANGLE, sampled by area.
  check_quad(v3(0.3f, -40.0f, 0.3f), c, ex, ey, false, 109, "quad far, by area");
}

// Irradiance at p (unit normal n, double) from a polygon of unit radiance
// seen from its front: Lambert's formula, (1/2) sum of each edge's angle
// times n . the unit normal of the plane through p and the edge.
double lambert_irradiance(D3 p, D3 n, const std::vector<D3>& poly) {
  double e = 0.0;
  for (size_t i = 0; i < poly.size(); ++i) {
    D3 a = poly[i] - p, b = poly[(i + 1) % poly.size()] - p;
    a = a * (1.0 / len(a));
    b = b * (1.0 / len(b));
    D3 c = cross(a, b);
    double lc = len(c);
    e += std::atan2(lc, dot(a, b)) * dot(n, c) / lc;
  }
  return std::fabs(0.5 * e);
}

// cornell_qs's lamp: 0.13 x 0.105 m at y = 0.5468, facing up, 2 mm under the ceiling (y = 0.5488).
const vec3 kQsLamp[4] = {v3(0.213f, 0.5468f, 0.227f), v3(0.213f, 0.5468f, 0.332f), v3(0.343f, 0.5468f, 0.332f),
                         v3(0.343f, 0.5468f, 0.227f)};

}  // namespace

// Where the rule samples by area, the solid angle (Van Oosterom-Strackee, in
// double) is below LIGHT_AREA_BELOW_SR: at points of cornell_qs's ceiling, of
// the lamp's plane and between (2 mm to 1 um from the plane, over the lamp and
// up to 0.3 m beside it), and of the box; for the quad and for each of its
// triangles. (area |cos| / d^2 at the centre, the rule before h11, said
// 0.01-0.2 sr 2 mm over the lamp, where it subtends 5-6 sr.)
TEST(AreaLightRule, AreaOnlyBelowTheSolidAngleBound) {
  const vec3* q = kQsLamp;
  const vec3 ex = vsub(q[1], q[0]), ey = vsub(q[3], q[0]);
  const vec3 n = vnormalize(vcross(ex, ey));
  const vec3 half_diag = vscale(vadd(ex, ey), 0.5f), centre = vadd(q[0], half_diag);
  const vec3 tris[2][3] = {{q[0], q[1], q[2]}, {q[0], q[2], q[3]}};
  std::mt19937 g(chi2::seed(149));
  std::uniform_real_distribution<float> u01(0.0f, 1.0f);
  std::vector<vec3> points;
  for (float h : {0.002f, 1e-3f, 1e-4f, 1e-6f, -0.002f})
    for (int i = 0; i <= 60; ++i)
      for (int k = 0; k <= 60; ++k) points.push_back(v3(-0.05f + 0.01f * i, 0.5468f + h, -0.05f + 0.01f * k));
  for (int i = 0; i < 20000; ++i) points.push_back(v3(0.556f * u01(g), 0.5488f * u01(g), 0.5592f * u01(g)));
  int by_area = 0, failures = 0;
  for (vec3 p : points) {
    const D3 P = dd(p);
    const double omega_quad =
        solid_angle_vos(dd(q[0]) - P, dd(q[1]) - P, dd(q[2]) - P) + solid_angle_vos(dd(q[0]) - P, dd(q[2]) - P, dd(q[3]) - P);
    if (!light_by_solid_angle(p, centre, n, 0.13f * 0.105f, vlen(half_diag))) {
      ++by_area;
      if (!(omega_quad < LIGHT_AREA_BELOW_SR) && failures++ < 5)
        ADD_FAILURE() << "quad by area at (" << p.x << ", " << p.y << ", " << p.z << "): it subtends " << omega_quad << " sr";
    }
    for (const auto& t : tris) {
      const vec3 e1 = vsub(t[1], t[0]), e2 = vsub(t[2], t[0]);
      const double omega = solid_angle_vos(dd(t[0]) - P, dd(t[1]) - P, dd(t[2]) - P);
      const vec3 c = vadd(t[0], vscale(vadd(e1, e2), 1.0f / 3.0f));
      if (!light_by_solid_angle(p, c, n, 0.5f * vlen(vcross(e1, e2)), tri_bound_radius(e1, e2)) &&
          !(omega < LIGHT_AREA_BELOW_SR) && failures++ < 5)
        ADD_FAILURE() << "triangle by area at (" << p.x << ", " << p.y << ", " << p.z << "): it subtends " << omega << " sr";
    }
  }
  EXPECT_EQ(failures, 0);
  EXPECT_GT(by_area, int(points.size() / 4)) << "the rule should still sample most of these points by area";
}

// Next-event estimation of the irradiance at points of cornell_qs's ceiling
// (normal down, 2 mm above the lamp's plane), over the lamp and beside it:
// the mean of Li cos / pdf over 200 000 samples against Lambert's formula
// (|z| < 4.5), and the spread of one sample at most 3 times the irradiance
// where the irradiance matters (over 1e-3 of the lamp's pi). Area sampling
// over the lamp (the old rule) has a spread of 5-20: a tail of a few samples
// a thousand times the mean, that a render's 64 samples a pixel miss (too
// dark) or hit (one 8x8 block six times too bright).
TEST(QuadLight, NextEventIrradianceNearTheLampsPlane) {
  const vec3* q = kQsLamp;
  AreaScene sc({q[0], q[1], q[2], q[0], q[2], q[3]}, true);
  const std::vector<D3> poly = {dd(q[0]), dd(q[1]), dd(q[2]), dd(q[3])};
  std::mt19937 g(chi2::seed(151));
  std::uniform_real_distribution<float> u01(0.0f, 1.0f);
  const int n = 200000;
  for (float x : {0.0f, 0.1f, 0.15f, 0.2f, 0.21f, 0.212f, 0.22f, 0.25f, 0.278f, 0.33f, 0.34f, 0.342f, 0.35f, 0.4f, 0.5f})
    for (float z : {0.10f, 0.228f, 0.2795f, 0.33f}) {
      const vec3 p = v3(x, 0.5488f, z);
      const double ref = lambert_irradiance(dd(p), {0, -1, 0}, poly);
      double sum = 0, sum2 = 0;
      for (int i = 0; i < n; ++i) {
        LightSample ls;
        const float a = u01(g), b = u01(g), c = u01(g);
        if (!light_sample(&sc.view, p, a, b, c, &ls)) continue;
        ASSERT_TRUE(std::isfinite(ls.li.x) && ls.pdf > 0.0f);
        const double v = ls.li.x * std::max(0.0, -double(ls.wi.y));
        sum += v;
        sum2 += v * v;
      }
      const double mean = sum / n, sd = std::sqrt(std::max(0.0, sum2 / n - mean * mean));
      const double z_score = (mean - ref) / (sd / std::sqrt(double(n)) + 1e-300);
      EXPECT_LT(std::fabs(z_score), 4.5) << "at (" << x << ", " << z << "): " << mean << " against Lambert's " << ref;
      if (ref > 1e-3 * M_PI)
        EXPECT_LT(sd / ref, 3.0) << "at (" << x << ", " << z << "): one sample's spread " << sd / ref << " x the irradiance "
                                 << ref;
    }
}

namespace {

// One two-sided emitter triangle seen from p (its back), in coordinates (u, v):
// y = p0 + u ((1 - v) e1 + v e2), dA = 2 A u du dv; pdf_A from the solid
// angle (Omega in double) or 1 / A.
void check_tri(vec3 p, bool expect_solid_angle, unsigned seed, const char* name) {
  const vec3 p0 = v3(-0.5f, 0.4f, 2.0f), p1 = v3(0.7f, 0.1f, 2.2f), p2 = v3(0.1f, 1.2f, 1.9f);
  AreaScene sc({p0, p1, p2}, false);
  sc.light.flags = LIGHT_TWO_SIDED;
  const vec3 nl = vnormalize(vcross(vsub(p1, p0), vsub(p2, p0)));
  const vec3 centre = vscale(vadd(p0, vadd(p1, p2)), 1.0f / 3.0f);
  ASSERT_EQ(bool(light_by_solid_angle(p, centre, nl, sc.emit[0].area, tri_bound_radius(vsub(p1, p0), vsub(p2, p0)))), expect_solid_angle) << name;
  const D3 P = dd(p), A0 = dd(p0), E1 = dd(p1) - A0, E2 = dd(p2) - A0, N = cross(E1, E2);
  const double area2 = len(N);
  const double omega = solid_angle_vos(A0 - P, dd(p1) - P, dd(p2) - P);
  auto pdf_uv = [&](double u, double v) {
    if (!expect_solid_angle) return 2.0 * u;
    D3 y = {A0.x + u * ((1 - v) * E1.x + v * E2.x) - P.x, A0.y + u * ((1 - v) * E1.y + v * E2.y) - P.y,
            A0.z + u * ((1 - v) * E1.z + v * E2.z) - P.z};
    double d2 = dot(y, y);
    return std::fabs(dot(y, N)) / (area2 * std::sqrt(d2)) / (d2 * omega) * area2 * u;
  };
  std::mt19937 g(chi2::seed(seed));
  std::uniform_real_distribution<float> u01(0.0f, 1.0f);
  chi2::Grid grid(16, 16, 0.0, 1.0, 0.0, 1.0);
  double worst_pdf = 0.0;
  for (int i = 0; i < 200000; ++i) {
    LightSample ls;
    ASSERT_TRUE(light_sample(&sc.view, p, u01(g), u01(g), u01(g), &ls)) << name;
    ASSERT_TRUE(std::isfinite(ls.pdf) && ls.pdf > 0.0f && std::isfinite(ls.li.x)) << name;
    vec3 yf = vmadd(p, ls.wi, ls.dist);
    D3 y = dd(yf) - A0;
    // Barycentrics of y: y = b1 E1 + b2 E2.
    double d11 = dot(E1, E1), d12 = dot(E1, E2), d22 = dot(E2, E2), r1 = dot(y, E1), r2 = dot(y, E2);
    double den = d11 * d22 - d12 * d12, b1 = (d22 * r1 - d12 * r2) / den, b2 = (d11 * r2 - d12 * r1) / den;
    double u = b1 + b2, v = u > 0 ? b2 / u : 0.0;
    ASSERT_TRUE(b1 > -1e-4 && b2 > -1e-4 && u < 1 + 1e-4) << name << ": off the triangle";
    grid.add(1, std::min(std::max(u, 0.0), 1.0), std::min(std::max(v, 0.0), 1.0));
    float lp = light_pdf(&sc.view, 0, 0, p, yf, nl);
    worst_pdf = std::max(worst_pdf, std::fabs(double(lp) / ls.pdf - 1.0));
  }
  std::printf("  %s: Omega %.4g sr, worst |light_pdf / sample pdf - 1| %.3g\n", name, omega, worst_pdf);
  EXPECT_LT(worst_pdf, 1e-5) << name << ": the MIS pdf is not the sampler's";
  chi2::Result res = grid.run(pdf_uv, 4, name);
  EXPECT_TRUE(res.error.empty()) << res.error;
  EXPECT_GT(res.p, chi2::sidak_level()) << name;
}

}  // namespace

TEST(TriangleLight, SphericalTriangleAndAreaChiSquareAndMisPdf) {
  check_tri(v3(0.167f, 0.444f, 1.449f), true, 113, "triangle 0.6 away, spherical");
  check_tri(v3(0.3f, -0.6f, -0.5f), false, 127, "triangle 2.8 away, by area");
}

// The loader marks a rectangle of two triangles (p0 p1 p2, p0 p2 p3) as LIGHT_QUAD, nothing else.
TEST(QuadLight, LoaderMarksRectanglesOnly) {
  // Tested through light_sample's view above; here the host's rule on EmitTri data.
  auto flags_of = [](std::vector<vec3> q) {
    Scene scene;
    TriMesh mesh;
    mesh.p = q;
    mesh.idx = {0, 1, 2, 0, 2, 3};
    add_area_light(scene, mesh, {0, 1}, v3(1, 1, 1), 0);
    return scene.lights[0].flags;
  };
  EXPECT_TRUE(flags_of({v3(0, 0, 0), v3(1, 0, 0), v3(1, 2, 0), v3(0, 2, 0)}) & LIGHT_QUAD);
  EXPECT_FALSE(flags_of({v3(0, 0, 0), v3(1, 0, 0), v3(1.5f, 2, 0), v3(0.5f, 2, 0)}) & LIGHT_QUAD);  // parallelogram
  EXPECT_FALSE(flags_of({v3(0, 0, 0), v3(1, 0, 0), v3(1, 2, 0), v3(0, 1, 0)}) & LIGHT_QUAD);        // trapezoid
}

// Alias table: over u = (k + 1/2) / N the choice of light i happens exactly
// N p_i times up to one per alias slot, and each light's leftover number is
// uniform (10 bins, each N p_i / 10 up to one per slot and bin edge).
TEST(LightSelect, AliasTableExactFrequencies) {
  const std::vector<double> power = {3.0, 0.5, 0.0, 11.0, 1.25, 1e-3, 7.0};
  const size_t n = power.size();
  std::vector<float> keep;
  std::vector<int> alias;
  build_alias_table(power, keep, alias);
  std::vector<Light> lights(n);
  double total = 0;
  for (double w : power) total += w;
  for (size_t i = 0; i < n; ++i) {
    std::memset(&lights[i], 0, sizeof(Light));
    lights[i].select_pdf = float(power[i] / total);
    lights[i].alias_q = keep[i];
    lights[i].alias = alias[i];
  }
  RenderParams params;
  std::memset(&params, 0, sizeof params);
  params.light_count = int(n);
  SceneView view;
  std::memset(&view, 0, sizeof view);
  view.lights = lights.data();
  view.p = &params;
  const int N = 1 << 20, bins = 10;
  std::vector<double> count(n, 0.0), hist(n * bins, 0.0);
  for (int k = 0; k < N; ++k) {
    float pdf, rest;
    int li = light_select(&view, (float(k) + 0.5f) / float(N), &pdf, &rest);
    ASSERT_TRUE(li >= 0 && li < int(n));
    ASSERT_EQ(pdf, lights[size_t(li)].select_pdf);
    ASSERT_TRUE(rest >= 0.0f && rest < 1.0f);
    count[size_t(li)] += 1;
    hist[size_t(li) * bins + std::min(bins - 1, int(rest * bins))] += 1;
  }
  for (size_t i = 0; i < n; ++i) {
    const double expect = N * power[i] / total;
    EXPECT_NEAR(count[i], expect, 2.0 * n) << "light " << i;
    for (int b = 0; b < bins; ++b) EXPECT_NEAR(hist[i * bins + b], expect / bins, 4.0 * n) << "light " << i << " bin " << b;
  }
  EXPECT_EQ(count[2], 0.0) << "a light of no power is never chosen";
}
