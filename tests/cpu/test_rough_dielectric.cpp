// test_rough_dielectric.cpp: the rough dielectric of bsdf.h (Mitsuba 3's
// roughdielectric, GGX, visible normals) on the host.
//
// Chi-square goodness of fit of the sampler against bsdf_pdf on the whole
// sphere (wide lobes) and around the reflected and refracted directions
// (narrow ones), from outside and inside, at alpha 1e-3 .. 1, isotropic and
// anisotropic, ior 1.5, 1 / 1.5 and 1.0001; the sampler's pdf and weight
// against bsdf_pdf and bsdf_eval; the generalised reciprocity of the flux form
//     f(wo, wi) / eta_wi^2 = f(wi, wo) / eta_wo^2   (eta_v: the index on v's side);
// the white furnace (reflection + transmission albedo <= 1, and its value
// against an independent double-precision quadrature of Walter et al.'s
// f |cos| over the sphere); finiteness at grazing angles and alpha extremes.
// Seeds are fixed; QUASAR_TEST_SEED overrides them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "kernels/shared/bsdf.h"
#include "kernels/shared/rng.h"
#include "tests/cpu/bsdf_chi2.h"
#include "tests/cpu/chi2.h"

namespace {

using bsdf_chi2::DFrame;
using bsdf_chi2::dir_theta_phi;
using bsdf_chi2::kChi2Samples;
using bsdf_chi2::kPi;
using bsdf_chi2::test_rng;
using bsdf_chi2::wrap_phi;

constexpr float kOneMinusUlp = 1.0f - 1.0f / 16777216.0f;  // largest rng_u01

Bsdf rough_glass(float ax, float ay, float ior) {
  Bsdf b;
  b.kd = v3s(0.0f);
  b.ks = v3s(0.0f);
  b.n = 1.0f;
  b.km = v3s(0.0f);
  b.spec_kind = SPEC_DIELECTRIC;
  b.ior = ior;
  b.mf_kind = MF_DIELECTRIC;
  b.ax = ax;
  b.ay = ay;
  b.eta = v3s(1.0f);
  b.k = v3s(0.0f);
  b.fdr = b.dsel = 0.0f;
  b.nonlinear = 0;
  b.table = nullptr;
  return b;
}

// A direction at polar angle theta (degrees) from +z, or from -z (inside).
vec3 wo_at(double theta_deg, double phi, bool inside) {
  vec3 w = dir_theta_phi(theta_deg * kPi / 180.0, phi);
  if (inside) w.z = -w.z;
  return w;
}

void expect_pass(const chi2::Result& r) {
  EXPECT_TRUE(r.error.empty()) << r.error;
  EXPECT_GT(r.p, chi2::sidak_level()) << "chi2 = " << r.chi2 << ", dof = " << r.dof;
  ::testing::Test::RecordProperty("p_value", std::to_string(r.p));
}

// Chi-square on the whole sphere: (cos theta in [-1, 1], phi), dOmega = dcos dphi.
chi2::Result chi2_sphere(const Bsdf& b, vec3 wo, unsigned stream, const char* name) {
  chi2::Grid grid(64, 64, -1.0, 1.0, 0.0, 2.0 * kPi);
  Rng rng = test_rng(stream);
  for (int i = 0; i < kChi2Samples; ++i) {
    float u0 = rng_u01(&rng), u1 = rng_u01(&rng), u2 = rng_u01(&rng);
    BsdfSample s;
    int ok = bsdf_sample(&b, wo, u0, u1, u2, PART_NONSPEC, &s);
    double c = ok ? std::max(-1.0, std::min(1.0, (double)s.wi.z)) : 0.0;
    grid.add(ok, c, ok ? wrap_phi(std::atan2((double)s.wi.y, (double)s.wi.x)) : 0.0);
  }
  auto pdf = [&](double c, double phi) {
    double sn = std::sqrt(std::max(0.0, (1.0 - c) * (1.0 + c)));
    vec3 wi = v3((float)(sn * std::cos(phi)), (float)(sn * std::sin(phi)), (float)c);
    return (double)bsdf_pdf(&b, wo, wi, PART_NONSPEC);
  };
  return grid.run(pdf, 8, name);
}

// The refracted direction of wo through the macro surface (double), or the
// mirror direction when `reflected` (or on total internal reflection).
void lobe_centre(const Bsdf& b, vec3 wo, bool reflected, double* c) {
  const double eta = wo.z > 0.0f ? b.ior : 1.0 / b.ior;  // eta_t / eta_o
  const double ox = wo.x, oy = wo.y, oz = wo.z;
  const double s2 = (1.0 - oz * oz) / (eta * eta);
  if (reflected || s2 >= 1.0) {
    c[0] = -ox, c[1] = -oy, c[2] = oz;
    return;
  }
  const double ct = std::sqrt(1.0 - s2);
  c[0] = -ox / eta, c[1] = -oy / eta, c[2] = oz > 0.0 ? -ct : ct;
}

// Chi-square on a chart around the direction `centre`: (angle x in [0, x_max]
// from it, phi about it), dOmega = sin x dx dphi. What lies beyond x_max (the
// other lobe, the tails) goes to the rest cell, which so checks its mass.
chi2::Result chi2_around(const Bsdf& b, vec3 wo, const double* centre, double x_max, unsigned stream,
                         const char* name) {
  DFrame fr(centre);
  chi2::Grid grid(40, 48, 0.0, x_max, 0.0, 2.0 * kPi);
  Rng rng = test_rng(stream);
  for (int i = 0; i < kChi2Samples; ++i) {
    float u0 = rng_u01(&rng), u1 = rng_u01(&rng), u2 = rng_u01(&rng);
    BsdfSample s;
    int ok = bsdf_sample(&b, wo, u0, u1, u2, PART_NONSPEC, &s);
    double w[3] = {s.wi.x, s.wi.y, s.wi.z};
    double d0 = w[0] - centre[0], d1 = w[1] - centre[1], d2 = w[2] - centre[2];
    double chord = std::sqrt(d0 * d0 + d1 * d1 + d2 * d2);
    double x = w[0] * fr.t[0] + w[1] * fr.t[1] + w[2] * fr.t[2];
    double y = w[0] * fr.b[0] + w[1] * fr.b[1] + w[2] * fr.b[2];
    double ang = 2.0 * std::asin(std::min(1.0, 0.5 * chord));
    grid.add(ok, ang, ok ? wrap_phi(std::atan2(y, x)) : 0.0);
  }
  auto pdf = [&](double xv, double phi) {
    double c = std::cos(xv), sn = std::sin(xv);
    double lx = sn * std::cos(phi), ly = sn * std::sin(phi);
    vec3 wi = v3((float)(lx * fr.t[0] + ly * fr.b[0] + c * fr.n[0]), (float)(lx * fr.t[1] + ly * fr.b[1] + c * fr.n[1]),
                 (float)(lx * fr.t[2] + ly * fr.b[2] + c * fr.n[2]));
    return sn * (double)bsdf_pdf(&b, wo, wi, PART_NONSPEC);
  };
  return grid.run(pdf, 8, name);
}

// ---- Independent double-precision model (Walter et al. 2007, GGX) ------------

struct D3 {
  double x, y, z;
};
D3 d3(double x, double y, double z) { return {x, y, z}; }
double dot(D3 a, D3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

double fresnel_exact(double cos_i, double eta_i, double eta_t) {
  double s2 = (eta_i / eta_t) * (eta_i / eta_t) * (1.0 - cos_i * cos_i);
  if (s2 >= 1.0) return 1.0;
  double ct = std::sqrt(1.0 - s2);
  double rs = (eta_i * cos_i - eta_t * ct) / (eta_i * cos_i + eta_t * ct);
  double rp = (eta_t * cos_i - eta_i * ct) / (eta_t * cos_i + eta_i * ct);
  return 0.5 * (rs * rs + rp * rp);
}
// Isotropic GGX from the tangents (Walter et al. eqs. 33, 34).
double ggx_d_tan(D3 m, double a) {
  if (m.z <= 0.0) return 0.0;
  double c2 = m.z * m.z, t2 = (1.0 - c2) / c2;
  double q = a * a + t2;
  return a * a / (kPi * c2 * c2 * q * q);
}
double ggx_g1_tan(D3 v, D3 m, double a) {
  if (dot(v, m) * v.z <= 0.0) return 0.0;
  double c2 = v.z * v.z, t2 = (1.0 - c2) / c2;
  return 2.0 / (1.0 + std::sqrt(1.0 + a * a * t2));
}
// f(wo, wi) |wi.z| of the flux form, ior inside, 1 outside.
double walter_f_cos(D3 wo, D3 wi, double a, double ior) {
  const bool out = wo.z > 0.0;
  const double eo = out ? 1.0 : ior, et = out ? ior : 1.0;
  const bool refl = (wo.z > 0.0) == (wi.z > 0.0);
  D3 h = refl ? d3(wo.x + wi.x, wo.y + wi.y, wo.z + wi.z)
              : d3(-(eo * wo.x + et * wi.x), -(eo * wo.y + et * wi.y), -(eo * wo.z + et * wi.z));
  double l = std::sqrt(dot(h, h));
  if (!(l > 0.0)) return 0.0;
  h = d3(h.x / l, h.y / l, h.z / l);
  if (h.z < 0.0) h = d3(-h.x, -h.y, -h.z);
  double D = ggx_d_tan(h, a), G = ggx_g1_tan(wo, h, a) * ggx_g1_tan(wi, h, a);
  double F = fresnel_exact(std::fabs(dot(wo, h)), eo, et);
  if (refl) return F * D * G / (4.0 * std::fabs(wo.z));
  double om = dot(wo, h), im = dot(wi, h), den = eo * om + et * im;
  return (1.0 - F) * D * G * et * et * std::fabs(om) * std::fabs(im) / (std::fabs(wo.z) * den * den);
}

// The directional albedo int f |wi.z| dwi by the midpoint rule in
// (theta_i, phi_i) over the sphere; *t_part its transmitted share.
double walter_albedo(D3 wo, double a, double ior, double* t_part) {
  const int NT = 3000, NP = 720;
  double sum = 0.0, tsum = 0.0;
  for (int i = 0; i < NT; ++i) {
    double th = (i + 0.5) * kPi / NT, st = std::sin(th), ct = std::cos(th);
    for (int j = 0; j < NP; ++j) {
      double ph = (j + 0.5) * 2.0 * kPi / NP;
      D3 wi = d3(st * std::cos(ph), st * std::sin(ph), ct);
      double v = walter_f_cos(wo, wi, a, ior) * st * (kPi / NT) * (2.0 * kPi / NP);
      sum += v;
      if ((wi.z > 0.0) != (wo.z > 0.0)) tsum += v;
    }
  }
  *t_part = tsum;
  return sum;
}

double sq(double x) { return x * x; }
double ior_max2(double ior) { return sq(std::max(ior, 1.0 / ior)); }

// |wo.m| (of_wo) or |wi.m| for a transmission pair, m the generalised half
// vector, in double.
double half_cos(vec3 wo, vec3 wi, double ior, bool of_wo) {
  const double eta = wo.z > 0.0f ? ior : 1.0 / ior;
  D3 h = d3(wo.x + eta * wi.x, wo.y + eta * wi.y, wo.z + eta * wi.z);
  const double l = std::sqrt(dot(h, h));
  D3 v = of_wo ? d3(wo.x, wo.y, wo.z) : d3(wi.x, wi.y, wi.z);
  return std::fabs(dot(v, h)) / l;
}

// |m.z| of the generalised half vector of a transmission pair, in double.
double half_mz(vec3 wo, vec3 wi, double ior) {
  const double eta = wo.z > 0.0f ? ior : 1.0 / ior;
  D3 h = d3(wo.x + eta * wi.x, wo.y + eta * wi.y, wo.z + eta * wi.z);
  return std::fabs(h.z) / std::sqrt(dot(h, h));
}

// The conditioning of F(wo.m) where it is evaluated from the denser side:
// there cos_t^2 = 1 - eta^2 sin^2 cancels near the critical angle, and a
// rounding d of the cosine moves the rarer side's cosine c_r by about
// eta^2 d / c_r relatively. Returns eta_max^2 / c_r^2 (0 where F is seen from
// the rarer side of a reflection, where it is well conditioned). For a
// transmission pair c_r is the cosine on the rarer side, which one of the two
// evaluations of a reciprocity pair forms from the denser side.
double fresnel_cond(vec3 wo, vec3 wi, double ior) {
  const bool wo_out = wo.z > 0.0f, refl = (wo.z > 0.0f) == (wi.z > 0.0f);
  const bool wo_dense = (ior >= 1.0) != wo_out;
  double cr;
  if (refl) {
    if (!wo_dense) return 0.0;
    D3 h = d3(wo.x + wi.x, wo.y + wi.y, wo.z + wi.z);
    const double c = std::fabs(dot(d3(wo.x, wo.y, wo.z), h)) / std::sqrt(dot(h, h));
    cr = std::sqrt(std::fabs(1.0 - ior_max2(ior) * (1.0 - c * c)));
  } else {
    cr = half_cos(wo, wi, ior, !wo_dense);
  }
  return ior_max2(ior) / sq(std::max(cr, 1e-6));
}

}  // namespace

// ---- Chi-square goodness of fit ---------------------------------------------

TEST(RoughDielectricChi2, WholeSphere) {
  // Wide lobes: both the reflected and the transmitted lobe on one chart.
  struct Case { float ax, ay, ior; double theta; bool inside; };
  const Case cases[] = {
      {0.3f, 0.3f, 1.5f, 40.0, false},   {0.3f, 0.3f, 1.5f, 30.0, true},       // below the critical angle
      {1.0f, 1.0f, 1.5f, 70.0, false},   {1.0f, 1.0f, 1.5f, 60.0, true},       // beyond it: mostly TIR
      {0.15f, 0.5f, 1.5f, 50.0, false},  {0.5f, 0.15f, 1.5f, 20.0, true},      // anisotropic
      {0.3f, 0.3f, 1.0f / 1.5f, 35.0, false}, {1.0f, 1.0f, 1.0f / 1.5f, 50.0, true},  // rarer inside
  };
  unsigned stream = 200;
  for (const Case& cs : cases) {
    Bsdf b = rough_glass(cs.ax, cs.ay, cs.ior);
    char name[80];
    std::snprintf(name, sizeof name, "rdiel ax=%g ay=%g ior=%.4g %s %g", cs.ax, cs.ay, cs.ior,
                  cs.inside ? "in" : "out", cs.theta);
    expect_pass(chi2_sphere(b, wo_at(cs.theta, 0.7, cs.inside), stream++, name));
  }
}

TEST(RoughDielectricChi2, AroundLobes) {
  // Narrow lobes, each on a chart around its own direction (x_max about ten
  // lobe widths; the refracted lobe is |1 - eta_o / eta_t| times narrower at
  // normal incidence).
  struct Case { float a, ior; double theta; bool inside, reflected; double x_max; };
  const Case cases[] = {
      {1e-3f, 1.5f, 30.0, false, true, 0.013},   {1e-3f, 1.5f, 30.0, false, false, 0.006},
      {1e-3f, 1.5f, 25.0, true, true, 0.013},    {1e-3f, 1.5f, 25.0, true, false, 0.01},
      {0.1f, 1.5f, 60.0, false, false, 0.8},     {0.1f, 1.0f / 1.5f, 20.0, true, false, 0.6},
      {0.1f, 1.0001f, 45.0, false, false, 2e-4}, {1.0f, 1.0001f, 30.0, true, false, 2e-3},
  };
  unsigned stream = 210;
  for (const Case& cs : cases) {
    Bsdf b = rough_glass(cs.a, cs.a, cs.ior);
    vec3 wo = wo_at(cs.theta, 2.1, cs.inside);
    double c[3];
    lobe_centre(b, wo, cs.reflected, c);
    char name[80];
    std::snprintf(name, sizeof name, "rdiel a=%g ior=%.5g %s %g %s", cs.a, cs.ior, cs.inside ? "in" : "out", cs.theta,
                  cs.reflected ? "R" : "T");
    expect_pass(chi2_around(b, wo, c, cs.x_max, stream++, name));
  }
}

// ---- Sampled pdf and weight against bsdf_pdf and bsdf_eval -------------------

// As test_microfacet.cpp: the sampler's pdf comes from the sampled normal m,
// bsdf_pdf's from the half vector of the float wi, which the rounding of wi
// (2^-24) moves by about 6e-8 / |wo + eta wi|; D changes by at most 2 / alpha
// times that relatively and the transmission Jacobian by twice that.
TEST(RoughDielectric, SampledPdfAndWeightMatchEval) {
  struct Case { float ax, ay, ior; };
  const Case cases[] = {{1e-4f, 1e-4f, 1.5f}, {1e-3f, 1e-3f, 1.5f}, {0.05f, 0.05f, 1.33f}, {0.5f, 0.5f, 1.5f},
                        {1.0f, 1.0f, 2.4f},  {0.02f, 0.4f, 1.5f},   {0.3f, 0.3f, 1.0001f}, {0.2f, 0.2f, 1.0f / 1.5f}};
  Rng rng = test_rng(230);
  for (const Case& cs : cases) {
    Bsdf b = rough_glass(cs.ax, cs.ay, cs.ior);
    double max_rel = 0.0;
    int n[2] = {0, 0};
    for (int i = 0; i < 20000; ++i) {
      vec3 wo = dir_theta_phi(std::acos(std::max(1e-3f, rng_u01(&rng))), 2.0 * kPi * rng_u01(&rng));
      if (i % 2) wo.z = -wo.z;
      BsdfSample s;
      if (!bsdf_sample(&b, wo, rng_u01(&rng), rng_u01(&rng), rng_u01(&rng), PART_NONSPEC, &s)) continue;
      ASSERT_EQ(s.part, PART_LOBE);
      const bool refl = (s.wi.z > 0.0f) == (wo.z > 0.0f);
      const float eta = refl ? 1.0f : (wo.z > 0.0f ? cs.ior : 1.0f / cs.ior);
      const double hl = std::sqrt((double)vlen2(vmadd(wo, s.wi, eta)));
      if (refl && hl < 0.1) continue;  // see test_microfacet.cpp
      // Near eta = 1, m.z of a steep facet is known to about 6e-8 / hl only:
      // below that its sign, which orients m, is rounding.
      if (!refl && half_mz(wo, s.wi, cs.ior) < 1e-6 / hl) continue;
      n[refl ? 0 : 1] += 1;
      // Plus F's conditioning on the denser side (fresnel_cond); the transmission
      // pdf also holds |wo.m| |wi.m|, each rounded by about 1e-7.
      // All of them move with m, i.e. by 1.5e-7 / hl.
      const double tol =
          1e-5 + 1.5e-7 / std::min(hl, 1.0) *
                     (4.0 / std::min(cs.ax, cs.ay) + 4.0 + 2.0 * fresnel_cond(wo, s.wi, cs.ior) +
                      (refl ? 0.0 : 2.0 / half_cos(wo, s.wi, cs.ior, true) + 2.0 / half_cos(wo, s.wi, cs.ior, false)));
      double pdf = bsdf_pdf(&b, wo, s.wi, PART_LOBE);
      ASSERT_GT(pdf, 0.0) << "ior " << cs.ior << (refl ? " R" : " T");
      double rel = std::fabs(s.pdf - pdf) / pdf;
      max_rel = std::max(max_rel, rel / tol);
      ASSERT_LE(rel, tol) << "alpha " << cs.ax << " " << cs.ay << " ior " << cs.ior << " pdf " << s.pdf << " vs "
                          << pdf << (refl ? " R" : " T");
      double want = bsdf_eval(&b, wo, s.wi, PART_LOBE).x * std::fabs(s.wi.z) / pdf;
      ASSERT_NEAR(s.weight.x, want, 2.0 * tol * want + 1e-30);
      ASSERT_LE(s.weight.x, 1.0f);
    }
    EXPECT_GT(n[1], 2000);
    if (cs.ior != 1.0001f) EXPECT_GT(n[0], 200);
    std::printf("[pdf] rdiel ax = %-6g ay = %-6g ior %-7.5g R %5d T %5d  max |pdf err| / tol = %.3f\n", cs.ax, cs.ay,
                cs.ior, n[0], n[1], max_rel);
  }
}

// The mixture's pdf, as the walk and MIS see it, is the lobe's (albedo 1), and
// bsdf_eval / bsdf_pdf are zero for the parts a rough dielectric lacks.
TEST(RoughDielectric, PartsAndSelection) {
  Bsdf b = rough_glass(0.2f, 0.2f, 1.5f);
  EXPECT_EQ(bsdf_part_albedo(&b, PART_LOBE), 1.0f);
  EXPECT_EQ(bsdf_part_albedo(&b, PART_DIFFUSE), 0.0f);
  EXPECT_EQ(bsdf_part_albedo(&b, PART_SPEC), 0.0f);
  EXPECT_TRUE(bsdf_rough_dielectric(&b));
  EXPECT_FALSE(bsdf_smooth_dielectric(&b));
  vec3 wo = wo_at(30.0, 0.2, false), wi = wo_at(50.0, 3.0, true);
  EXPECT_GT(bsdf_pdf(&b, wo, wi, PART_NONSPEC | PART_SPEC), 0.0f);
  EXPECT_EQ(bsdf_pdf(&b, wo, wi, PART_NONSPEC | PART_SPEC), bsdf_pdf(&b, wo, wi, PART_LOBE));
  EXPECT_EQ(bsdf_pdf(&b, wo, wi, PART_DIFFUSE), 0.0f);
  EXPECT_EQ(vmaxc(bsdf_eval(&b, wo, wi, PART_DIFFUSE | PART_SPEC)), 0.0f);
  // Camera paths: radiance scales by (eta_wo / eta_wi)^2 on transmission only.
  EXPECT_FLOAT_EQ(bsdf_radiance_scale(&b, wo, wi), 1.0f / 2.25f);
  EXPECT_FLOAT_EQ(bsdf_radiance_scale(&b, wi, wo), 2.25f);
  EXPECT_EQ(bsdf_radiance_scale(&b, wo, wo_at(10.0, 1.0, false)), 1.0f);
  b.mf_kind = MF_NONE;  // the smooth one
  EXPECT_TRUE(bsdf_smooth_dielectric(&b));
  EXPECT_EQ(bsdf_part_albedo(&b, PART_LOBE), 0.0f);
}

// ---- Reciprocity ----------------------------------------------------------------

TEST(RoughDielectric, GeneralisedReciprocity) {
  Rng rng = test_rng(231);
  for (float ior : {1.5f, 1.0f / 1.5f, 2.0f})
    for (float a : {0.01f, 0.1f, 1.0f}) {
      Bsdf b = rough_glass(a, 0.7f * a, ior);
      int nonzero[2] = {0, 0};
      double worst = 0.0;
      for (int i = 0; i < 20000; ++i) {
        vec3 wo = sample_uniform_sphere(rng_u01(&rng), rng_u01(&rng));
        vec3 wi;
        BsdfSample s;
        if (i % 2 && bsdf_sample(&b, wo, rng_u01(&rng), rng_u01(&rng), rng_u01(&rng), PART_LOBE, &s))
          wi = s.wi;
        else
          wi = sample_uniform_sphere(rng_u01(&rng), rng_u01(&rng));
        const double eta_wo = wo.z > 0.0f ? 1.0 : ior, eta_wi = wi.z > 0.0f ? 1.0 : ior;
        double f1 = bsdf_eval(&b, wo, wi, PART_NONSPEC).x / (eta_wi * eta_wi);
        double f2 = bsdf_eval(&b, wi, wo, PART_NONSPEC).x / (eta_wo * eta_wo);
        const bool refl = (wo.z > 0.0f) == (wi.z > 0.0f);
        if (f1 > 0.0) nonzero[refl ? 0 : 1] += 1;
        // The two evaluations round differently: their half vectors differ by
        // ~1e-7 / |wo + eta wi|, which D and F feel as in the pdf test above.
        const float eta = refl ? 1.0f : (wo.z > 0.0f ? ior : 1.0f / ior);
        const double hl = std::sqrt((double)vlen2(vmadd(wo, wi, eta)));
        // Plus F's conditioning on the denser side (fresnel_cond).
        const double tol = 1e-5 + 3e-7 * (4.0 / (0.7 * a) + 4.0) / std::max(hl, 1e-3) + 3e-7 * fresnel_cond(wo, wi, ior);
        ASSERT_NEAR(f1, f2, tol * std::max(f1, f2)) << "ior " << ior << " alpha " << a << (refl ? " R" : " T");
        if (f1 > 0.0) worst = std::max(worst, std::fabs(f1 - f2) / std::max(f1, f2) / tol);
      }
      EXPECT_GT(nonzero[0], 500);
      EXPECT_GT(nonzero[1], 500);
      std::printf("[reciprocity] ior %.4g alpha %-5g R %d T %d  max |err| / tol = %.3f\n", ior, a, nonzero[0],
                  nonzero[1], worst);
    }
}

// ---- White furnace ----------------------------------------------------------------

// The flux albedo R + T = E[weight] of the single-scattering model is at most
// 1 for every roughness and angle, from either side; at alpha 1 (where its
// energy loss is largest) and at normal and oblique incidence it equals the
// independent quadrature of Walter et al.'s f |cos| (walter_albedo), which
// shares no code with bsdf.h.
TEST(RoughDielectric, WhiteFurnace) {
  Rng rng = test_rng(232);
  const int N = 200000;
  struct Case { float a; double theta; bool inside; bool quad; };
  const Case cases[] = {{1e-3f, 0.0, false, false}, {1e-3f, 60.0, true, false}, {0.1f, 30.0, false, false},
                        {0.3f, 80.0, false, false}, {0.3f, 45.0, true, false},  {1.0f, 0.0, false, true},
                        {1.0f, 0.0, true, true},    {1.0f, 60.0, false, true},  {1.0f, 89.0, false, false},
                        {1.0f, 30.0, true, true}};
  for (const Case& cs : cases) {
    Bsdf b = rough_glass(cs.a, cs.a, 1.5f);
    vec3 wo = wo_at(cs.theta, 0.4, cs.inside);
    double sum = 0.0, sum2 = 0.0, tsum = 0.0;
    for (int i = 0; i < N; ++i) {
      BsdfSample s;
      double w = 0.0;
      if (bsdf_sample(&b, wo, rng_u01(&rng), rng_u01(&rng), rng_u01(&rng), PART_NONSPEC, &s)) w = s.weight.x;
      ASSERT_TRUE(std::isfinite(w));
      ASSERT_LE(w, 1.0 + 1e-6);
      sum += w;
      sum2 += w * w;
      if ((s.wi.z > 0.0f) != (wo.z > 0.0f) && w > 0.0) tsum += w;
    }
    double mean = sum / N, sd = std::sqrt(std::max(0.0, sum2 / N - mean * mean) / N);
    EXPECT_LE(mean, 1.0 + 4.0 * sd + 1e-6) << cs.a << " " << cs.theta;
    if (cs.quad) {
      double qt = 0.0;
      double q = walter_albedo(d3(wo.x, wo.y, wo.z), cs.a, 1.5, &qt);
      std::printf("[furnace] rdiel alpha %-5g theta_o %4.0f %s: R+T %.5f +- %.5f (T %.5f), quadrature %.5f (T %.5f)\n",
                  cs.a, cs.theta, cs.inside ? "in " : "out", mean, sd, tsum / N, q, qt);
      EXPECT_LE(q, 1.0);
      EXPECT_NEAR(mean, q, 5.0 * sd + 1e-4) << cs.a << " " << cs.theta;
      EXPECT_NEAR(tsum / N, qt, 5.0 * sd + 1e-4) << cs.a << " " << cs.theta;
    } else {
      std::printf("[furnace] rdiel alpha %-5g theta_o %4.0f %s: R+T %.5f +- %.5f (T %.5f)\n", cs.a, cs.theta,
                  cs.inside ? "in " : "out", mean, sd, tsum / N);
    }
    if (cs.a <= 1e-3f && cs.theta < 85.0) {
      EXPECT_NEAR(mean, 1.0, 2e-3) << "a nearly smooth dielectric loses nothing";
    }
  }
}

// ---- Finiteness ---------------------------------------------------------------

TEST(RoughDielectric, FiniteEverywhere) {
  const float zs[] = {1.0f, 0.5f, 1e-2f, 1e-4f, 1e-7f};
  const float us[] = {0.0f, 1e-7f, 0.5f, 0.999f, kOneMinusUlp};
  struct Case { float ax, ay; };
  const Case cases[] = {{GGX_ALPHA_MIN, GGX_ALPHA_MIN}, {1e-3f, 1e-3f}, {0.5f, 0.5f}, {1.0f, 1.0f}, {GGX_ALPHA_MIN, 1.0f}};
  Rng rng = test_rng(233);
  int samples = 0;
  for (const Case& cs : cases)
    for (float ior : {1.5f, 1.0001f, 1.0f / 1.5f, 4.0f, 1.0f})  // 1: an index rounded to 1 (the loader refuses it)
      for (float z : zs)
        for (bool inside : {false, true}) {
          vec3 wo = v3(std::sqrt((1.0f - z) * (1.0f + z)), 0.0f, inside ? -z : z);
          Bsdf b = rough_glass(cs.ax, cs.ay, ior);
          for (float u0 : us)
            for (float u1 : us)
              for (float u2 : us) {
                BsdfSample s;
                if (!bsdf_sample(&b, wo, u0, u1, u2, PART_NONSPEC, &s)) continue;
                ++samples;
                ASSERT_TRUE(visfinite(s.wi) && visfinite(s.weight) && std::isfinite(s.pdf))
                    << cs.ax << " " << ior << " " << z << " " << u0 << " " << u1 << " " << u2;
                ASSERT_NEAR(vlen(s.wi), 1.0f, 1e-5f);
                ASSERT_GE(s.pdf, 0.0f);
                ASSERT_GE(s.weight.x, 0.0f);
                ASSERT_LE(s.weight.x, 1.0f);
                ASSERT_TRUE(visfinite(bsdf_eval(&b, wo, s.wi, PART_NONSPEC)));
                ASSERT_TRUE(std::isfinite(bsdf_pdf(&b, wo, s.wi, PART_NONSPEC)));
              }
          for (int i = 0; i < 1000; ++i) {
            vec3 wi = sample_uniform_sphere(rng_u01(&rng), rng_u01(&rng));
            if (i == 0) wi = v3(-wo.x, -wo.y, wo.z);  // the mirror direction
            if (i == 1) wi = vneg(wo);                // straight through
            if (i == 2) wi = v3(-wo.x, 0.0f, 0.0f);   // on the horizon
            if (i == 3) wi = wo;                      // retro-reflection
            vec3 f = bsdf_eval(&b, wo, wi, PART_NONSPEC);
            float p = bsdf_pdf(&b, wo, wi, PART_NONSPEC);
            ASSERT_TRUE(visfinite(f) && std::isfinite(p)) << cs.ax << " " << ior << " " << z << " " << i;
            ASSERT_GE(f.x, 0.0f);
            ASSERT_GE(p, 0.0f);
          }
        }
  EXPECT_GT(samples, 1000);
  // A direction exactly in the surface scatters nothing.
  Bsdf b = rough_glass(0.3f, 0.3f, 1.5f);
  BsdfSample s;
  EXPECT_FALSE(bsdf_sample(&b, v3(1.0f, 0.0f, 0.0f), 0.5f, 0.5f, 0.5f, PART_NONSPEC, &s));
  EXPECT_EQ(bsdf_pdf(&b, v3(1.0f, 0.0f, 0.0f), v3(0.0f, 0.0f, -1.0f), PART_NONSPEC), 0.0f);
}
