/* bsdf.h: the material BSDF, a mixture of separately addressable parts.
 *
 * A Material (types.h) is a sum of terms, each a "part" so that the
 * quasi-specular split F = Fd + Fs (method.md eq. 6) can name it:
 *
 *   PART_DIFFUSE  Lambert, f = kd / pi, sampled by the cosine warp;
 *   PART_LOBE     energy-normalised Phong around the mirror direction
 *                 r = (-wo.x, -wo.y, wo.z) (Lafortune and Willems 1994):
 *                     f = ks (n+2)/(2 pi) cos^n(alpha),  cos(alpha) = wi . r,
 *                 sampled exactly: pdf = (n+1)/(2 pi) cos^n(alpha) around r;
 *                 or, for a microfacet material (mf_kind != MF_NONE), a GGX
 *                 conductor of albedo ks or a plastic's rough coat (see
 *                 "Microfacet conductor" and "Plastic" below; a plastic's
 *                 diffuse part is its base under the coat);
 *                 or a rough dielectric's GGX lobe, which reflects and
 *                 transmits (see "Rough dielectric" below);
 *   PART_SPEC     purely specular: a mirror (albedo km, times the conductor's
 *                 Fresnel for a smooth conductor), a smooth dielectric
 *                 (exact unpolarised Fresnel, index ior inside, 1 outside)
 *                 or a thin dielectric sheet (see "Thin dielectric" below).
 *
 * Directions are in the local shading frame, z = normal, wo and wi pointing
 * away from the surface. For a non-dielectric the caller has flipped the
 * frame so that wo.z > 0; for a dielectric wo.z < 0 means wo is inside. Only
 * a rough dielectric has a non-specular part with wi below the surface, or
 * one seen from below.
 *
 * Choosing a part (bsdf_sample) is the Russian roulette of method.md
 * section 3: among the requested parts, part k is taken with probability
 *     P_k = a_k / max(1, sum_j a_j),   a_k = bsdf_part_albedo(b, k) in [0, 1],
 * and with the remaining probability the path is absorbed (return 0). The
 * sample's weight is f_k |cos| / (P_k pdf_k) for a non-specular part and
 * km / P_k for the mirror, so the estimator is unbiased for the requested
 * parts. bsdf_pdf is the density of the non-specular outcomes of that same
 * procedure, sum_k P_k pdf_k(wi), which is what MIS needs.
 *
 * With PART_NO_ABSORB in `parts` the choice never absorbs: P_k = a_k / sum_j a_j
 * (the path tracer's camera paths, which end by a throughput roulette instead,
 * path_walk.h); the weights then carry the albedo sum, and a material whose
 * requested parts all have albedo 0 still ends the path (nothing scatters).
 *
 * Narrow lobes: exponents up to n = 1e6 (lobe width about 1e-3 rad) must be
 * right in float32. Near the mirror direction 1 - cos(alpha) is tiny and the
 * form 1 - dot(wi, r) loses it to rounding (and to any error in |wi|), so:
 *   - sampling inverts the cdf of cos(alpha), C(c) = c^(n+1), for 1 - c
 *     directly: 1 - c = -expm1(log(u) / (n+1)), and sin = sqrt((1-c)(1+c));
 *   - eval and pdf use 1 - cos(alpha) = |wi - r|^2 / 2, exact in form for
 *     unit vectors and only relatively (not absolutely) perturbed when |wi|
 *     is off by an ulp, and cos^n = exp(n log1p(-(1 - c))).
 * tests/cpu/test_bsdf.cpp checks all of this with chi-square tests up to
 * n = 1e6. */
#ifndef QUASAR_BSDF_H
#define QUASAR_BSDF_H
#include "qcompat.h"
#include "types.h"
#include "sampling.h"
#include "features.h"
#include "fresnel.h"
#include "microfacet.h"

#define PART_DIFFUSE 1
#define PART_LOBE 2
#define PART_SPEC 4 /* mirror or dielectric: purely specular */
#define PART_NONSPEC (PART_DIFFUSE | PART_LOBE)
#define PART_NO_ABSORB 8 /* a flag, not a part: choose by normalised albedos (above) */
/* The largest rng_u01 (1 - 2^-24): a reused number is clamped below 1. */
#define BSDF_U01_MAX 0.99999994f

typedef struct {
  vec3 kd; /* diffuse albedo at the hit point (texture already evaluated by caller) */
  vec3 ks;
  float n; /* Phong lobe albedo and exponent (1 .. 1e6) */
  vec3 km; /* mirror albedo */
  int spec_kind; /* SPEC_NONE / SPEC_MIRROR / SPEC_DIELECTRIC from types.h */
  float ior;
  int mf_kind;   /* MF_NONE: the lobe is Phong; MF_CONDUCTOR(_F0): the lobe is a GGX
                    conductor of albedo ks, or the mirror (km) has the conductor's Fresnel;
                    MF_PLASTIC: see "Plastic" below */
  float ax, ay;  /* GGX roughness along the frame's t and b (microfacet.h) */
  vec3 eta, k;   /* conductor: complex index eta + i k, or f0 in eta (MF_CONDUCTOR_F0) */
  /* MF_PLASTIC (see "Plastic" below): the coat's index is ior */
  float fdr;     /* internal diffuse Fresnel reflectance of the coat */
  float dsel;    /* diffuse selection factor (1 - w) / w */
  int nonlinear;
  QG const float* table; /* rough coat: external transmittance t(cos), PLASTIC_TABLE_RES values; 0 smooth */
} Bsdf;

typedef struct {
  vec3 wi;
  vec3 weight;
  float pdf;
  int part;
} BsdfSample;

/* The max-channel albedo of one part, clamped to [0, 1]; 0 for a part the
 * material does not have. A smooth dielectric is pure (its kd, ks, km are
 * ignored) and its specular part has albedo 1: it reflects or transmits all. */
QFN float bsdf_part_albedo(const Bsdf* b, int part) {
  int diel = b->spec_kind == SPEC_DIELECTRIC || b->spec_kind == SPEC_THIN_DIELECTRIC;
#if QF_MICROFACET
  /* A rough dielectric is its lobe alone, which reflects or transmits all. */
  if (b->mf_kind == MF_DIELECTRIC) return part == PART_LOBE ? 1.0f : 0.0f;
  /* A plastic's parts: the diffuse base (its albedo an upper bound) and the
   * coat, as the lobe (rough) or the mirror (smooth), whose reflectance is
   * at most 1; bsdf_part_albedo_at gives the values for a direction. */
  if (b->mf_kind == MF_PLASTIC) {
    if (part == PART_DIFFUSE) return clamp(vmaxc(b->kd), 0.0f, 1.0f);
    if (part == PART_LOBE) return vmaxc(b->ks) > 0.0f ? 1.0f : 0.0f;
    if (part == PART_SPEC) return b->spec_kind == SPEC_MIRROR ? 1.0f : 0.0f;
    return 0.0f;
  }
#endif
  if (part == PART_DIFFUSE) return diel ? 0.0f : clamp(vmaxc(b->kd), 0.0f, 1.0f);
  if (part == PART_LOBE) return diel ? 0.0f : clamp(vmaxc(b->ks), 0.0f, 1.0f);
  if (part == PART_SPEC) {
    if (diel) return 1.0f;
    if (b->spec_kind == SPEC_MIRROR) return clamp(vmaxc(b->km), 0.0f, 1.0f);
  }
  return 0.0f;
}

/* ---- Plastic (QF_MICROFACET) ------------------------------------------------
 * Mitsuba 3's plastic (smooth coat) and roughplastic (GGX coat of roughness
 * alpha), a diffuse base kd under a dielectric coat of relative index
 * eta = ior, with internal reflection between base and coat:
 *   coat, rough   f = F(wo.m) D G / (4 wo.z wi.z)   (the lobe part, as the
 *                 conductor's with the dielectric Fresnel, ks = 1)
 *   coat, smooth  the mirror, reflectance F(wo.z)
 *   base          f = kd' t(wo.z) t(wi.z) / (pi eta^2),
 *                 kd' = kd / (1 - Fdr)  or, "nonlinear",  kd / (1 - kd Fdr),
 * t the coat's external transmittance: 1 - F(cos) for a smooth coat, and for
 * a rough one 1 - (the coat's directional albedo), tabulated at
 * PLASTIC_TABLE_RES cosines and interpolated linearly as Mitsuba does; Fdr
 * the coat's internal diffuse reflectance. The host computes both
 * (host/scene/plastic_tables.cpp). The base is truly diffuse (Fd).
 *
 * Part selection keeps Mitsuba's ratio of the two components' sampling
 * probabilities, (1 - t) w : t (1 - w), w = s_mean / (d_mean + s_mean): the
 * coat's albedo for the roulette is 1 - t(wo.z) (its reflectance), the base's
 * t(wo.z) (1 - w) / w = t d_mean, and the remaining probability is absorption. */

#if QF_MICROFACET
QFN float plastic_transmittance(const Bsdf* b, float c) {
  c = clamp(c, 0.0f, 1.0f);
  if (b->table == 0) {
    float ct;
    return 1.0f - fresnel_dielectric(c, 1.0f, b->ior, &ct);
  }
  float x = c * (float)(PLASTIC_TABLE_RES - 1);
  int i = (int)x;
  if (i > PLASTIC_TABLE_RES - 2) i = PLASTIC_TABLE_RES - 2;
  float w1 = x - (float)i;
  return (1.0f - w1) * b->table[i] + w1 * b->table[i + 1];
}

/* f of the plastic's base (no cosine). */
QFN vec3 plastic_diffuse_eval(const Bsdf* b, vec3 wo, vec3 wi) {
  vec3 den = b->nonlinear ? vsub(v3s(1.0f), vscale(b->kd, b->fdr)) : v3s(1.0f - b->fdr);
  vec3 kd = v3(b->kd.x / den.x, b->kd.y / den.y, b->kd.z / den.z);
  float s = plastic_transmittance(b, wo.z) * plastic_transmittance(b, wi.z) * Q_INV_PI / (b->ior * b->ior);
  return vscale(kd, s);
}
#endif

/* The albedo the roulette gives `part` for a path arriving from wo (above
 * the surface): bsdf_part_albedo but for a plastic, whose values depend on wo. */
QFN float bsdf_part_albedo_at(const Bsdf* b, int part, vec3 wo) {
#if QF_MICROFACET
  if (b->mf_kind == MF_PLASTIC) {
    float a = bsdf_part_albedo(b, part);
    if (!(a > 0.0f)) return 0.0f;
    float t = plastic_transmittance(b, wo.z);
    return part == PART_DIFFUSE ? clamp(t * b->dsel, 0.0f, 1.0f) : clamp(1.0f - t, 0.0f, 1.0f);
  }
#endif
  (void)wo;
  return bsdf_part_albedo(b, part);
}

/* The range u0 is scaled to when choosing among parts whose albedos sum to
 * `sum`: max(1, sum), the rest [sum, 1) absorption, or with PART_NO_ABSORB
 * the sum itself (0 when nothing scatters). */
QFN float bsdf_select_range(float sum, int parts) { return (parts & PART_NO_ABSORB) ? sum : qmax(1.0f, sum); }

/* 1 / bsdf_select_range of the requested parts' albedos at wo (0 if that is
 * 0): P_k = a_k(wo) * this. */
QFN float bsdf_select_scale_at(const Bsdf* b, vec3 wo, int parts) {
  float sum = 0.0f;
  if (parts & PART_DIFFUSE) sum += bsdf_part_albedo_at(b, PART_DIFFUSE, wo);
  if (parts & PART_LOBE) sum += bsdf_part_albedo_at(b, PART_LOBE, wo);
  if (parts & PART_SPEC) sum += bsdf_part_albedo_at(b, PART_SPEC, wo);
  float r = bsdf_select_range(sum, parts);
  return r > 0.0f ? 1.0f / r : 0.0f;
}

/* Probability that bsdf_sample(..., wo, ..., parts) picks `part`. */
QFN float bsdf_part_prob_at(const Bsdf* b, int part, vec3 wo, int parts) {
  return (parts & part) ? bsdf_part_albedo_at(b, part, wo) * bsdf_select_scale_at(b, wo, parts) : 0.0f;
}

/* 1 / bsdf_select_range of the requested parts' albedos (0 if that is 0): P_k = a_k * this. */
QFN float bsdf_select_scale(const Bsdf* b, int parts) {
  float sum = 0.0f;
  if (parts & PART_DIFFUSE) sum += bsdf_part_albedo(b, PART_DIFFUSE);
  if (parts & PART_LOBE) sum += bsdf_part_albedo(b, PART_LOBE);
  if (parts & PART_SPEC) sum += bsdf_part_albedo(b, PART_SPEC);
  float r = bsdf_select_range(sum, parts);
  return r > 0.0f ? 1.0f / r : 0.0f;
}

/* Probability that bsdf_sample(..., parts) picks `part` (0 if not requested). */
QFN float bsdf_part_prob(const Bsdf* b, int part, int parts) {
  return (parts & part) ? bsdf_part_albedo(b, part) * bsdf_select_scale(b, parts) : 0.0f;
}

/* 1 - cos(alpha) between wi and the mirror direction of wo, as half the squared
 * chord |wi - r|^2 (see the file comment). Swapping wo and wi gives the same
 * float operations, so the lobe is reciprocal bit for bit. */
QFN float lobe_one_minus_cos(vec3 wo, vec3 wi) {
  float dx = wi.x + wo.x, dy = wi.y + wo.y, dz = wi.z - wo.z;
  return 0.5f * (dx * dx + dy * dy + dz * dz);
}

/* cos^n(alpha) from om = 1 - cos(alpha); 0 outside the lobe's hemisphere
 * (om >= 1, where log1p would see -1 or less). */
QFN float lobe_cos_pow(float n, float om) {
  if (!(om < 1.0f)) return 0.0f;
  return exp(n * log1p(-om));
}

/* ---- Microfacet conductor (QF_MICROFACET; microfacet.h, fresnel.h) ----------
 * The lobe part of a material with mf_kind != MF_NONE is a GGX conductor
 * (Mitsuba 3's roughconductor; Walter et al. 2007 eq. 20):
 *     f = ks F(wo.m) D(m) G1(wo, m) G1(wi, m) / (4 wo.z wi.z),  m = (wo + wi) / |wo + wi|,
 * sampled by visible normals: m ~ D_wo (microfacet.h), wi = reflect(wo, m),
 *     pdf = D(m) G1(wo, m) / (4 wo.z),   f cos / pdf = ks F G1(wi, m).
 * Samples reflected below the surface are lost (weight 0): that is the
 * single-scattering model's energy loss at high roughness. The mirror part of
 * such a material (a smooth conductor) reflects km F(wo.z). G1 / cos is formed
 * without dividing by a cosine that may be tiny (ggx_g1_over_cos). */

/* The Fresnel reflectance of the lobe's microfacets or of the mirror at
 * |cos| c: a conductor's, a plastic coat's (dielectric, index ior); 1 for a
 * material without one (Phong, a plain mirror). */
QFN vec3 bsdf_surface_fresnel(const Bsdf* b, float c) {
#if QF_MICROFACET
  if (b->mf_kind == MF_CONDUCTOR) return fresnel_conductor(c, b->eta, b->k);
  if (b->mf_kind == MF_CONDUCTOR_F0) return fresnel_schlick(c, b->eta);
  if (b->mf_kind == MF_PLASTIC) {
    float ct;
    return v3s(fresnel_dielectric(c, 1.0f, b->ior, &ct));
  }
#endif
  (void)b;
  (void)c;
  return v3s(1.0f);
}

#if QF_MICROFACET
/* G1(v, m) / |v.z|, finite at v.z = 0. */
QFN float ggx_g1_over_cos(vec3 v, vec3 m, float ax, float ay) {
  if (vdot(v, m) * v.z <= 0.0f) return 0.0f;
  float z = fabs(v.z);
  float xy = ax * ax * v.x * v.x + ay * ay * v.y * v.y;
  return 2.0f / (z + sqrt(z * z + xy));
}

/* The half vector of a reflection pair (both above the surface), or 0. */
QFN vec3 ggx_half_reflect(vec3 wo, vec3 wi) {
  vec3 h = vadd(wo, wi);
  float l2 = vlen2(h);
  return l2 > 0.0f ? vscale(h, 1.0f / sqrt(l2)) : v3s(0.0f);
}

/* f of the GGX conductor lobe (ks included). */
QFN vec3 ggx_conductor_eval(const Bsdf* b, vec3 wo, vec3 wi) {
  vec3 m = ggx_half_reflect(wo, wi);
  float d = ggx_d(m, b->ax, b->ay);
  if (!(d > 0.0f)) return v3s(0.0f);
  float g = ggx_g1_over_cos(wo, m, b->ax, b->ay) * ggx_g1_over_cos(wi, m, b->ax, b->ay);
  vec3 F = bsdf_surface_fresnel(b, vdot(wo, m));
  return vscale(vmul(b->ks, F), 0.25f * d * g);
}

/* Density of the lobe's sampling (visible normals, reflected). */
QFN float ggx_reflect_pdf(const Bsdf* b, vec3 wo, vec3 wi) {
  vec3 m = ggx_half_reflect(wo, wi);
  if (!(vdot(wi, m) > 0.0f)) return 0.0f;
  return 0.25f * ggx_d(m, b->ax, b->ay) * ggx_g1_over_cos(wo, m, b->ax, b->ay);
}
#endif

/* ---- Rough dielectric (QF_MICROFACET; microfacet.h, fresnel.h) -------------
 * Mitsuba 3's roughdielectric (src/bsdfs/roughdielectric.cpp; Walter et al.
 * 2007) with the GGX distribution and visible-normal sampling: a boundary of
 * index ior inside (against the normal) and 1 outside, seen from either side.
 * With eta_o the index on wo's side, eta_t the other one and
 * eta = eta_t / eta_o (ior from outside, 1 / ior from inside):
 *   reflection, wi on wo's side, m = (wo + wi) / |wo + wi|:
 *     f = F(wo.m) D(m) G1(wo, m) G1(wi, m) / (4 |wo.z| |wi.z|)
 *   transmission, wi on the other side, the generalised half vector
 *   m = +-(wo + eta wi) / |wo + eta wi| turned so that m.z > 0:
 *     f = (1 - F(wo.m)) D(m) G1(wo, m) G1(wi, m) eta^2 |wo.m| |wi.m|
 *           / (|wo.z| |wi.z| (wo.m + eta wi.m)^2)
 * F the exact dielectric Fresnel on the microfacet. G1 is 0 where a
 * direction sees the other side of m than of the macro surface (microfacet.h),
 * which is Mitsuba's filter of such pairs. This f is the one for flux (photons;
 * Mitsuba's TransportMode::Importance, its si.wi being our wo); a camera path
 * multiplies transmission by bsdf_radiance_scale's (eta_o / eta_t)^2 as for
 * the smooth dielectric, which is Mitsuba's radiance mode. The flux form obeys
 *     f(wo, wi) / eta_wi^2 = f(wi, wo) / eta_wo^2
 * (eta_v the index on v's side; tests/cpu/test_rough_dielectric.cpp).
 * Sampling (Mitsuba's): m from the visible normals of wo turned above the
 * surface, reflection with probability F(wo.m), else refraction through m:
 *     pdf = D_wo(m) F / (4 |wi.m|)  or  D_wo(m) (1 - F) eta^2 |wi.m| / (wo.m + eta wi.m)^2,
 *     weight f |wi.z| / pdf = G1(wi, m)  (0: wi on the wrong side, the sample is lost).
 * Near eta = 1 the transmitted lobe is narrow around -wo and wo + eta wi
 * nearly cancels: it is formed as (wo + wi) + (eta - 1) wi, and the sampler's
 * refraction and Jacobian use eta_ti |wo.m| - cos_t = (eta_ti^2 - 1) /
 * (eta_ti |wo.m| + cos_t) and |wo.m| - eta cos_t = (1 - eta^2) / (|wo.m| + eta cos_t),
 * eta_ti = 1 / eta, which lose nothing to cancellation. */

#if QF_MICROFACET
/* eta_t / eta_o for wo on the side of sign wo_z. */
QFN float rough_diel_eta(const Bsdf* b, float wo_z) { return wo_z > 0.0f ? b->ior : 1.0f / b->ior; }

/* F(wo.m) for wo on the side of sign wo_z; *cos_t the refracted |cos|. */
QFN float rough_diel_fresnel(const Bsdf* b, float wo_z, float c, float* cos_t) {
  return wo_z > 0.0f ? fresnel_dielectric(c, 1.0f, b->ior, cos_t) : fresnel_dielectric(c, b->ior, 1.0f, cos_t);
}

/* The (generalised) half vector of a pair, m.z >= 0, and *len2 = |wo + eta wi|^2
 * (transmission); 0 (and m = 0) for a degenerate pair. */
QFN vec3 rough_diel_half(vec3 wo, vec3 wi, float eta, int reflect, float* len2) {
  vec3 h = vadd(wo, wi);
  if (!reflect) h = vmadd(h, wi, eta - 1.0f);
  float l2 = vlen2(h);
  *len2 = l2;
  if (!(l2 > 0.0f)) return v3s(0.0f);
  h = vscale(h, (h.z < 0.0f ? -1.0f : 1.0f) / sqrt(l2));
  return h;
}

/* f of the rough dielectric (flux form, see above). */
QFN float rough_diel_eval(const Bsdf* b, vec3 wo, vec3 wi) {
  if (wo.z == 0.0f || wi.z == 0.0f) return 0.0f;
  int refl = (wo.z > 0.0f) == (wi.z > 0.0f);
  float eta = rough_diel_eta(b, wo.z), l2;
  vec3 m = rough_diel_half(wo, wi, eta, refl, &l2);
  float d = ggx_d(m, b->ax, b->ay);
  if (!(d > 0.0f)) return 0.0f;
  float g = ggx_g1_over_cos(wo, m, b->ax, b->ay) * ggx_g1_over_cos(wi, m, b->ax, b->ay);
  if (!(g > 0.0f)) return 0.0f;
  float om = vdot(wo, m), ct;
  float F = rough_diel_fresnel(b, wo.z, fabs(om), &ct);
  if (refl) return 0.25f * F * d * g;
  return (1.0f - F) * d * g * eta * eta * fabs(om) * fabs(vdot(wi, m)) / l2;
}

/* Density of rough_diel_sample's wi. */
QFN float rough_diel_pdf(const Bsdf* b, vec3 wo, vec3 wi) {
  if (wo.z == 0.0f || wi.z == 0.0f) return 0.0f;
  int refl = (wo.z > 0.0f) == (wi.z > 0.0f);
  float eta = rough_diel_eta(b, wo.z), l2;
  vec3 m = rough_diel_half(wo, wi, eta, refl, &l2);
  float om = vdot(wo, m), im = vdot(wi, m);
  if (!(om * wo.z > 0.0f) || !(im * wi.z > 0.0f)) return 0.0f;
  float pm = ggx_pdf_visible(wo.z > 0.0f ? wo : vneg(wo), m, b->ax, b->ay);
  float ct;
  float F = rough_diel_fresnel(b, wo.z, fabs(om), &ct);
  if (refl) return F * 0.25f * ggx_d(m, b->ax, b->ay) * ggx_g1_over_cos(wo, m, b->ax, b->ay); /* pm / (4 |wo.m|) */
  return pm * (1.0f - F) * eta * eta * fabs(im) / l2;
}

/* The lobe's sample from u (reflection or transmission) and u1, u2 (the
 * normal); p the part's selection probability. */
QFN int rough_diel_sample(const Bsdf* b, vec3 wo, float u, float u1, float u2, float p, BsdfSample* s) {
  if (wo.z == 0.0f) return 0;
  vec3 wv = wo.z > 0.0f ? wo : vneg(wo);
  vec3 m = ggx_sample_visible(wv, b->ax, b->ay, u1, u2);
  float om = vdot(wo, m);
  if (!(om * wo.z > 0.0f)) return 0;
  float c = fabs(om), ct;
  float F = rough_diel_fresnel(b, wo.z, c, &ct);
  float pm = ggx_pdf_visible(wv, m, b->ax, b->ay);
  vec3 wi;
  if (u < F) {
    wi = reflect_about(wo, m);
    if (!(wi.z * wo.z > 0.0f)) return 0;
    s->pdf = F * 0.25f * ggx_d(m, b->ax, b->ay) * ggx_g1_over_cos(wo, m, b->ax, b->ay); /* pm / (4 |wo.m|) */
  } else {
    float eta = rough_diel_eta(b, wo.z), eta_ti = 1.0f / eta;
    /* wi = m (eta_ti wo.m - sign(wo.m) cos_t) - eta_ti wo (Snell on m). */
    float k = (eta_ti - 1.0f) * (eta_ti + 1.0f) / (eta_ti * c + ct);
    wi = vsub(vscale(m, om > 0.0f ? k : -k), vscale(wo, eta_ti));
    if (!(wi.z * wo.z < 0.0f)) return 0;
    float den = (1.0f - eta) * (1.0f + eta) / (c + eta * ct); /* |wo.m + eta wi.m| */
    if (!(den * den > 0.0f)) return 0; /* eta rounded to 1: no lobe to sample */
    s->pdf = pm * (1.0f - F) * eta * eta * ct / (den * den);
  }
  s->wi = wi;
  s->weight = v3s(ggx_g1(wi, m, b->ax, b->ay) / p);
  s->part = PART_LOBE;
  return 1;
}
#endif

/* 1 for a rough dielectric: a non-specular lobe on both sides of the surface. */
QFN int bsdf_rough_dielectric(const Bsdf* b) {
#if QF_MICROFACET
  return b->mf_kind == MF_DIELECTRIC;
#else
  (void)b;
  return 0;
#endif
}

/* 1 for a smooth dielectric: purely specular, nothing to estimate at its vertices. */
QFN int bsdf_smooth_dielectric(const Bsdf* b) { return b->spec_kind == SPEC_DIELECTRIC && !bsdf_rough_dielectric(b); }

/* f (no cosine) of the non-specular parts in `parts`. Zero unless both wo and
 * wi are above the surface, but for a rough dielectric (above): a smooth
 * dielectric has no non-specular part. */
QFN vec3 bsdf_eval(const Bsdf* b, vec3 wo, vec3 wi, int parts) {
  vec3 f = v3s(0.0f);
#if QF_MICROFACET
  if (b->mf_kind == MF_DIELECTRIC) return (parts & PART_LOBE) ? v3s(rough_diel_eval(b, wo, wi)) : f;
#endif
  if (!(wo.z > 0.0f) || !(wi.z > 0.0f) || b->spec_kind == SPEC_DIELECTRIC) return f;
  if (parts & PART_DIFFUSE) f = vscale(b->kd, Q_INV_PI);
#if QF_MICROFACET
  if ((parts & PART_DIFFUSE) && b->mf_kind == MF_PLASTIC) f = plastic_diffuse_eval(b, wo, wi);
#endif
  if ((parts & PART_LOBE) && vmaxc(b->ks) > 0.0f) {
#if QF_MICROFACET
    if (b->mf_kind != MF_NONE) return vadd(f, ggx_conductor_eval(b, wo, wi));
#endif
    float cn = lobe_cos_pow(b->n, lobe_one_minus_cos(wo, wi));
    f = vmadd(f, b->ks, (b->n + 2.0f) * Q_INV_2PI * cn);
  }
  return f;
}

/* Solid-angle density of wi among bsdf_sample(..., parts)'s non-specular
 * outcomes: sum_k P_k pdf_k(wi). Lobe samples that fall below the surface are
 * discarded by bsdf_sample, so the density there is 0, as returned. */
QFN float bsdf_pdf(const Bsdf* b, vec3 wo, vec3 wi, int parts) {
#if QF_MICROFACET
  if (b->mf_kind == MF_DIELECTRIC) return (parts & PART_LOBE) ? rough_diel_pdf(b, wo, wi) : 0.0f;
#endif
  if (!(wo.z > 0.0f) || !(wi.z > 0.0f) || b->spec_kind == SPEC_DIELECTRIC) return 0.0f;
  float scale = bsdf_select_scale_at(b, wo, parts);
  float p = 0.0f;
  if (parts & PART_DIFFUSE) p += bsdf_part_albedo_at(b, PART_DIFFUSE, wo) * scale * wi.z * Q_INV_PI;
  if (parts & PART_LOBE) {
    float pl = bsdf_part_albedo_at(b, PART_LOBE, wo) * scale;
#if QF_MICROFACET
    if (pl > 0.0f && b->mf_kind != MF_NONE) return p + pl * ggx_reflect_pdf(b, wo, wi);
#endif
    if (pl > 0.0f) p += pl * (b->n + 1.0f) * Q_INV_2PI * lobe_cos_pow(b->n, lobe_one_minus_cos(wo, wi));
  }
  return p;
}

/* ---- Thin dielectric --------------------------------------------------------
 * Mitsuba 3's thindielectric: a sheet of index ior (relative to the medium on
 * both sides) so thin that a ray crossing it is not displaced. Each face
 * reflects R = F(cos) (exact unpolarised Fresnel) and transmits T = 1 - R at
 * the same angle on both faces, so the interreflections inside the sheet sum
 * to geometric series:
 *     R' = R + T^2 R (1 + R^2 + R^4 + ...) = R + T^2 R / (1 - R^2) = 2 R / (1 + R),
 *     T' = T^2 (1 + R^2 + ...)             = T^2 / (1 - R^2)       = (1 - R) / (1 + R),
 * R' + T' = 1 (no absorption). The reflection is the mirror direction, the
 * transmission wi = -wo: no refraction, no change of medium and no radiance
 * scaling (the ray leaves into the index it came from). The sheet is the same
 * from both sides: the caller flips the frame to wo's side (wo.z > 0) as for
 * any two-sided material. Like Mitsuba's, it blocks shadow rays: light
 * reaches the far side only through sampled (specular) paths and photons. */

/* R' at |cos| c for a sheet of relative index ior >= 1. */
QFN float thin_dielectric_reflectance(float c, float ior) {
  float cos_t;
  float r = fresnel_dielectric(fabs(c), 1.0f, ior, &cos_t);
  return 2.0f * r / (1.0f + r);
}

/* For a camera path, which carries radiance: transmission through a
 * dielectric (smooth or rough) from wi's side to wo's side scales radiance by
 * (eta_wo / eta_wi)^2 (Veach's thesis, section 5.2). bsdf_sample's weight and
 * bsdf_eval are those for flux (the flux a photon carries is not scaled), so a
 * radiance-carrying caller multiplies both by this; it is 1 for reflection and
 * for every other material. */
QFN float bsdf_radiance_scale(const Bsdf* b, vec3 wo, vec3 wi) {
  if (b->spec_kind != SPEC_DIELECTRIC || (wo.z > 0.0f) == (wi.z > 0.0f)) return 1.0f;
  float eta_wo = wo.z > 0.0f ? 1.0f : b->ior;
  float eta_wi = wo.z > 0.0f ? b->ior : 1.0f;
  float q = eta_wo / eta_wi;
  return q * q;
}

/* Sample one part by albedo (u0), then a direction in it (u1, u2).
 * Returns 0 when the path is absorbed or the sample is invalid (a lobe
 * direction below the surface); then *s is unspecified. For PART_SPEC the
 * pdf is 0 (a delta): reflection or refraction is told apart by the sign of
 * wi.z against wo.z. */
QFN int bsdf_sample(const Bsdf* b, vec3 wo, float u0, float u1, float u2, int parts, BsdfSample* s) {
  int diel = b->spec_kind == SPEC_DIELECTRIC;
  if (!diel && !(wo.z > 0.0f)) return 0;
  float a_d = (parts & PART_DIFFUSE) ? bsdf_part_albedo_at(b, PART_DIFFUSE, wo) : 0.0f;
  float a_l = (parts & PART_LOBE) ? bsdf_part_albedo_at(b, PART_LOBE, wo) : 0.0f;
  float a_s = (parts & PART_SPEC) ? bsdf_part_albedo_at(b, PART_SPEC, wo) : 0.0f;
  float range = bsdf_select_range(a_d + a_l + a_s, parts);
  if (!(range > 0.0f)) return 0; /* PART_NO_ABSORB and nothing scatters */
  float scale = 1.0f / range;
  /* x in [0, range): the intervals [0, a_d), [a_d, a_d + a_l), ... pick the
   * part; the rest of the range, [sum, 1), is absorption. A part with albedo
   * 0 owns an empty interval and is never picked. With PART_NO_ABSORB there
   * is no rest: the last part with an albedo takes any x that rounding pushed
   * past its interval. */
  float x = u0 * range;
  int last = !(parts & PART_NO_ABSORB) ? 0 : a_s > 0.0f ? PART_SPEC : a_l > 0.0f ? PART_LOBE : PART_DIFFUSE;

  if (x < a_d || last == PART_DIFFUSE) {
    float p = a_d * scale;
    vec3 wi = sample_cosine_hemisphere(u1, u2);
    if (!(wi.z > 0.0f)) return 0;
    s->wi = wi;
    s->pdf = wi.z * Q_INV_PI;
    s->weight = vscale(b->kd, 1.0f / p); /* (kd/pi) cos / (p cos/pi) */
#if QF_MICROFACET
    if (b->mf_kind == MF_PLASTIC) s->weight = vscale(plastic_diffuse_eval(b, wo, wi), M_PI_F / p);
#endif
    s->part = PART_DIFFUSE;
    return 1;
  }
  x -= a_d;

  if (x < a_l || last == PART_LOBE) {
    float p = a_l * scale;
#if QF_MICROFACET
    /* x / a_l is uniform in [0, 1) again: the choice of reflection. */
    if (b->mf_kind == MF_DIELECTRIC) return rough_diel_sample(b, wo, qmin(x / a_l, BSDF_U01_MAX), u1, u2, p, s);
    if (b->mf_kind != MF_NONE) {
      vec3 m = ggx_sample_visible(wo, b->ax, b->ay, u1, u2);
      float om = vdot(wo, m);
      vec3 wi = reflect_about(wo, m);
      if (!(om > 0.0f) || !(wi.z > 0.0f)) return 0; /* below the surface: weight 0 */
      s->wi = wi;
      s->pdf = 0.25f * ggx_d(m, b->ax, b->ay) * ggx_g1_over_cos(wo, m, b->ax, b->ay);
      s->weight = vscale(vmul(b->ks, bsdf_surface_fresnel(b, om)), ggx_g1(wi, m, b->ax, b->ay) / p);
      s->part = PART_LOBE;
      return 1;
    }
#endif
    float n = b->n;
    /* Invert C(c) = c^(n+1) with u = 1 - u1 in [2^-24, 1]: log(u) is finite.
     * om = 1 - c is formed by expm1 so that it keeps its digits when it is
     * 1e-6 (n = 1e6), and c by exp for when om is near 1 (small n). */
    float l = log(1.0f - u1) / (n + 1.0f);
    float om = -expm1(l);
    float c = exp(l);
    float sn = sqrt(qmax(0.0f, om * (1.0f + c)));
    float sp, cp;
    sincos_turn(u2, &sp, &cp);
    vec3 r = v3(-wo.x, -wo.y, wo.z);
    Frame fr = frame_from(r);
    vec3 wi = frame_to_world(fr, v3(sn * cp, sn * sp, c));
    if (!(wi.z > 0.0f)) return 0; /* below the surface: weight 0 */
    s->wi = wi;
    s->pdf = (n + 1.0f) * Q_INV_2PI * lobe_cos_pow(n, om);
    /* f cos / (p pdf): the cos^n factors cancel analytically, which keeps the
     * weight exact even where cos^n underflows in the tail. */
    s->weight = vscale(b->ks, (n + 2.0f) / (n + 1.0f) * wi.z / p);
    s->part = PART_LOBE;
    return 1;
  }
  x -= a_l;

  if (x < a_s || last == PART_SPEC) {
    float p = a_s * scale;
    s->pdf = 0.0f;
    s->part = PART_SPEC;
    vec3 refl = v3(-wo.x, -wo.y, wo.z);
    if (b->spec_kind == SPEC_THIN_DIELECTRIC) {
      /* Reflect with probability R', pass straight through with 1 - R'
       * (thin_dielectric_reflectance); the weight R' / R' or T' / T' is 1. */
      s->weight = v3s(1.0f / p);
      s->wi = u1 < thin_dielectric_reflectance(wo.z, b->ior) ? refl : vneg(wo);
      return 1;
    }
    if (!diel) {
      s->wi = refl;
      s->weight = vscale(vmul(b->km, bsdf_surface_fresnel(b, wo.z)), 1.0f / p);
      return 1;
    }
    /* Dielectric: wo.z <= 0 is inside, where the index is ior. Reflect with
     * probability F, refract with 1 - F; the weight F / F or (1-F) / (1-F) is 1. */
    int entering = wo.z > 0.0f;
    float eta_i = entering ? 1.0f : b->ior;
    float eta_t = entering ? b->ior : 1.0f;
    float cos_t;
    float F = fresnel_dielectric(fabs(wo.z), eta_i, eta_t, &cos_t);
    s->weight = v3s(1.0f / p);
    if (u1 < F) {
      s->wi = refl;
    } else {
      /* Snell: the tangential part scales by eta_i / eta_t, the normal part
       * flips to the far side; |wi| = 1 because sin_t^2 + cos_t^2 = 1. */
      float eta = eta_i / eta_t;
      s->wi = v3(-eta * wo.x, -eta * wo.y, entering ? -cos_t : cos_t);
    }
    return 1;
  }
  return 0; /* absorbed */
}

#endif
