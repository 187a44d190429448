// test_bsdf.cpp: the material BSDF (kernels/shared/bsdf.h) on the host.
//
// Chi-square goodness of fit of bsdf_sample against bsdf_pdf (chi2.h) for
// Lambert, the Phong lobe at n = 1 .. 1e6 and the paper's Lambert + lobe
// block material; then the sampled pdf and weight against bsdf_pdf and
// bsdf_eval, reciprocity, albedo <= 1, finiteness at extreme exponents and
// grazing angles, part selection by albedo, the mirror and the dielectric.
// Seeds are fixed; QUASAR_TEST_SEED overrides them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "kernels/shared/bsdf.h"
#include "kernels/shared/rng.h"
#include "tests/cpu/chi2.h"
#include "tests/cpu/bsdf_chi2.h"

namespace {

using bsdf_chi2::chi2_around_mirror;
using bsdf_chi2::chi2_surface;
using bsdf_chi2::dir_theta_phi;
using bsdf_chi2::kPi;
using bsdf_chi2::test_rng;
using bsdf_chi2::make_bsdf;
using bsdf_chi2::check_reciprocity;

// The Phong lobe's chart around the mirror direction: s_max = 8 / (n+1)
// (lobe mass outside it: e^-8).
chi2::Result chi2_lobe(const Bsdf& b, vec3 wo, int parts, unsigned stream, const char* name) {
  return chi2_around_mirror(b, wo, parts, std::min(2.0, 8.0 / (b.n + 1.0)), stream, name);
}
constexpr float kOneMinusUlp = 1.0f - 1.0f / 16777216.0f;  // largest rng_u01


void expect_pass(const chi2::Result& r) {
  EXPECT_TRUE(r.error.empty()) << r.error;
  EXPECT_GT(r.p, chi2::sidak_level()) << "chi2 = " << r.chi2 << ", dof = " << r.dof;
  ::testing::Test::RecordProperty("p_value", std::to_string(r.p));
}

}  // namespace

// ---- Chi-square goodness of fit ---------------------------------------------

TEST(BsdfChi2, Lambert) {
  // kd < 1 so the rest cell also checks the absorption probability 1 - 0.8.
  Bsdf b = make_bsdf(v3(0.8f, 0.5f, 0.2f), v3s(0.0f), 1.0f);
  expect_pass(chi2_surface(b, dir_theta_phi(0.7, 0.3), PART_NONSPEC, 1, "lambert"));
}

TEST(BsdfChi2, LobeWide) {
  // n = 1 and 10 reach below the horizon at theta_o = 40 deg: those samples are
  // discarded and the rest cell checks that their mass is what the pdf omits.
  const float ns[] = {1.0f, 10.0f};
  for (int i = 0; i < 2; ++i) {
    Bsdf b = make_bsdf(v3s(0.0f), v3(0.8f, 0.8f, 0.8f), ns[i]);
    char name[64];
    std::snprintf(name, sizeof name, "lobe n=%g", ns[i]);
    expect_pass(chi2_surface(b, dir_theta_phi(40.0 * kPi / 180.0, 1.1), PART_NONSPEC, 10 + i, name));
  }
}

TEST(BsdfChi2, LobeNarrow) {
  const float ns[] = {100.0f, 1e3f, 1e4f, 1e5f, 1e6f};
  for (int i = 0; i < 5; ++i) {
    Bsdf b = make_bsdf(v3s(0.0f), v3(0.3f, 0.9f, 0.3f), ns[i]);
    char name[64];
    std::snprintf(name, sizeof name, "lobe n=%g", ns[i]);
    expect_pass(chi2_lobe(b, dir_theta_phi(30.0 * kPi / 180.0, 2.0), PART_NONSPEC, 20 + i, name));
  }
}

TEST(BsdfChi2, LambertPlusLobe) {
  // The paper's block material (method.md section 6): red Lambert, green lobe.
  Bsdf wide = make_bsdf(v3(0.5f, 0.0f, 0.0f), v3(0.025f, 0.25f, 0.025f), 30.0f);
  expect_pass(chi2_surface(wide, dir_theta_phi(45.0 * kPi / 180.0, 0.5), PART_NONSPEC, 30, "lambert+lobe n=30"));
  Bsdf narrow = make_bsdf(v3(0.5f, 0.0f, 0.0f), v3(0.025f, 0.25f, 0.025f), 1e4f);
  expect_pass(chi2_lobe(narrow, dir_theta_phi(60.0 * kPi / 180.0, 4.0), PART_NONSPEC, 31, "lambert+lobe n=1e4"));
  // The path tracer's choice by normalised albedos (PART_NO_ABSORB), no absorption.
  expect_pass(chi2_surface(wide, dir_theta_phi(45.0 * kPi / 180.0, 0.5), PART_NONSPEC | PART_NO_ABSORB, 32,
                           "lambert+lobe n=30, no absorption"));
}

// ---- Sampled pdf and weight against bsdf_pdf and bsdf_eval -------------------

// Relative error allowed between the sampler's pdf (from its own 1 - cos) and
// bsdf_pdf's (from the chord |wi - r|): the chord's components carry absolute
// rounding of about 2^-24 each, a relative error of ~2^-24 / sqrt(s) in s, so
// n s shifts by ~n sqrt(s) 2^-24 (s = 1 - cos alpha). A factor 16 of margin;
// a wrong normalisation or a misplaced lobe is off by far more.
double lobe_tol(double n, double s) { return 2e-5 + 16.0 * n * std::sqrt(s) / 16777216.0; }

TEST(Bsdf, SampledPdfAndWeightMatchEval) {
  const float ns[] = {1.0f, 10.0f, 100.0f, 1e3f, 1e4f, 1e5f, 1e6f};
  Rng rng = test_rng(40);
  for (float n : ns) {
    Bsdf b = make_bsdf(v3(0.4f, 0.3f, 0.2f), v3(0.1f, 0.5f, 0.2f), n, v3s(0.2f), SPEC_MIRROR);
    const int parts_list[] = {PART_DIFFUSE, PART_LOBE, PART_NONSPEC, PART_NONSPEC | PART_SPEC};
    for (int parts : parts_list) {
      double max_rel = 0.0;
      for (int i = 0; i < 20000; ++i) {
        vec3 wo = dir_theta_phi(std::acos(std::max(1e-4f, rng_u01(&rng))), 2.0 * kPi * rng_u01(&rng));
        BsdfSample s;
        if (!bsdf_sample(&b, wo, rng_u01(&rng), rng_u01(&rng), rng_u01(&rng), parts, &s)) continue;
        ASSERT_TRUE(parts & s.part);
        if (s.part == PART_SPEC) continue;
        // bsdf_pdf of a single part k with a_k <= 1 is a_k pdf_k.
        float a = bsdf_part_albedo(&b, s.part);
        double pdf_k = bsdf_pdf(&b, wo, s.wi, s.part) / a;
        double sv = lobe_one_minus_cos(wo, s.wi);
        double tol = s.part == PART_LOBE ? lobe_tol(n, sv) : 1e-6;
        double rel = std::fabs(s.pdf - pdf_k) / pdf_k;
        max_rel = std::max(max_rel, rel / tol);
        ASSERT_LE(rel, tol) << "n = " << n << " part " << s.part << " pdf " << s.pdf << " vs " << pdf_k;
        // weight = f_k cos / (P_k pdf_k), channel by channel.
        double pk = bsdf_part_prob(&b, s.part, parts);
        vec3 f = bsdf_eval(&b, wo, s.wi, s.part);
        double want[3] = {f.x * s.wi.z / (pk * pdf_k), f.y * s.wi.z / (pk * pdf_k), f.z * s.wi.z / (pk * pdf_k)};
        double got[3] = {s.weight.x, s.weight.y, s.weight.z};
        for (int c = 0; c < 3; ++c) ASSERT_NEAR(got[c], want[c], tol * want[c] + 1e-30) << "n = " << n << " channel " << c;
        // The mixture's pdf is sum_k P_k pdf_k (bsdf_pdf with one part and a_k <= 1 gives a_k pdf_k).
        double mix = 0.0;
        for (int k = PART_DIFFUSE; k <= PART_LOBE; k <<= 1)
          if (parts & k) mix += bsdf_part_prob(&b, k, parts) * bsdf_pdf(&b, wo, s.wi, k) / bsdf_part_albedo(&b, k);
        ASSERT_NEAR(bsdf_pdf(&b, wo, s.wi, parts), mix, 1e-5 * mix);
      }
      if (parts == PART_LOBE) std::printf("[pdf] n = %-8g max |pdf err| / tol = %.3f\n", n, max_rel);
    }
  }
}

// PART_NO_ABSORB: a part is always chosen (no absorption), in proportion to
// the albedos, and the weight carries their sum: a Lambert surface of albedo kd
// scatters every sample with weight kd; Lambert + mirror picks the mirror with
// probability km / (kd + km), every u0 up to the largest rng_u01 included.
TEST(Bsdf, NoAbsorbChoosesEveryTime) {
  Bsdf lam = make_bsdf(v3(0.3f, 0.2f, 0.1f), v3s(0.0f), 1.0f);
  Bsdf lm = make_bsdf(v3s(0.25f), v3s(0.0f), 1.0f, v3s(0.5f), SPEC_MIRROR);
  Rng rng = test_rng(43);
  const int N = 200000;
  int mirror = 0;
  for (int i = 0; i < N; ++i) {
    vec3 wo = dir_theta_phi(std::acos(std::max(1e-4f, rng_u01(&rng))), 2.0 * kPi * rng_u01(&rng));
    float u0 = i == 0 ? 0.99999994f : rng_u01(&rng);
    BsdfSample s;
    ASSERT_TRUE(bsdf_sample(&lam, wo, u0, rng_u01(&rng), rng_u01(&rng), PART_NONSPEC | PART_SPEC | PART_NO_ABSORB, &s))
        << "u0 " << u0;
    ASSERT_EQ(s.part, PART_DIFFUSE);
    ASSERT_NEAR(s.weight.x, 0.3f, 1e-6f);
    ASSERT_NEAR(s.weight.z, 0.1f, 1e-6f);
    ASSERT_TRUE(bsdf_sample(&lm, wo, u0, rng_u01(&rng), rng_u01(&rng), PART_NONSPEC | PART_SPEC | PART_NO_ABSORB, &s))
        << "u0 " << u0;
    if (s.part == PART_SPEC) {
      mirror += 1;
      ASSERT_NEAR(s.weight.x, 0.75f, 1e-6f); /* km / (km / (kd + km)) */
    } else {
      ASSERT_NEAR(s.weight.x, 0.75f, 1e-6f); /* kd / (kd / (kd + km)) */
    }
  }
  double p = 0.5 / 0.75, sd = std::sqrt(p * (1.0 - p) / N);
  EXPECT_NEAR(mirror / double(N), p, 4.0 * sd);
}

// The same with PART_NO_ABSORB: weight = f_k cos / (P_k pdf_k) with P_k = a_k / sum_j a_j
// (pdf_k the sampler's own, so that only the selection is tested), and
// bsdf_pdf the mixture sum_k P_k pdf_k that MIS needs.
TEST(Bsdf, NoAbsorbWeightAndMixturePdf) {
  const float ns[] = {10.0f, 1e3f, 1e6f};
  Rng rng = test_rng(44);
  for (float n : ns) {
    Bsdf b = make_bsdf(v3(0.4f, 0.3f, 0.2f), v3(0.1f, 0.5f, 0.2f), n, v3s(0.2f), SPEC_MIRROR);
    for (int parts : {PART_NONSPEC | PART_NO_ABSORB, PART_NONSPEC | PART_SPEC | PART_NO_ABSORB}) {
      double sum = 0.4 + 0.5 + ((parts & PART_SPEC) ? 0.2 : 0.0);
      for (int i = 0; i < 20000; ++i) {
        vec3 wo = dir_theta_phi(std::acos(std::max(1e-4f, rng_u01(&rng))), 2.0 * kPi * rng_u01(&rng));
        BsdfSample s;
        if (!bsdf_sample(&b, wo, rng_u01(&rng), rng_u01(&rng), rng_u01(&rng), parts, &s)) continue;
        ASSERT_TRUE(parts & s.part);
        double pk = bsdf_part_albedo(&b, s.part) / sum;
        ASSERT_NEAR(bsdf_part_prob(&b, s.part, parts), pk, 1e-6 * pk);
        if (s.part == PART_SPEC) {
          ASSERT_NEAR(s.weight.x, 0.2 / pk, 1e-5 * 0.2 / pk);
          continue;
        }
        vec3 f = bsdf_eval(&b, wo, s.wi, s.part);
        double want = f.y * s.wi.z / (pk * s.pdf);
        double tol = s.part == PART_LOBE ? lobe_tol(n, lobe_one_minus_cos(wo, s.wi)) : 1e-6;
        ASSERT_NEAR(s.weight.y, want, (tol + 1e-5) * want) << "n = " << n << " part " << s.part;
        double mix = 0.0;
        for (int k = PART_DIFFUSE; k <= PART_LOBE; k <<= 1)
          mix += bsdf_part_albedo(&b, k) / sum * bsdf_pdf(&b, wo, s.wi, k) / bsdf_part_albedo(&b, k);
        ASSERT_NEAR(bsdf_pdf(&b, wo, s.wi, parts), mix, 1e-5 * mix) << "n = " << n;
      }
    }
  }
}

TEST(Bsdf, Reciprocity) {
  const float ns[] = {1.0f, 10.0f, 1e3f, 1e6f};
  Rng rng = test_rng(41);
  for (float n : ns) {
    Bsdf b = make_bsdf(v3(0.4f, 0.3f, 0.2f), v3(0.1f, 0.5f, 0.2f), n);
    const int nonzero = check_reciprocity(b, &rng, 0.99f, 1e-6f);
    EXPECT_GT(nonzero, 5000);
  }
}

// Directional albedo rho(wo) = int f cos dwi, estimated by E[weight] from
// bsdf_sample. Physically plausible materials (kd + ks <= 1 per channel) must
// give rho <= 1. At normal incidence a lobe lies wholly above the surface and
// rho = ks exactly; where the cosine-weighted estimator of eval has moderate
// variance (n <= 100) the two estimators must agree.
TEST(Bsdf, AlbedoAtMostOne) {
  struct Case { vec3 kd, ks; float n; };
  const Case cases[] = {
      {v3s(0.0f), v3s(1.0f), 1.0f},   {v3s(0.0f), v3s(1.0f), 10.0f},  {v3s(0.0f), v3s(1.0f), 100.0f},
      {v3s(0.0f), v3s(1.0f), 1e4f},   {v3s(0.0f), v3s(1.0f), 1e6f},   {v3s(0.5f), v3s(0.5f), 10.0f},
      {v3s(1.0f), v3s(0.0f), 1.0f},   {v3(0.5f, 0.0f, 0.0f), v3(0.025f, 0.25f, 0.025f), 1e3f},
  };
  const double thetas[] = {0.0, 30.0, 60.0, 80.0, 89.0, 89.9};
  Rng rng = test_rng(42);
  const int N = 40000;
  for (const Case& cs : cases) {
    Bsdf b = make_bsdf(cs.kd, cs.ks, cs.n);
    for (double th : thetas) {
      vec3 wo = dir_theta_phi(th * kPi / 180.0, 0.7);
      double sum = 0.0, sum2 = 0.0, esum = 0.0, esum2 = 0.0;
      for (int i = 0; i < N; ++i) {
        BsdfSample s;
        double w = 0.0;
        if (bsdf_sample(&b, wo, rng_u01(&rng), rng_u01(&rng), rng_u01(&rng), PART_NONSPEC, &s))
          w = std::max(s.weight.x, std::max(s.weight.y, s.weight.z));
        sum += w;
        sum2 += w * w;
        vec3 wi = sample_cosine_hemisphere(rng_u01(&rng), rng_u01(&rng));
        vec3 f = bsdf_eval(&b, wo, wi, PART_NONSPEC);
        double e = wi.z > 0.0f ? kPi * std::max(f.x, std::max(f.y, f.z)) : 0.0;
        esum += e;
        esum2 += e * e;
      }
      double mean = sum / N, sd = std::sqrt(std::max(0.0, sum2 / N - mean * mean) / N);
      double emean = esum / N, esd = std::sqrt(std::max(0.0, esum2 / N - emean * emean) / N);
      EXPECT_LE(mean, 1.0 + 4.0 * sd + 1e-6) << "n = " << cs.n << " theta_o = " << th;
      // 1e-6: float rounding of f and of the weights, which for kd = 1 (zero
      // variance) is all that separates the two estimators.
      if (th == 0.0 && vmaxc(cs.kd) == 0.0f) {
        EXPECT_NEAR(mean, 1.0, 4.0 * sd + 1e-6) << "n = " << cs.n;
      }
      if (cs.n <= 100.0f) {
        EXPECT_NEAR(mean, emean, 5.0 * std::sqrt(sd * sd + esd * esd) + 1e-6) << "n = " << cs.n << " theta_o = " << th;
      }
    }
  }
}

TEST(Bsdf, FiniteEverywhere) {
  const float ns[] = {1.0f, 10.0f, 1e3f, 1e5f, 1e6f};
  const float zs[] = {1.0f, 0.5f, 1e-2f, 1e-4f, 1e-7f};
  const float us[] = {0.0f, 1e-7f, 0.5f, 0.999f, kOneMinusUlp};
  Rng rng = test_rng(43);
  for (float n : ns)
    for (float z : zs) {
      vec3 wo = v3(std::sqrt((1.0f - z) * (1.0f + z)), 0.0f, z);
      Bsdf b = make_bsdf(v3s(0.3f), v3s(0.3f), n, v3s(0.3f), SPEC_MIRROR);
      for (float u0 : {0.1f, 0.5f, 0.8f})  // diffuse, lobe, mirror
        for (float u1 : us)
          for (float u2 : us) {
            BsdfSample s;
            if (!bsdf_sample(&b, wo, u0, u1, u2, PART_NONSPEC | PART_SPEC, &s)) continue;
            ASSERT_TRUE(visfinite(s.wi) && visfinite(s.weight) && std::isfinite(s.pdf)) << n << " " << z << " " << u1 << " " << u2;
            ASSERT_NEAR(vlen(s.wi), 1.0f, 1e-5f);
            ASSERT_GE(s.pdf, 0.0f);
            ASSERT_GE(vmaxc(s.weight), 0.0f);
            ASSERT_TRUE(visfinite(bsdf_eval(&b, wo, s.wi, PART_NONSPEC)));
            ASSERT_TRUE(std::isfinite(bsdf_pdf(&b, wo, s.wi, PART_NONSPEC)));
          }
      for (int i = 0; i < 2000; ++i) {
        vec3 wi = sample_uniform_sphere(rng_u01(&rng), rng_u01(&rng));
        vec3 f = bsdf_eval(&b, wo, wi, PART_NONSPEC);
        float p = bsdf_pdf(&b, wo, wi, PART_NONSPEC);
        ASSERT_TRUE(visfinite(f) && std::isfinite(p));
        ASSERT_GE(f.x, 0.0f);
        ASSERT_GE(p, 0.0f);
        BsdfSample s;
        if (bsdf_sample(&b, wo, rng_u01(&rng), rng_u01(&rng), rng_u01(&rng), PART_NONSPEC | PART_SPEC, &s)) {
          ASSERT_TRUE(visfinite(s.wi) && visfinite(s.weight) && std::isfinite(s.pdf));
        }
      }
    }
  // A dielectric from both sides down to exactly grazing.
  Bsdf g = make_bsdf(v3s(0.0f), v3s(0.0f), 1.0f, v3s(0.0f), SPEC_DIELECTRIC, 1.5f);
  for (float z : {1.0f, 0.3f, 1e-4f, 1e-7f, 0.0f, -1e-7f, -1e-4f, -0.3f, -1.0f})
    for (float u1 : us) {
      vec3 wo = v3(std::sqrt((1.0f - z) * (1.0f + z)), 0.0f, z);
      BsdfSample s;
      ASSERT_TRUE(bsdf_sample(&g, wo, 0.5f, u1, 0.5f, PART_SPEC, &s));
      ASSERT_TRUE(visfinite(s.wi) && visfinite(s.weight));
      ASSERT_NEAR(vlen(s.wi), 1.0f, 1e-5f);
    }
}

// ---- Part selection, mirror, dielectric ---------------------------------------

TEST(Bsdf, PartChosenByAlbedo) {
  struct Case { float kd, ks, km; int parts; };
  const Case cases[] = {{0.3f, 0.2f, 0.4f, PART_NONSPEC | PART_SPEC},   // sum 0.9: absorb 0.1
                        {0.8f, 0.6f, 0.5f, PART_NONSPEC | PART_SPEC},   // sum 1.9: P = a / 1.9
                        {0.8f, 0.6f, 0.5f, PART_LOBE | PART_SPEC},      // sum 1.1
                        {0.3f, 0.2f, 0.4f, PART_DIFFUSE}};
  Rng rng = test_rng(44);
  const int N = 200000;
  for (const Case& cs : cases) {
    Bsdf b = make_bsdf(v3(cs.kd, 0.0f, 0.0f), v3(0.0f, cs.ks, 0.0f), 20.0f, v3(0.0f, 0.0f, cs.km), SPEC_MIRROR);
    double a[3] = {cs.parts & PART_DIFFUSE ? cs.kd : 0.0, cs.parts & PART_LOBE ? cs.ks : 0.0,
                   cs.parts & PART_SPEC ? cs.km : 0.0};
    double scale = 1.0 / std::max(1.0, a[0] + a[1] + a[2]);
    int count[3] = {0, 0, 0};
    for (int i = 0; i < N; ++i) {
      BsdfSample s;
      // Normal incidence: no lobe sample is lost below the surface for n = 20
      // beyond a fraction of 1e-6, so counts measure the choice alone.
      if (!bsdf_sample(&b, v3(0.0f, 0.0f, 1.0f), rng_u01(&rng), rng_u01(&rng), rng_u01(&rng), cs.parts, &s)) continue;
      count[s.part == PART_DIFFUSE ? 0 : (s.part == PART_LOBE ? 1 : 2)] += 1;
      if (s.part == PART_SPEC) {
        EXPECT_EQ(s.pdf, 0.0f);
        EXPECT_FLOAT_EQ(s.weight.z, cs.km / (float)(cs.km * scale));
      }
    }
    for (int k = 0; k < 3; ++k) {
      double p = a[k] * scale;
      EXPECT_NEAR(count[k], N * p, 5.0 * std::sqrt(N * p * (1.0 - p)) + 1e-9) << "part " << k;
      EXPECT_FLOAT_EQ(bsdf_part_prob(&b, 1 << k, cs.parts), (float)p);
    }
  }
}

TEST(Bsdf, MirrorReflects) {
  Bsdf b = make_bsdf(v3s(0.0f), v3s(0.0f), 1.0f, v3(0.9f, 0.5f, 0.1f), SPEC_MIRROR);
  vec3 wo = dir_theta_phi(1.0, 0.4);
  BsdfSample s;
  ASSERT_TRUE(bsdf_sample(&b, wo, 0.2f, 0.3f, 0.4f, PART_SPEC, &s));
  EXPECT_EQ(s.part, PART_SPEC);
  EXPECT_EQ(s.wi.x, -wo.x);
  EXPECT_EQ(s.wi.y, -wo.y);
  EXPECT_EQ(s.wi.z, wo.z);
  EXPECT_FLOAT_EQ(s.weight.x, 0.9f / 0.9f);  // km / P, P = 0.9
  EXPECT_FLOAT_EQ(s.weight.z, 0.1f / 0.9f);
  EXPECT_FALSE(bsdf_sample(&b, wo, 0.95f, 0.3f, 0.4f, PART_SPEC, &s));  // absorbed, 1 - 0.9
  EXPECT_EQ(vmaxc(bsdf_eval(&b, wo, s.wi, PART_NONSPEC)), 0.0f);
  EXPECT_EQ(bsdf_pdf(&b, wo, wo, PART_NONSPEC | PART_SPEC), 0.0f);
}

// Transmittance of a smooth boundary from the Fresnel amplitude coefficients
// t_s, t_p (Born and Wolf 1.5.20), independent of fresnel_dielectric's
// reflection formulas: T = (eta_t cos_t) / (eta_i cos_i) (t_s^2 + t_p^2) / 2.
double transmittance(double ci, double eta_i, double eta_t) {
  double s2 = (eta_i / eta_t) * (eta_i / eta_t) * (1.0 - ci * ci);
  if (s2 >= 1.0) return 0.0;
  double ct = std::sqrt(1.0 - s2);
  double ts = 2.0 * eta_i * ci / (eta_i * ci + eta_t * ct);
  double tp = 2.0 * eta_i * ci / (eta_t * ci + eta_i * ct);
  return (eta_t * ct) / (eta_i * ci) * 0.5 * (ts * ts + tp * tp);
}

TEST(Dielectric, FresnelNormalIncidence) {
  for (float ior : {1.33f, 1.5f, 2.4f}) {
    double want = ((ior - 1.0) / (ior + 1.0)) * ((ior - 1.0) / (ior + 1.0));
    float ct;
    EXPECT_NEAR(fresnel_dielectric(1.0f, 1.0f, ior, &ct), want, 1e-6 * want + 1e-9);
    EXPECT_FLOAT_EQ(ct, 1.0f);
    EXPECT_NEAR(fresnel_dielectric(1.0f, ior, 1.0f, &ct), want, 1e-6 * want + 1e-9);
  }
}

TEST(Dielectric, ReflectancePlusTransmittanceIsOne) {
  for (float ior : {1.33f, 1.5f, 2.4f})
    for (int side = 0; side < 2; ++side) {
      float eta_i = side ? ior : 1.0f, eta_t = side ? 1.0f : ior;
      for (int i = 0; i <= 1000; ++i) {
        float ci = std::max(1e-6f, i / 1000.0f);
        float ct;
        float F = fresnel_dielectric(ci, eta_i, eta_t, &ct);
        double T = transmittance(ci, eta_i, eta_t);
        ASSERT_GE(F, 0.0f);
        ASSERT_LE(F, 1.0f);
        ASSERT_NEAR(F + T, 1.0, 2e-5) << "ior " << ior << " side " << side << " cos_i " << ci;
      }
    }
}

TEST(Dielectric, SamplingFollowsFresnelAndSnell) {
  const float ior = 1.5f;
  Bsdf b = make_bsdf(v3s(0.0f), v3s(0.0f), 1.0f, v3s(0.0f), SPEC_DIELECTRIC, ior);
  Rng rng = test_rng(45);
  const int N = 200000;
  // From outside at 60 deg and 85 deg, from inside at 30 deg (below the critical angle 41.8 deg).
  struct Case { double theta; int inside; };
  for (Case cs : {Case{60.0, 0}, Case{85.0, 0}, Case{30.0, 1}}) {
    vec3 wo = dir_theta_phi(cs.theta * kPi / 180.0, 0.9);
    if (cs.inside) wo.z = -wo.z;
    float eta_i = cs.inside ? ior : 1.0f, eta_t = cs.inside ? 1.0f : ior;
    float ct;
    double F = fresnel_dielectric(std::fabs(wo.z), eta_i, eta_t, &ct);
    double sin_i = std::sqrt((double)wo.x * wo.x + (double)wo.y * wo.y);
    int refl = 0;
    for (int i = 0; i < N; ++i) {
      BsdfSample s;
      ASSERT_TRUE(bsdf_sample(&b, wo, rng_u01(&rng), rng_u01(&rng), rng_u01(&rng), PART_NONSPEC | PART_SPEC, &s));
      ASSERT_EQ(s.part, PART_SPEC);
      ASSERT_EQ(s.weight.x, 1.0f);
      ASSERT_EQ(s.weight.y, 1.0f);
      ASSERT_EQ(s.weight.z, 1.0f);
      ASSERT_NEAR(vlen(s.wi), 1.0f, 2e-6f);
      if ((s.wi.z > 0.0f) == (wo.z > 0.0f)) {
        ++refl;
        ASSERT_EQ(s.wi.x, -wo.x);
        ASSERT_EQ(s.wi.z, wo.z);
      } else {
        double sin_t = std::sqrt((double)s.wi.x * s.wi.x + (double)s.wi.y * s.wi.y);
        ASSERT_NEAR(eta_i * sin_i, eta_t * sin_t, 1e-6);
        ASSERT_LT(s.wi.x * wo.x, 0.0f);  // tangential component turns to the far side of the normal
        EXPECT_NEAR(bsdf_radiance_scale(&b, wo, s.wi), (eta_i / eta_t) * (eta_i / eta_t), 1e-6);
      }
    }
    EXPECT_NEAR(refl, N * F, 5.0 * std::sqrt(N * F * (1.0 - F))) << "theta " << cs.theta;
    // Energy: E[weight] over reflection and transmission is R + T = 1.
    EXPECT_NEAR(F + transmittance(std::fabs(wo.z), eta_i, eta_t), 1.0, 2e-5);
  }
}

TEST(Dielectric, TotalInternalReflection) {
  const float ior = 1.5f;
  Bsdf b = make_bsdf(v3s(0.0f), v3s(0.0f), 1.0f, v3s(0.0f), SPEC_DIELECTRIC, ior);
  double crit = std::asin(1.0 / ior);
  for (double th : {crit + 1e-3, 1.0, 1.4, 1.5707}) {
    vec3 wo = dir_theta_phi(th, 0.2);
    wo.z = -wo.z;
    float ct;
    EXPECT_EQ(fresnel_dielectric(-wo.z, ior, 1.0f, &ct), 1.0f) << th;
    EXPECT_EQ(ct, 0.0f);
    for (float u1 : {0.0f, 0.5f, kOneMinusUlp}) {
      BsdfSample s;
      ASSERT_TRUE(bsdf_sample(&b, wo, 0.5f, u1, 0.5f, PART_SPEC, &s));
      EXPECT_EQ(s.wi.z, wo.z);
      EXPECT_EQ(s.wi.x, -wo.x);
    }
  }
  // Just below the critical angle light still gets out.
  vec3 wo = dir_theta_phi(crit - 1e-3, 0.2);
  wo.z = -wo.z;
  float ct;
  EXPECT_LT(fresnel_dielectric(-wo.z, ior, 1.0f, &ct), 1.0f);
  EXPECT_GT(ct, 0.0f);
}
