// test_microfacet.cpp: the GGX microfacet parts (kernels/shared/microfacet.h,
// fresnel.h and the conductor lobe of bsdf.h) on the host.
//
// Chi-square goodness of fit of the visible-normal sampler against bsdf_pdf
// at alpha 1e-3 .. 1, isotropic and anisotropic; sampled pdf and weight
// against bsdf_pdf and bsdf_eval; reciprocity; the white furnace (f0 = 1)
// against an independent double-precision quadrature of the same model; the
// Fresnel functions against closed forms; finiteness at grazing angles and
// alpha extremes. Seeds are fixed; QUASAR_TEST_SEED overrides them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "kernels/shared/bsdf.h"
#include "kernels/shared/rng.h"
#include "tests/cpu/bsdf_chi2.h"
#include "tests/cpu/chi2.h"
#include "scene/plastic_tables.h"

namespace {

using bsdf_chi2::chi2_around_mirror;
using bsdf_chi2::chi2_surface;
using bsdf_chi2::dir_theta_phi;
using bsdf_chi2::kPi;
using bsdf_chi2::test_rng;
using bsdf_chi2::check_reciprocity;

constexpr float kOneMinusUlp = 1.0f - 1.0f / 16777216.0f;  // largest rng_u01

// A rough conductor: lobe albedo `spec`, roughness ax, ay; f0 (Schlick) or eta + i k.
Bsdf conductor(float ax, float ay, vec3 spec = v3s(1.0f), int kind = MF_CONDUCTOR_F0, vec3 eta = v3s(1.0f),
               vec3 k = v3s(0.0f)) {
  Bsdf b;
  b.kd = v3s(0.0f);
  b.ks = spec;
  b.n = 1.0f;
  b.km = v3s(0.0f);
  b.spec_kind = SPEC_NONE;
  b.ior = 1.0f;
  b.mf_kind = kind;
  b.ax = ax;
  b.ay = ay;
  b.eta = eta;
  b.k = k;
  b.fdr = b.dsel = 0.0f;
  b.nonlinear = 0;
  b.table = nullptr;
  return b;
}

// Gold at R, G, B (approximately; any conductor index does here).
const vec3 kGoldEta = v3(0.18f, 0.42f, 1.37f), kGoldK = v3(3.42f, 2.35f, 1.77f);

void expect_pass(const chi2::Result& r) {
  EXPECT_TRUE(r.error.empty()) << r.error;
  EXPECT_GT(r.p, chi2::sidak_level()) << "chi2 = " << r.chi2 << ", dof = " << r.dof;
  std::printf("[chi2] p = %.4f\n", r.p);
  ::testing::Test::RecordProperty("p_value", std::to_string(r.p));
}

// ---- Independent double-precision model for the furnace ----------------------

double d_ggx(double cos_m, double a) {
  double c2 = cos_m * cos_m, t2 = (1.0 - c2) / c2;
  double q = 1.0 + t2 / (a * a);
  return 1.0 / (kPi * a * a * c2 * c2 * q * q);
}
// Smith G1 for GGX from the tangent of v's angle (isotropic).
double g1_ggx(double cos_v, double a) {
  double t2 = (1.0 - cos_v * cos_v) / (cos_v * cos_v);
  return 2.0 / (1.0 + std::sqrt(1.0 + a * a * t2));
}

// Directional albedo of the isotropic GGX conductor with F = 1 for wo at
// theta_o: int D(m) G1(wo) G1(wi) (wo.m) / wo.z dm over the normals m whose
// mirror image wi of wo lies above the surface, by the midpoint rule in
// (v, phi) with tan(theta_m) = a tan(v), which spreads the peak of D over v.
// Also returns int D(m) cos(theta_m) dm (must be 1) in *norm.
double furnace_quadrature(double theta_o, double a, double* norm) {
  const int NV = 1500, NP = 720;
  const double ox = std::sin(theta_o), oz = std::cos(theta_o);
  double sum = 0.0, nsum = 0.0;
  for (int i = 0; i < NV; ++i) {
    double v = (i + 0.5) * (0.5 * kPi / NV);
    double tm = std::atan(a * std::tan(v));
    // d theta_m / dv = a sec^2 v / (1 + a^2 tan^2 v)
    double tv = std::tan(v);
    double jac = a * (1.0 + tv * tv) / (1.0 + a * a * tv * tv);
    double cm = std::cos(tm), sm = std::sin(tm);
    double D = d_ggx(cm, a);
    double dm = sm * jac * (0.5 * kPi / NV) * (2.0 * kPi / NP);
    nsum += D * cm * dm * NP;
    for (int j = 0; j < NP; ++j) {
      double phi = (j + 0.5) * (2.0 * kPi / NP);
      double mx = sm * std::cos(phi), my = sm * std::sin(phi), mz = cm;
      double om = ox * mx + oz * mz;
      if (om <= 0.0) continue;
      double wx = 2.0 * om * mx - ox, wz = 2.0 * om * mz - oz;
      (void)wx;
      (void)my;
      if (wz <= 0.0) continue;
      sum += D * g1_ggx(oz, a) * g1_ggx(wz, a) * om / oz * dm;
    }
  }
  *norm = nsum;
  return sum;
}

}  // namespace

// ---- Chi-square goodness of fit ---------------------------------------------

TEST(MicrofacetChi2, ConductorNarrow) {
  // Around the mirror direction, in angle out to 10 alpha (the reflected
  // lobe's half-width is about 1.3 alpha at normal incidence).
  struct Case { float ax, ay; double theta; };
  const Case cases[] = {{1e-3f, 1e-3f, 30.0}, {0.1f, 0.1f, 50.0}, {0.01f, 0.003f, 60.0}};
  unsigned stream = 100;
  for (const Case& cs : cases) {
    Bsdf b = conductor(cs.ax, cs.ay, v3s(0.7f));  // 0.7: the rest cell also checks the absorption 0.3
    double a = std::max(cs.ax, cs.ay);
    char name[64];
    std::snprintf(name, sizeof name, "ggx ax=%g ay=%g", cs.ax, cs.ay);
    expect_pass(chi2_around_mirror(b, dir_theta_phi(cs.theta * kPi / 180.0, 0.8), PART_NONSPEC,
                                   std::min(kPi, 10.0 * a), stream++, name, true));
  }
}

TEST(MicrofacetChi2, ConductorWide) {
  // On the hemisphere: alpha 0.3 and 1 lose samples below the horizon (the
  // rest cell checks their mass), and an anisotropic 0.2 x 0.6.
  struct Case { float ax, ay; double theta; };
  const Case cases[] = {{0.3f, 0.3f, 45.0}, {1.0f, 1.0f, 70.0}, {0.2f, 0.6f, 40.0}};
  unsigned stream = 110;
  for (const Case& cs : cases) {
    Bsdf b = conductor(cs.ax, cs.ay, v3s(0.9f), MF_CONDUCTOR, kGoldEta, kGoldK);
    char name[64];
    std::snprintf(name, sizeof name, "ggx ax=%g ay=%g", cs.ax, cs.ay);
    expect_pass(chi2_surface(b, dir_theta_phi(cs.theta * kPi / 180.0, 2.2), PART_NONSPEC, stream++, name));
  }
}

// ---- Sampled pdf and weight against bsdf_pdf and bsdf_eval -------------------

// The sampler's pdf comes from the sampled normal m, bsdf_pdf's from the half
// vector (wo + wi) / |wo + wi| of the float wi: they differ by the rounding of
// wi (2^-24 per component), which moves m by ~6e-8 / |wo + wi| and D by
// ~4 * that / alpha relatively. tol = 1e-5 + 2e-6 / alpha is 8x that bound at
// |wo + wi| >= 0.1; a wrong normalisation or Jacobian is off by far more.
TEST(Microfacet, SampledPdfAndWeightMatchEval) {
  struct Case { float ax, ay; int kind; };
  const Case cases[] = {{1e-4f, 1e-4f, MF_CONDUCTOR_F0}, {1e-3f, 1e-3f, MF_CONDUCTOR}, {0.05f, 0.05f, MF_CONDUCTOR},
                        {0.5f, 0.5f, MF_CONDUCTOR_F0},   {1.0f, 1.0f, MF_CONDUCTOR},    {0.02f, 0.4f, MF_CONDUCTOR},
                        {1.0f, 1e-3f, MF_CONDUCTOR_F0}};
  Rng rng = test_rng(120);
  for (const Case& cs : cases) {
    Bsdf b = conductor(cs.ax, cs.ay, v3(0.9f, 0.6f, 0.3f), cs.kind,
                       cs.kind == MF_CONDUCTOR ? kGoldEta : v3(0.95f, 0.64f, 0.54f), kGoldK);
    const double tol = 1e-5 + 2e-6 / std::min(cs.ax, cs.ay);
    double max_rel = 0.0;
    int n = 0;
    for (int i = 0; i < 20000; ++i) {
      vec3 wo = dir_theta_phi(std::acos(std::max(1e-4f, rng_u01(&rng))), 2.0 * kPi * rng_u01(&rng));
      BsdfSample s;
      if (!bsdf_sample(&b, wo, rng_u01(&rng), rng_u01(&rng), rng_u01(&rng), PART_NONSPEC, &s)) continue;
      ASSERT_EQ(s.part, PART_LOBE);
      if (vlen2(vadd(wo, s.wi)) < 0.01f) continue;  // see tol
      ++n;
      float a = bsdf_part_albedo(&b, PART_LOBE);
      double pdf = bsdf_pdf(&b, wo, s.wi, PART_LOBE) / a;
      ASSERT_GT(pdf, 0.0);
      double rel = std::fabs(s.pdf - pdf) / pdf;
      max_rel = std::max(max_rel, rel / tol);
      ASSERT_LE(rel, tol) << "alpha " << cs.ax << " " << cs.ay << " pdf " << s.pdf << " vs " << pdf;
      vec3 f = bsdf_eval(&b, wo, s.wi, PART_LOBE);
      double want[3] = {f.x * s.wi.z / (a * pdf), f.y * s.wi.z / (a * pdf), f.z * s.wi.z / (a * pdf)};
      double got[3] = {s.weight.x, s.weight.y, s.weight.z};
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(got[c], want[c], 2.0 * tol * want[c] + 1e-30) << "channel " << c;
    }
    EXPECT_GT(n, 5000);
    std::printf("[pdf] ggx ax = %-6g ay = %-6g max |pdf err| / tol = %.3f\n", cs.ax, cs.ay, max_rel);
  }
}

TEST(Microfacet, Reciprocity) {
  Rng rng = test_rng(121);
  for (float a : {1e-3f, 0.1f, 1.0f}) {
    Bsdf b = conductor(a, 0.5f * a + 0.01f, v3(0.9f, 0.6f, 0.3f), MF_CONDUCTOR, kGoldEta, kGoldK);
    // F(wo.m) and F(wi.m) differ only by the rounding of the two dot products.
    const int nonzero = check_reciprocity(b, &rng, 0.1f, 1e-5f);
    EXPECT_GT(nonzero, 5000);
  }
}

// ---- White furnace ------------------------------------------------------------

// f0 = 1 (F = 1), specular 1: the directional albedo E[weight] is at most 1,
// and equals the quadrature of the same single-scattering model (its known
// energy loss grows with alpha and at grazing incidence). Estimator and
// quadrature share no code: the test's D and G1 are its own, in double.
TEST(Microfacet, WhiteFurnace) {
  const double alphas[] = {1e-3, 0.1, 0.3, 0.6, 1.0};
  const double thetas[] = {0.0, 30.0, 60.0, 80.0, 89.0};
  Rng rng = test_rng(122);
  const int N = 200000;
  for (double a : alphas) {
    Bsdf b = conductor((float)a, (float)a, v3s(1.0f), MF_CONDUCTOR_F0, v3s(1.0f));
    for (double th : thetas) {
      vec3 wo = dir_theta_phi(th * kPi / 180.0, 0.4);
      double sum = 0.0, sum2 = 0.0;
      for (int i = 0; i < N; ++i) {
        BsdfSample s;
        double w = 0.0;
        if (bsdf_sample(&b, wo, rng_u01(&rng), rng_u01(&rng), rng_u01(&rng), PART_NONSPEC, &s)) w = s.weight.x;
        ASSERT_LE(w, 1.0 + 1e-6);
        sum += w;
        sum2 += w * w;
      }
      double mean = sum / N, sd = std::sqrt(std::max(0.0, sum2 / N - mean * mean) / N);
      double norm = 1.0;
      double q = a >= 0.01 ? furnace_quadrature(th * kPi / 180.0, a, &norm) : 1.0;
      std::printf("[furnace] alpha %-5g theta_o %4.0f: albedo %.5f +- %.5f, quadrature %.5f (int D cos = %.6f)\n", a,
                  th, mean, sd, q, norm);
      EXPECT_LE(mean, 1.0 + 4.0 * sd + 1e-6) << "alpha " << a << " theta " << th;
      if (a >= 0.01) {
        EXPECT_NEAR(norm, 1.0, 1e-4);
        // 2e-4: the midpoint rule's error where the horizon cuts the lobe.
        EXPECT_NEAR(mean, q, 5.0 * sd + 2e-4) << "alpha " << a << " theta " << th;
      } else if (th < 85.0) {
        EXPECT_NEAR(mean, 1.0, 1e-3) << "alpha " << a << " theta " << th;  // G ~ 1 for a polished metal
      }
    }
  }
}

// ---- Fresnel ------------------------------------------------------------------

TEST(Fresnel, ConductorClosedForms) {
  // Normal incidence: ((n - 1)^2 + k^2) / ((n + 1)^2 + k^2).
  for (float n : {0.0f, 0.2f, 1.0f, 1.5f, 3.0f})
    for (float k : {0.0f, 0.5f, 3.4f, 10.0f}) {
      if (n == 0.0f && k == 0.0f) continue;
      double want = ((n - 1.0) * (n - 1.0) + k * k) / ((n + 1.0) * (n + 1.0) + k * k);
      EXPECT_NEAR(fresnel_conductor1(1.0f, n, k), want, 2e-6) << n << " " << k;
      EXPECT_NEAR(fresnel_conductor1(0.0f, n, k), 1.0, 1e-6) << "grazing " << n << " " << k;
    }
  // k = 0 is a dielectric boundary seen from outside.
  for (int i = 0; i <= 100; ++i) {
    float c = i / 100.0f, ct;
    EXPECT_NEAR(fresnel_conductor1(c, 1.5f, 0.0f), fresnel_dielectric(c, 1.0f, 1.5f, &ct), 2e-6) << c;
  }
  // "none" of Mitsuba: eta 0, k 1 reflects everything at every angle.
  for (float c : {0.0f, 0.3f, 1.0f}) EXPECT_NEAR(fresnel_conductor1(c, 0.0f, 1.0f), 1.0f, 1e-6f);
  vec3 f0 = v3(0.9f, 0.5f, 0.1f);
  EXPECT_EQ(fresnel_schlick(1.0f, f0).y, 0.5f);
  EXPECT_EQ(fresnel_schlick(0.0f, f0).z, 1.0f);
}

TEST(Fresnel, AlwaysInUnitInterval) {
  const float vals[] = {0.0f, 1e-6f, 0.01f, 0.5f, 1.0f, 2.0f, 10.0f, 100.0f};
  for (float n : vals)
    for (float k : vals)
      for (int i = 0; i <= 64; ++i) {
        float c = i / 64.0f;
        float F = fresnel_conductor1(c, n, k);
        ASSERT_TRUE(std::isfinite(F) && F >= 0.0f && F <= 1.0f) << n << " " << k << " " << c << ": " << F;
      }
}

// ---- Finiteness ---------------------------------------------------------------

TEST(Microfacet, FiniteEverywhere) {
  const float zs[] = {1.0f, 0.5f, 1e-2f, 1e-4f, 1e-7f};
  const float us[] = {0.0f, 1e-7f, 0.5f, 0.999f, kOneMinusUlp};
  struct Case { float ax, ay; };
  const Case cases[] = {{GGX_ALPHA_MIN, GGX_ALPHA_MIN}, {1e-3f, 1e-3f}, {0.5f, 0.5f}, {1.0f, 1.0f}, {GGX_ALPHA_MIN, 1.0f}};
  Rng rng = test_rng(123);
  for (const Case& cs : cases)
    for (int kind : {MF_CONDUCTOR_F0, MF_CONDUCTOR})
      for (float z : zs) {
        vec3 wo = v3(std::sqrt((1.0f - z) * (1.0f + z)), 0.0f, z);
        Bsdf b = conductor(cs.ax, cs.ay, v3s(0.8f), kind, kind == MF_CONDUCTOR ? v3(0.0f, 0.2f, 3.0f) : v3s(0.9f),
                           v3(1.0f, 3.4f, 0.0f));
        for (float u1 : us)
          for (float u2 : us) {
            BsdfSample s;
            if (!bsdf_sample(&b, wo, 0.3f, u1, u2, PART_NONSPEC, &s)) continue;
            ASSERT_TRUE(visfinite(s.wi) && visfinite(s.weight) && std::isfinite(s.pdf))
                << cs.ax << " " << z << " " << u1 << " " << u2;
            ASSERT_NEAR(vlen(s.wi), 1.0f, 1e-5f);
            ASSERT_GE(s.pdf, 0.0f);
            ASSERT_GE(vmaxc(s.weight) * 0.8f, 0.0f);
            ASSERT_LE(vmaxc(s.weight) * 0.8f, 0.8f + 1e-5f);  // ks F G1 / P <= 1 with P = 0.8
            ASSERT_TRUE(visfinite(bsdf_eval(&b, wo, s.wi, PART_NONSPEC)));
            ASSERT_TRUE(std::isfinite(bsdf_pdf(&b, wo, s.wi, PART_NONSPEC)));
          }
        for (int i = 0; i < 2000; ++i) {
          vec3 wi = sample_uniform_sphere(rng_u01(&rng), rng_u01(&rng));
          if (i == 0) wi = v3(-wo.x, -wo.y, wo.z);  // the mirror direction, D's peak
          if (i == 1) wi = wo;                        // retro-reflection
          if (i == 2) wi = v3(-wo.x, 0.0f, 0.0f);     // on the horizon
          vec3 f = bsdf_eval(&b, wo, wi, PART_NONSPEC);
          float p = bsdf_pdf(&b, wo, wi, PART_NONSPEC);
          ASSERT_TRUE(visfinite(f) && std::isfinite(p)) << cs.ax << " " << z << " " << i;
          ASSERT_GE(vmaxc(f) + 0.0f, 0.0f);
          ASSERT_GE(p, 0.0f);
        }
      }
}

// A smooth conductor is the mirror with the conductor's Fresnel.
TEST(Microfacet, SmoothConductorMirror) {
  Bsdf b = conductor(1.0f, 1.0f, v3s(0.0f), MF_CONDUCTOR, kGoldEta, kGoldK);
  b.spec_kind = SPEC_MIRROR;
  b.km = v3(1.0f, 1.0f, 0.5f);
  vec3 wo = dir_theta_phi(1.2, 0.3);
  BsdfSample s;
  ASSERT_TRUE(bsdf_sample(&b, wo, 0.5f, 0.5f, 0.5f, PART_SPEC, &s));
  EXPECT_EQ(s.part, PART_SPEC);
  EXPECT_EQ(s.wi.z, wo.z);
  EXPECT_FLOAT_EQ(s.weight.x, fresnel_conductor1(wo.z, kGoldEta.x, kGoldK.x));  // km / P = 1
  EXPECT_FLOAT_EQ(s.weight.z, 0.5f * fresnel_conductor1(wo.z, kGoldEta.z, kGoldK.z));
}

// ---- Plastic ------------------------------------------------------------------

namespace {

// A plastic of base kd and index eta: smooth (alpha 0) or rough, with the
// coat's tables from the host (host/scene/plastic_tables.cpp) in `table`.
struct Plastic {
  Bsdf b;
  float table[PLASTIC_TABLE_RES];
  Plastic(vec3 kd, float eta, float alpha, bool nonlinear = false) {
    b = conductor(alpha, alpha, alpha > 0.0f ? v3s(1.0f) : v3s(0.0f), MF_PLASTIC);
    b.kd = kd;
    b.ior = eta;
    b.nonlinear = nonlinear;
    b.dsel = (kd.x + kd.y + kd.z) / 3.0f;
    if (alpha > 0.0f) {
      quasar::rough_plastic_tables(alpha, eta, table, &b.fdr);
      b.table = table;
    } else {
      b.spec_kind = SPEC_MIRROR;
      b.km = v3s(1.0f);
      b.fdr = (float)quasar::fresnel_diffuse_reflectance_fit(1.0 / eta);
      b.table = nullptr;
    }
  }
  Plastic(const Plastic& o) : b(o.b) {
    std::copy(o.table, o.table + PLASTIC_TABLE_RES, table);
    if (o.b.table) b.table = table;
  }
};

}  // namespace

TEST(PlasticChi2, Sampling) {
  Plastic rough(v3(0.6f, 0.3f, 0.1f), 1.49f, 0.2f), rougher(v3(0.2f, 0.5f, 0.8f), 1.7f, 0.6f, true),
      smooth(v3(0.6f, 0.3f, 0.1f), 1.49f, 0.0f);
  expect_pass(chi2_surface(rough.b, dir_theta_phi(50.0 * kPi / 180.0, 0.3), PART_NONSPEC, 130, "roughplastic a=0.2"));
  expect_pass(chi2_surface(rougher.b, dir_theta_phi(75.0 * kPi / 180.0, 1.3), PART_NONSPEC, 131, "roughplastic a=0.6"));
  // The smooth coat is a delta: the chart sees the base alone.
  expect_pass(chi2_surface(smooth.b, dir_theta_phi(30.0 * kPi / 180.0, 0.3), PART_NONSPEC, 132, "plastic base"));
}

TEST(Plastic, SampledPdfAndWeightMatchEval) {
  Rng rng = test_rng(133);
  for (float alpha : {0.0f, 1e-3f, 0.1f, 0.5f}) {
    Plastic pl(v3(0.7f, 0.4f, 0.2f), 1.5f, alpha, alpha == 0.1f);
    const Bsdf& b = pl.b;
    const double tol = 1e-5 + 2e-6 / std::max(alpha, 1e-4f);
    const int parts = PART_NONSPEC | PART_SPEC;
    int count[3] = {0, 0, 0};
    for (int i = 0; i < 20000; ++i) {
      vec3 wo = dir_theta_phi(std::acos(std::max(1e-3f, rng_u01(&rng))), 2.0 * kPi * rng_u01(&rng));
      BsdfSample s;
      if (!bsdf_sample(&b, wo, rng_u01(&rng), rng_u01(&rng), rng_u01(&rng), parts, &s)) continue;
      count[s.part == PART_DIFFUSE ? 0 : (s.part == PART_LOBE ? 1 : 2)] += 1;
      double pk = bsdf_part_prob_at(&b, s.part, wo, parts);
      ASSERT_GT(pk, 0.0);
      if (s.part == PART_SPEC) {
        // The smooth coat: F(wo.z) / P.
        float ct;
        ASSERT_NEAR(s.weight.x, fresnel_dielectric(wo.z, 1.0f, 1.5f, &ct) / pk, 1e-5 / pk);
        continue;
      }
      if (s.part == PART_LOBE && vlen2(vadd(wo, s.wi)) < 0.01f) continue;
      double pdf = bsdf_pdf(&b, wo, s.wi, s.part) / bsdf_part_albedo_at(&b, s.part, wo);
      ASSERT_NEAR(s.pdf, pdf, tol * pdf) << "alpha " << alpha << " part " << s.part;
      vec3 f = bsdf_eval(&b, wo, s.wi, s.part);
      double want[3] = {f.x * s.wi.z / (pk * pdf), f.y * s.wi.z / (pk * pdf), f.z * s.wi.z / (pk * pdf)};
      double got[3] = {s.weight.x, s.weight.y, s.weight.z};
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(got[c], want[c], 2.0 * tol * want[c] + 1e-30) << "part " << s.part;
      // The mixture's pdf is sum_k P_k pdf_k.
      double mix = 0.0;
      for (int k = PART_DIFFUSE; k <= PART_LOBE; k <<= 1) {
        float a = bsdf_part_albedo_at(&b, k, wo);
        if (a > 0.0f) mix += bsdf_part_prob_at(&b, k, wo, parts) * bsdf_pdf(&b, wo, s.wi, k) / a;
      }
      ASSERT_NEAR(bsdf_pdf(&b, wo, s.wi, parts), mix, 1e-5 * mix);
    }
    EXPECT_GT(count[0], 1000) << alpha;
    EXPECT_GT(count[alpha > 0.0f ? 1 : 2], 300) << alpha;
  }
}

TEST(Plastic, Reciprocity) {
  Rng rng = test_rng(134);
  for (float alpha : {0.0f, 0.05f, 0.7f}) {
    Plastic pl(v3(0.7f, 0.4f, 0.2f), 1.49f, alpha, true);
    for (int i = 0; i < 20000; ++i) {
      vec3 wo = sample_cosine_hemisphere(rng_u01(&rng), rng_u01(&rng));
      vec3 wi = sample_uniform_sphere(rng_u01(&rng), rng_u01(&rng));
      vec3 f1 = bsdf_eval(&pl.b, wo, wi, PART_NONSPEC), f2 = bsdf_eval(&pl.b, wi, wo, PART_NONSPEC);
      ASSERT_NEAR(f1.x, f2.x, 1e-5f * f1.x);
      ASSERT_NEAR(f1.z, f2.z, 1e-5f * f1.z);
    }
  }
}

// The coat tables against what they must reduce to: a nearly smooth coat
// reflects the smooth Fresnel F(mu), and its internal diffuse reflectance is
// the fit's (Mitsuba's plastic); every value in [0, 1].
TEST(Plastic, CoatTables) {
  float t[PLASTIC_TABLE_RES], fdr;
  quasar::rough_plastic_tables(1e-3, 1.5, t, &fdr);
  for (int i = 1; i < PLASTIC_TABLE_RES; ++i) {
    float mu = i / float(PLASTIC_TABLE_RES - 1), ct;
    // Within 5 degrees of grazing, G1 of the 1e-3 surface shadows 1e-3 of the light.
    EXPECT_NEAR(t[i], 1.0f - fresnel_dielectric(mu, 1.0f, 1.5f, &ct), mu < 0.09f ? 5e-3 : 2e-3) << mu;
  }
  const double fit = quasar::fresnel_diffuse_reflectance_fit(1.0 / 1.5);
  std::printf("[plastic] eta 1.5: Fdr_int rough(1e-3) %.5f, fit %.5f; t(1) %.5f\n", fdr, fit, t[PLASTIC_TABLE_RES - 1]);
  // Mitsuba's Fdr_int is a plain mean over the 64 cosines, not a quadrature: 1.5 % off the integral.
  EXPECT_NEAR(fdr, fit, 0.015);
  for (double a : {0.1, 0.5, 1.0}) {
    quasar::rough_plastic_tables(a, 1.49, t, &fdr);
    std::printf("[plastic] alpha %.1f eta 1.49: t(0) %.4f t(0.5) %.4f t(1) %.4f Fdr_int %.4f\n", a, t[0],
                t[PLASTIC_TABLE_RES / 2], t[PLASTIC_TABLE_RES - 1], fdr);
    for (float v : t) ASSERT_TRUE(v >= 0.0f && v <= 1.0f);
    ASSERT_TRUE(fdr >= 0.0f && fdr <= 1.0f);
  }
}

// White furnace: a white base (kd = 1, linear) under the coat reflects at
// most what arrives, to the accuracy of Mitsuba's model (its Fdr is a fit, its
// tables interpolated: 1 %); report the albedos.
TEST(Plastic, WhiteFurnace) {
  Rng rng = test_rng(135);
  const int N = 100000;
  for (float alpha : {0.0f, 0.1f, 0.5f, 1.0f})
    for (double th : {0.0, 45.0, 80.0, 89.0}) {
      Plastic pl(v3s(1.0f), 1.49f, alpha);
      vec3 wo = dir_theta_phi(th * kPi / 180.0, 0.2);
      double sum = 0.0, sum2 = 0.0;
      for (int i = 0; i < N; ++i) {
        BsdfSample s;
        double w = 0.0;
        if (bsdf_sample(&pl.b, wo, rng_u01(&rng), rng_u01(&rng), rng_u01(&rng), PART_NONSPEC | PART_SPEC, &s))
          w = s.weight.x;
        ASSERT_TRUE(std::isfinite(w));
        sum += w;
        sum2 += w * w;
      }
      double mean = sum / N, sd = std::sqrt(std::max(0.0, sum2 / N - mean * mean) / N);
      std::printf("[furnace] plastic alpha %-4g theta_o %4.0f: albedo %.5f +- %.5f\n", alpha, th, mean, sd);
      EXPECT_LE(mean, 1.01 + 4.0 * sd) << alpha << " " << th;
      if (alpha == 0.0f) {
        EXPECT_NEAR(mean, 1.0, 0.01 + 4.0 * sd) << th;  // a smooth coat over a white base loses nothing
      }
    }
}

TEST(Plastic, FiniteEverywhere) {
  const float zs[] = {1.0f, 0.5f, 1e-2f, 1e-4f, 1e-7f};
  const float us[] = {0.0f, 1e-7f, 0.5f, kOneMinusUlp};
  Rng rng = test_rng(136);
  for (float alpha : {0.0f, GGX_ALPHA_MIN, 0.5f, 1.0f})
    for (float z : zs) {
      Plastic pl(v3(1.0f, 0.5f, 0.0f), 1.49f, alpha, true);
      vec3 wo = v3(std::sqrt((1.0f - z) * (1.0f + z)), 0.0f, z);
      for (float u0 : {0.0f, 0.3f, 0.6f, 0.95f})
        for (float u1 : us)
          for (float u2 : us) {
            BsdfSample s;
            if (!bsdf_sample(&pl.b, wo, u0, u1, u2, PART_NONSPEC | PART_SPEC, &s)) continue;
            ASSERT_TRUE(visfinite(s.wi) && visfinite(s.weight) && std::isfinite(s.pdf)) << alpha << " " << z;
            ASSERT_GE(vmaxc(s.weight), 0.0f);
          }
      for (int i = 0; i < 2000; ++i) {
        vec3 wi = i == 0 ? v3(-wo.x, -wo.y, wo.z) : sample_uniform_sphere(rng_u01(&rng), rng_u01(&rng));
        ASSERT_TRUE(visfinite(bsdf_eval(&pl.b, wo, wi, PART_NONSPEC)));
        ASSERT_TRUE(std::isfinite(bsdf_pdf(&pl.b, wo, wi, PART_NONSPEC | PART_SPEC)));
      }
    }
}

// The rough plastic's directional albedo (white base, ior 1.49, linear)
// against Mitsuba 3's own roughplastic at the same roughnesses and angles
// (tests/data/mitsuba/roughplastic_albedo.csv, from
// scripts/mitsuba_plastic_albedo.py, 2^20 samples each). The bound: 4
// standard errors of the difference plus 0.003 for the two tables'
// quadratures (Gauss-Legendre there, the midpoint rule here). It caught the
// coat table built as 1 - reflectance (alpha 0.5 at 89 degrees: 0.642
// against 0.389).
TEST(Plastic, WhiteFurnaceMatchesMitsuba) {
  std::ifstream in(std::string(QUASAR_SOURCE_DIR) + "/tests/data/mitsuba/roughplastic_albedo.csv");
  ASSERT_TRUE(in) << "tests/data/mitsuba/roughplastic_albedo.csv";
  std::string line;
  std::getline(in, line);
  Rng rng = test_rng(136);
  const int N = 200000;
  int rows = 0;
  while (std::getline(in, line)) {
    double alpha, th, ref, ref_se;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &alpha, &th, &ref, &ref_se), 4) << line;
    Plastic pl(v3s(1.0f), 1.49f, (float)alpha);
    vec3 wo = dir_theta_phi(th * kPi / 180.0, 0.2);
    double sum = 0.0, sum2 = 0.0;
    for (int i = 0; i < N; ++i) {
      BsdfSample s;
      double w = 0.0;
      if (bsdf_sample(&pl.b, wo, rng_u01(&rng), rng_u01(&rng), rng_u01(&rng), PART_NONSPEC | PART_SPEC, &s))
        w = s.weight.x;
      sum += w;
      sum2 += w * w;
    }
    const double mean = sum / N, se = std::sqrt(std::max(0.0, sum2 / N - mean * mean) / N);
    std::printf("[mitsuba] plastic alpha %-4g theta_o %4.0f: Quasar %.5f +- %.5f, Mitsuba %.5f +- %.5f\n", alpha, th,
                mean, se, ref, ref_se);
    EXPECT_NEAR(mean, ref, 4.0 * std::sqrt(se * se + ref_se * ref_se) + 0.003) << "alpha " << alpha << " theta " << th;
    ++rows;
  }
  EXPECT_EQ(rows, 16);
}
