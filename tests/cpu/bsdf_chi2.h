// bsdf_chi2.h: chi-square charts for a Bsdf's sampler (chi2.h), shared by
// test_bsdf.cpp (Lambert, Phong) and test_microfacet.cpp (GGX).
#pragma once
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "kernels/shared/bsdf.h"
#include "kernels/shared/rng.h"
#include "tests/cpu/chi2.h"

namespace bsdf_chi2 {

constexpr double kPi = 3.14159265358979323846;
constexpr int kChi2Samples = 1000000;

inline vec3 dir_theta_phi(double theta, double phi) {
  return v3((float)(std::sin(theta) * std::cos(phi)), (float)(std::sin(theta) * std::sin(phi)),
            (float)std::cos(theta));
}

// A double-precision frame around a unit vector (Duff et al. 2017), independent
// of the float one the sampler uses.
struct DFrame {
  double t[3], b[3], n[3];
  explicit DFrame(const double* nn) {
    double sign = nn[2] >= 0.0 ? 1.0 : -1.0;
    double a = -1.0 / (sign + nn[2]);
    double bb = nn[0] * nn[1] * a;
    t[0] = 1.0 + sign * nn[0] * nn[0] * a; t[1] = sign * bb; t[2] = -sign * nn[0];
    b[0] = bb; b[1] = sign + nn[1] * nn[1] * a; b[2] = -nn[1];
    n[0] = nn[0]; n[1] = nn[1]; n[2] = nn[2];
  }
};

inline double wrap_phi(double phi) { return phi < 0.0 ? phi + 2.0 * kPi : phi; }

inline Rng test_rng(unsigned stream) { return rng_make(chi2::seed(20240611u), stream, 0u, RNG_DOMAIN_TEST); }

// A Bsdf with every field set: Lambert kd, Phong lobe (ks, n), mirror km or a
// dielectric by spec_kind (index ior), no microfacet part.
inline Bsdf make_bsdf(vec3 kd, vec3 ks, float n, vec3 km = v3s(0.0f), int spec_kind = SPEC_NONE, float ior = 1.5f) {
  Bsdf b;
  b.kd = kd;
  b.ks = ks;
  b.n = n;
  b.km = km;
  b.spec_kind = spec_kind;
  b.ior = ior;
  b.mf_kind = MF_NONE;
  b.ax = b.ay = 1.0f;
  b.eta = b.k = v3s(0.0f);
  b.fdr = b.dsel = 0.0f;
  b.nonlinear = 0;
  b.table = nullptr;
  return b;
}

// Chi-square on the hemisphere chart (cos theta, phi) of the shading frame:
// the horizon is a cell boundary, so the cut of a wide lobe at the surface
// does not fall inside a cell. dOmega = dcos dphi: the pdf needs no Jacobian.
inline chi2::Result chi2_surface(const Bsdf& b, vec3 wo, int parts, unsigned stream, const char* name) {
  chi2::Grid grid(32, 64, 0.0, 1.0, 0.0, 2.0 * kPi);
  Rng rng = test_rng(stream);
  for (int i = 0; i < kChi2Samples; ++i) {
    float u0 = rng_u01(&rng), u1 = rng_u01(&rng), u2 = rng_u01(&rng);
    BsdfSample s;
    int ok = bsdf_sample(&b, wo, u0, u1, u2, parts, &s);
    // |wi| is 1 only to float rounding: wi.z may read 1 + 1e-7.
    if (ok) {
      EXPECT_LE(s.wi.z, 1.0f + 1e-6f);
    }
    grid.add(ok, std::min(1.0, (double)s.wi.z), ok ? wrap_phi(std::atan2((double)s.wi.y, (double)s.wi.x)) : 0.0);
  }
  auto pdf = [&](double c, double phi) {
    double sn = std::sqrt(std::max(0.0, (1.0 - c) * (1.0 + c)));
    vec3 wi = v3((float)(sn * std::cos(phi)), (float)(sn * std::sin(phi)), (float)c);
    return (double)bsdf_pdf(&b, wo, wi, parts);
  };
  return grid.run(pdf, 8, name);
}

// Chi-square on a chart around the mirror direction r: (x, phi about r), x
// in [0, x_max], where x is s = 1 - cos(angle to r) (dOmega = ds dphi; for
// the Phong lobe, whose pdf is a function of s) or, with `angle`, the angle
// itself (dOmega = sin x dx dphi; for GGX, whose peak is a few alpha wide in
// angle). The caller sizes x_max to the lobe, so a narrow lobe is resolved
// by every cell instead of falling into one; what lies beyond goes to the
// rest cell.
inline chi2::Result chi2_around_mirror(const Bsdf& b, vec3 wo, int parts, double x_max, unsigned stream,
                                       const char* name, bool angle = false) {
  double r[3] = {-(double)wo.x, -(double)wo.y, (double)wo.z};
  DFrame fr(r);
  chi2::Grid grid(40, 48, 0.0, x_max, 0.0, 2.0 * kPi);
  Rng rng = test_rng(stream);
  for (int i = 0; i < kChi2Samples; ++i) {
    float u0 = rng_u01(&rng), u1 = rng_u01(&rng), u2 = rng_u01(&rng);
    BsdfSample s;
    int ok = bsdf_sample(&b, wo, u0, u1, u2, parts, &s);
    double w[3] = {s.wi.x, s.wi.y, s.wi.z};
    double d0 = w[0] - r[0], d1 = w[1] - r[1], d2 = w[2] - r[2];
    double sv = 0.5 * (d0 * d0 + d1 * d1 + d2 * d2);
    double x = w[0] * fr.t[0] + w[1] * fr.t[1] + w[2] * fr.t[2];
    double y = w[0] * fr.b[0] + w[1] * fr.b[1] + w[2] * fr.b[2];
    // The angle from the chord |wi - r| = 2 sin(angle / 2), accurate near r.
    double xv = angle ? 2.0 * std::asin(std::min(1.0, std::sqrt(0.5 * sv))) : sv;
    grid.add(ok, xv, ok ? wrap_phi(std::atan2(y, x)) : 0.0);
  }
  auto pdf = [&](double xv, double phi) {
    double sv = angle ? 2.0 * std::sin(0.5 * xv) * std::sin(0.5 * xv) : xv;
    double jac = angle ? std::sin(xv) : 1.0;
    double c = 1.0 - sv, sn = std::sqrt(std::max(0.0, sv * (2.0 - sv)));
    double lx = sn * std::cos(phi), ly = sn * std::sin(phi);
    vec3 wi = v3((float)(lx * fr.t[0] + ly * fr.b[0] + c * fr.n[0]), (float)(lx * fr.t[1] + ly * fr.b[1] + c * fr.n[1]),
                 (float)(lx * fr.t[2] + ly * fr.b[2] + c * fr.n[2]));
    return jac * (double)bsdf_pdf(&b, wo, wi, parts);
  };
  return grid.run(pdf, 8, name);
}

// Helmholtz reciprocity f(wo, wi) = f(wi, wo) of the non-specular parts over
// 20 000 pairs, half of them with wi sampled from the lobe (with the part
// choice u0 = lobe_u0) so that narrow lobes are exercised where f is large:
// each channel within rel_tol of its value. Returns how many pairs had f > 0.
inline int check_reciprocity(const Bsdf& b, Rng* rng, float lobe_u0, float rel_tol) {
  int nonzero = 0;
  for (int i = 0; i < 20000; ++i) {
    vec3 wo = sample_cosine_hemisphere(rng_u01(rng), rng_u01(rng));
    vec3 wi;
    BsdfSample s;
    if (i % 2 && bsdf_sample(&b, wo, lobe_u0, rng_u01(rng), rng_u01(rng), PART_LOBE, &s))
      wi = s.wi;
    else
      wi = sample_uniform_sphere(rng_u01(rng), rng_u01(rng));
    vec3 f1 = bsdf_eval(&b, wo, wi, PART_NONSPEC), f2 = bsdf_eval(&b, wi, wo, PART_NONSPEC);
    nonzero += vmaxc(f1) > 0.0f;
    EXPECT_NEAR(f1.x, f2.x, rel_tol * f1.x);
    EXPECT_NEAR(f1.y, f2.y, rel_tol * f1.y);
    EXPECT_NEAR(f1.z, f2.z, rel_tol * f1.z);
    if (::testing::Test::HasFailure()) break;
  }
  return nonzero;
}

}  // namespace bsdf_chi2
